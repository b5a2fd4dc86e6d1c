"""hypothesis's entry point: importing the strategies first works in a fresh interpreter.

hypothesis runs its entry points while it is imported, and ``fsmcheck.strategies``
imports hypothesis in its first lines, so a hook that needs the strategies module would
find it half-initialised (issue 14, item 8). The tests run a fresh interpreter whose
only ``fsmcheck`` distribution is this checkout, declared with the entry point of
pyproject.toml (and with the one older installs declare), so that they test this
tree whatever is installed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

CURRENT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))[
    "project"]["entry-points"]["hypothesis"]["_"]
OLD = "fsmcheck.strategies:_hypothesis_setup_hook"  # what installs before issue 14 declare


def run_fresh(code: str, entry_point: str, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    """``python -c code`` with a distribution ``fsmcheck`` whose hypothesis entry point is
    ``entry_point`` first on the path (it shadows an installed one)."""
    dist = tmp_path / "fsmcheck-0.1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: fsmcheck\nVersion: 0.1.0\n")
    (dist / "entry_points.txt").write_text(f"[hypothesis]\n_ = {entry_point}\n")
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_NO_PLUGINS"}
    env["PYTHONPATH"] = os.pathsep.join([str(tmp_path), str(ROOT)])
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=120)


@pytest.mark.parametrize("entry_point", [CURRENT, OLD], ids=["pyproject", "older-install"])
def test_strategies_import_first_in_a_fresh_interpreter(entry_point: str,
                                                        tmp_path: Path) -> None:
    code = ("from fsmcheck.strategies import machines\n"
            "import importlib.metadata as md\n"
            "[ep] = md.entry_points(group='hypothesis', name='_')\n"
            "print(ep.value)\n"
            "print(type(machines()).__name__)\n")
    done = run_fresh(code, entry_point, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [entry_point, "LazyStrategy"]


def test_from_type_draws_machines_when_hypothesis_is_imported_first(tmp_path: Path) -> None:
    # the first draw imports the strategies (z3 with them): not slow data generation,
    # and slower than hypothesis's health check allows on a busy machine
    code = ("from hypothesis import HealthCheck, given, settings, strategies as st\n"
            "from fsmcheck.model.machine import Machine\n"
            "import sys\n"
            "assert 'fsmcheck.strategies' not in sys.modules  # the hook imports it lazily\n"
            "seen = []\n"
            "@settings(max_examples=5, database=None,\n"
            "          suppress_health_check=[HealthCheck.too_slow])\n"
            "@given(st.from_type(Machine))\n"
            "def t(m):\n"
            "    seen.append(isinstance(m, Machine) and bool(m.states))\n"
            "t()\n"
            "print(all(seen), len(seen))\n")
    done = run_fresh(code, CURRENT, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "5"]
