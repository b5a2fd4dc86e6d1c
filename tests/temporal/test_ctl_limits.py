"""CTL under limits: ``--max-states``, ``--timeout`` and ``--max-memory`` end a check as
``unknown`` with what was done, wherever they are reached (the exploration, the reaction
arrays, the fixpoints), and the command line exits 3."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from unittest import mock

import pytest

from fsmcheck.engine.limits import Limits, resident_memory
from fsmcheck.lang import formula as T
from fsmcheck.results import CheckResult
from fsmcheck.temporal.ctl import check_ctl

from ..compose.helpers import lights, lights_text

SYSTEM = lights(3, 4).systems["Lights"]  # 1,728 states
FORMULA = T.parse("AG (l1.red -> AF l1.green)", "ctl")


class _Clock:
    """The time module for the limits, and the process's memory: real until ``late``,
    then past every deadline and above every memory limit."""

    def __init__(self) -> None:
        self.late = False

    def monotonic(self) -> float:
        return float("inf") if self.late else time.monotonic()

    def resident(self) -> int:
        return 1 << 50 if self.late else resident_memory()


def _late_after(name: str, limits: Limits) -> CheckResult:
    """``check_ctl`` on the lights with ``limits``, out of time and memory as soon as
    ``name`` (the exploration, the listing of the reactions) has returned."""
    import fsmcheck.engine.graph as graph
    import fsmcheck.temporal.ctl as ctl

    clock = _Clock()
    module = ctl if name == "explore" else graph
    real = getattr(module, name)

    def then_late(*args: object, **kwargs: object) -> object:
        out = real(*args, **kwargs)
        clock.late = True
        return out

    with mock.patch.object(module, name, then_late), \
            mock.patch("fsmcheck.engine.limits.time", clock), \
            mock.patch("fsmcheck.engine.limits.resident_memory", clock.resident):
        return check_ctl(SYSTEM, FORMULA, limits=limits)


def test_the_state_limit() -> None:
    r = check_ctl(SYSTEM, FORMULA, limits=Limits(max_states=100))
    assert r.status == "unknown"
    assert "--max-states" in r.message and "states" in r.message
    assert r.statistics is not None and r.statistics["limit"] == "max-states"


@pytest.mark.parametrize(("limits", "flag"), [(Limits(timeout=60), "--timeout"),
                                              (Limits(max_memory=1 << 40), "--max-memory")])
@pytest.mark.parametrize(("after", "doing"), [("explore", "listing the reactions"),
                                              ("reaction_graph", "labelling the formula")])
def test_time_and_memory_after_the_exploration(limits: Limits, flag: str, after: str,
                                               doing: str) -> None:
    r = _late_after(after, limits)
    assert r.status == "unknown", r.message
    assert flag in r.message and f"while {doing}" in r.message
    assert "1,728 states" in r.message  # what the exploration did
    assert r.statistics is not None and r.statistics["states"] == 1_728
    assert r.statistics["limit"] == flag[2:]


def test_the_command_line_exits_3_with_statistics(tmp_path: Path) -> None:
    f = tmp_path / "lights.fsm"
    f.write_text(lights_text(3, 4).removesuffix("}\n") + "    check ctl AG EF l1.green\n}\n")
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", str(f), "--max-states",
                        "50"], capture_output=True, text=True, check=False)
    assert r.returncode == 3, r.stdout + r.stderr
    assert "unknown" in r.stdout and "states" in r.stdout and "--max-states" in r.stdout
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", str(f)],
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
