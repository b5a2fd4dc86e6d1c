"""Helpers for the picture tests: the CLI in a subprocess, and renderer skips."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fsmcheck.model.expr import Not, Signal, conj
from fsmcheck.model.machine import Machine
from fsmcheck.render.diagram import find_renderer

ROOT = Path(__file__).resolve().parents[2]
SPECS = ROOT / "specs"
EXAMPLE_1_10 = "timeR; timeR isCar; absent; timeG; timeY; absent"

RENDERER = find_renderer()
needs_renderer = pytest.mark.skipif(
    RENDERER is None,
    reason="no Graphviz program (dot or graphviz-pure): apt-get install graphviz, or "
           "pip install graphviz-pure (CI installs Graphviz, so these run there)")


def fsmcheck(*args: str, env: dict[str, str] | None = None,
             cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Run this checkout's ``fsmcheck`` (``python -m fsmcheck``) and capture its output."""
    full_env = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    full_env.pop("FSMCHECK_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "fsmcheck", *args], capture_output=True,
                          text=True, env=full_env, cwd=cwd or ROOT, timeout=300, check=False)


def assert_clean_error(done: subprocess.CompletedProcess[str], *needles: str) -> None:
    """Exit 2, a message on stderr (one error line, perhaps a hint), no traceback."""
    assert done.returncode == 2, (done.returncode, done.stdout, done.stderr)
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    errors = [ln for ln in lines if "error" in ln]
    assert len(errors) == 1, done.stderr
    assert all(ln.startswith(("hint:", "usage:", " ")) or "error" in ln for ln in lines), \
        done.stderr
    for n in needles:
        assert n in done.stderr, (n, done.stderr)


def ring_machine(n: int = 30, seed: int = 7) -> Machine:
    """A generated ``n``-state machine: a ring, random chords, self-loops (KISS2-sized)."""
    import random

    rng = random.Random(seed)
    states = [f"s{i}" for i in range(n)]
    transitions = []
    for i, s in enumerate(states):
        transitions.append((s, states[(i + 1) % n], conj(Signal("a"), Signal("b")), ["y"]))
        transitions.append((s, states[rng.randrange(n)], conj(Signal("a"), Not(Signal("b"))),
                            ["z"]))
        transitions.append((s, s, Not(Signal("a")), []))
    return Machine.build(f"Ring{n}", inputs=["a", "b"], outputs=["y", "z"], states=states,
                         initial=["s0"], transitions=transitions)
