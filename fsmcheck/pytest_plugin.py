"""The pytest plugin: ``check`` lines of ``.fsm`` files as test items.

Enabled with ``pytest --fsm`` or the ini option ``fsm_specs = true``. Every ``*.fsm``
file under the collected paths becomes a collector; each of its ``check`` lines is one
item, named ``Subject: check TEXT`` and located at its line. A check passes only when it
holds: a failure shows the evidence (witnesses and the counterexample as a trace table),
and a check that cannot be decided (a limit was reached, or its kind is not implemented)
fails too, so that nothing unproven is reported as passing. A spec that does not load is
a collection error that shows the ``file:line:col`` diagnostics.

The checks are run by :func:`fsmcheck.checks.run_check`, the same code as
``fsmcheck check``.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest

if TYPE_CHECKING:
    from .checks import CheckOutcome
    from .lang.loader import Spec
    from .lang.lower import CheckSpec


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("fsmcheck", "fsmcheck: .fsm specification checks")
    group.addoption("--fsm", action="store_true", default=False,
                    help="collect the check lines of *.fsm files as tests")
    parser.addini("fsm_specs", type="bool", default=False,
                  help="collect the check lines of *.fsm files as tests (like --fsm)")


def _enabled(config: pytest.Config) -> bool:
    return bool(config.getoption("fsm", False) or config.getini("fsm_specs"))


def pytest_collect_file(file_path: Path, parent: pytest.Collector) -> FsmFile | None:
    if file_path.suffix == ".fsm" and _enabled(parent.config):
        result: FsmFile = FsmFile.from_parent(parent, path=file_path)
        return result
    return None


class FsmLoadError(Exception):
    """A spec file that does not load: shown as its diagnostics, without a traceback."""


class FsmCheckFailed(Exception):
    """A check line that does not hold (or cannot be decided)."""

    def __init__(self, text: str):
        from .errors import visible

        super().__init__(text)
        self.text = visible(text)  # what pytest prints cannot drive the terminal


class FsmFile(pytest.File):
    """One ``.fsm`` file: loads it and yields one :class:`FsmCheckItem` per ``check``."""

    def collect(self) -> Iterator[FsmCheckItem]:
        from .errors import FsmError, visible
        from .lang.loader import load_file, use_import_roots

        try:
            # imports read below the project (pytest's rootdir) and where pytest started
            with use_import_roots([self.config.rootpath, self.config.invocation_params.dir]):
                spec = load_file(_shown(self.path, self.config))
        except FsmError as err:
            raise FsmLoadError(visible(err.render())) from None
        if not spec.machines and not spec.systems and not spec.hybrids:  # not "0 tests, fine"
            raise FsmLoadError(visible(f"{_shown(self.path, self.config)}: error: the file "
                                       "defines no machine or system"))
        seen: set[str] = set()
        for check in spec.checks:
            name = f"{check.subject}: check {check.text}"
            if name in seen:  # the same line twice in one subject: keep both, apart
                name = f"{name} (line {check.line})"
            seen.add(name)
            yield FsmCheckItem.from_parent(self, name=name, spec=spec, check=check)

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException],
                     style: Any = None) -> str:
        if isinstance(excinfo.value, FsmLoadError):
            return str(excinfo.value)
        return str(super().repr_failure(excinfo))


class FsmCheckItem(pytest.Item):
    """One ``check`` line of a spec."""

    def __init__(self, *, spec: Spec, check: CheckSpec, **kwargs: Any):
        super().__init__(**kwargs)
        self.spec = spec
        self.check = check

    def runtest(self) -> None:
        from .checks import NotImplementedCheck, run_check

        try:
            outcome = run_check(self.spec, self.check)
        except NotImplementedCheck as err:
            raise FsmCheckFailed(err.render()) from None
        if outcome.status != "holds":
            raise FsmCheckFailed(_failure_text(outcome, self.spec))

    def repr_failure(self, excinfo: pytest.ExceptionInfo[BaseException],
                     style: Any = None) -> str:
        if isinstance(excinfo.value, FsmCheckFailed):
            return excinfo.value.text
        return str(super().repr_failure(excinfo))

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, self.check.line - 1, f"{self.check.subject}: check {self.check.text}"


def _shown(path: Path, config: pytest.Config) -> str:
    """``path`` relative to where pytest was started, as ``fsmcheck check`` shows it."""
    base = config.invocation_params.dir
    try:
        return str(path.relative_to(base))
    except ValueError:
        return str(path)


def _failure_text(outcome: CheckOutcome, spec: Spec) -> str:
    from .report.evidence import evidence_text

    c = outcome.check
    verdict = "fails" if outcome.status == "fails" else "could not be decided (unknown)"
    head = f"{c.path}:{c.line}: {c.subject}: check {c.text} {verdict}"
    return head + "\n" + evidence_text(outcome, spec)
