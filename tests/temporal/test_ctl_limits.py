"""CTL under limits: ``--max-states``, ``--timeout`` and ``--max-memory`` end a check as
``unknown`` with what was done, wherever they are reached (the exploration, the reaction
arrays, the fixpoints), and the command line exits 3."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from unittest import mock

from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import Limits, explore
from fsmcheck.lang import formula as T
from fsmcheck.temporal.ctl import check_ctl

from ..compose.helpers import lights, lights_text

SYSTEM = lights(3, 4).systems["Lights"]  # 1,728 states
FORMULA = T.parse("AG (l1.red -> AF l1.green)", "ctl")


class _Late:
    """A stand-in for the time module whose clock is always past any deadline."""

    @staticmethod
    def monotonic() -> float:
        return float("inf")


def test_the_state_limit() -> None:
    r = check_ctl(SYSTEM, FORMULA, limits=Limits(max_states=100))
    assert r.status == "unknown"
    assert "--max-states" in r.message and "states" in r.message


def test_the_time_limit_while_the_reactions_are_listed() -> None:
    with mock.patch("fsmcheck.engine.graph.time", _Late):
        r = check_ctl(SYSTEM, FORMULA, limits=Limits(timeout=60))
    assert r.status == "unknown"
    assert "--timeout" in r.message and "listing the reactions of 1,728 states" in r.message


def test_the_time_limit_during_the_fixpoints() -> None:
    with mock.patch("fsmcheck.temporal.ctl_graph.time", _Late):
        r = check_ctl(SYSTEM, FORMULA, limits=Limits(timeout=60))
    assert r.status == "unknown"
    assert "--timeout" in r.message and "while evaluating" in r.message
    assert "1,728 states" in r.message  # the statistics of the exploration


def test_the_memory_limit() -> None:
    search = explore(StateSpace(SYSTEM))
    r = check_ctl(SYSTEM, FORMULA, limits=Limits(max_memory=search.memory + 1_000))
    assert r.status == "unknown"
    assert "--max-memory" in r.message and "listing the reactions" in r.message
    assert check_ctl(SYSTEM, FORMULA, limits=Limits(max_memory=10**9)).status == "fails"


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
