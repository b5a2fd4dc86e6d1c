"""The command line starts without z3: only a check that needs it loads it (guards over
a few pure signals are decided by a truth table, tests/analyses/test_truth_table.py)."""

from __future__ import annotations

import os
import subprocess
import sys

from ..conftest import ROOT

PROBE = """
import sys
from fsmcheck.cli.main import main
assert "z3" not in sys.modules, "z3 imported at start-up"
code = main(["run", "specs/traffic_light.fsm", "TrafficLight", "--inputs", "timeR"])
assert code == 0 and "z3" not in sys.modules, "z3 imported by run"
code = main(["check", "specs/traffic_light.fsm"])
assert code == 0 and "z3" not in sys.modules, "z3 imported for guards over pure signals"
code = main(["check", "specs/environment.fsm"])
assert code == 0 and "z3" in sys.modules, "check deterministic (with variables) did not use z3"
"""


def test_z3_is_loaded_only_when_a_check_needs_it() -> None:
    proc = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, proc.stderr
