"""``--workers`` and ``--scheduler`` end to end: the same verdicts, messages and
counterexamples as one worker, the workers' statistics in the JSON, a note that says
what ran partitioned, and a clear error for a bad value."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ..compose.helpers import lights_text
from .test_limits import ROOT, run

CHECKS = """    check never l1.green && l2.yellow
    check always !(sigG1 && sigG2)
    check reachable l2.yellow
    check not reachable l2.broken
}
"""


@pytest.fixture(scope="module")
def spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    text = lights_text(2, 3).replace("initial red\n",
                                     "initial red\n    red -> broken when isCar && !isCar\n")
    path = tmp_path_factory.mktemp("workers") / "lights.fsm"
    path.write_text(text.removesuffix("}\n") + CHECKS)
    return path


def results(spec: Path, *options: str) -> tuple[list[dict[str, object]], str]:
    proc = run("check", spec, "--format", "json", *options)
    assert proc.returncode == 1, proc.stderr  # two checks fail
    out: list[dict[str, object]] = json.loads(proc.stdout)["results"]
    return out, proc.stderr


@pytest.mark.parametrize("options", [["--workers", "2"], ["--scheduler", "local:2"]])
def test_check_on_workers_gives_the_single_verdicts(spec: Path, options: list[str]) -> None:
    if options[0] == "--scheduler":  # one check: each level is a few Dask round trips
        pytest.importorskip("distributed", reason="the dask extra is not installed")
        options = [*options, "-k", "never"]
    single, _ = results(spec, *options[2:])
    parted, notes = results(spec, *options)
    assert single[0]["status"] == "fails"
    assert len(single[0]["counterexample"]["steps"]) > 1  # type: ignore[index]
    if len(single) > 1:
        assert [r["status"] for r in single] == ["fails", "fails", "holds", "holds"]
    for a, b in zip(single, parted, strict=True):
        assert (a["status"], a["message"], a.get("counterexample")) == \
            (b["status"], b["message"], b.get("counterexample"))
        stats = b["statistics"]
        assert isinstance(stats, dict) and stats["parallel"]["workers"] == 2
        assert len(stats["parallel"]["worker_memory"]) == 2
    assert f"{len(single)} search{'es' if len(single) > 1 else ''} ran partitioned on" in notes
    assert "ltl liveness, ctl, refinement and the other checks run on one worker" in notes


def test_info_on_workers_and_bad_values(spec: Path) -> None:
    proc = run("info", spec, "Lights", "--workers", "2")
    assert proc.returncode == 0
    assert "reachable:   81 states" in proc.stdout  # (3K)^N
    assert "workers:     2 (processes, shared memory)" in proc.stdout
    bad = run("info", spec, "Lights", "--workers", "0")
    assert bad.returncode == 2
    assert "--workers must be a number of workers (1 or more) or auto, got '0'" in bad.stderr


@pytest.mark.parametrize(("n", "engine"), [(22, "shared memory"), (27, "owners")])
def test_the_memory_limit_holds_inside_the_workers(tmp_path: Path, n: int,
                                                   engine: str) -> None:
    """n toggles: every state has 2^n reactions, so a worker builds one chunk's
    reactions (hundreds of MB) before the driver can look between levels; the workers
    test their share of ``--max-memory`` while they build it (without it, one was killed
    and the command ended in an internal error). 2^27 possible states are too many for
    shared memory: the owners' partitions take them."""
    members = ", ".join(f"t{k} = T(x -> x{k}, y -> y{k})" for k in range(n))
    spec = tmp_path / "toggles.fsm"
    spec.write_text("machine T {\n  input x\n  output y\n  initial a\n  a -> b when x / y\n"
                    "  a -> a else\n  b -> a when x\n  b -> b else\n}\n"
                    f"system Toggles {{\n  compose {members}\n  check never t0.a && t0.b\n}}\n")
    proc = run("check", spec, "--workers", "2", "--max-memory", "1G", "--format", "json")
    assert proc.returncode == 3, proc.stderr
    result = json.loads(proc.stdout)["results"][0]
    assert result["status"] == "unknown" and "--max-memory" in result["message"]
    assert result["statistics"]["parallel"]["exchange"] == \
        ("shared memory" if engine == "shared memory" else "processes")
    assert "internal error" not in proc.stderr


def _searching(tmp_path: Path) -> subprocess.Popen[str]:
    """``fsmcheck info`` of lights 4 28 (49.8 M packed states, partitioned by default,
    seconds long) in a session of its own, once its search has reported progress: its
    worker process is running."""
    spec = tmp_path / "lights.fsm"
    spec.write_text(lights_text(4, 28))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    p = subprocess.Popen([sys.executable, "-m", "fsmcheck", "info", str(spec)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                         start_new_session=True)
    assert p.stderr is not None
    first = p.stderr.readline()
    assert "exploring" in first, first
    return p


def test_ctrl_c_stops_the_workers_without_a_traceback(tmp_path: Path) -> None:
    """Ctrl-C reaches the whole process group: the driver says it was interrupted
    (exit 130), the worker processes stop with it, and none prints a traceback (they
    once died printing KeyboardInterrupt's)."""
    p = _searching(tmp_path)
    os.killpg(p.pid, signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (out, err)
    assert err.strip() == "fsmcheck: interrupted" and "Traceback" not in err, err
    assert "reachable" not in out


def test_a_worker_killed_is_an_error_that_says_so(tmp_path: Path) -> None:
    """A worker process killed (by the system for want of memory, say) ends the command
    with an error that says what happened and what to do, exit 2: not an internal error
    (it once was: ConnectionResetError)."""
    p = _searching(tmp_path)
    worker = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True,
                            check=True).stdout.split()[0]
    os.kill(int(worker), signal.SIGKILL)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 2, (out, err)
    assert err.startswith("error: a worker process of the partitioned search died"), err
    assert "hint: --workers 1" in err and "internal error" not in err, err
    assert "reachable" not in out
