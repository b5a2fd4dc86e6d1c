"""Running the installed console script ``fsmcheck`` as a user does."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

from ..conftest import ROOT


def fsmcheck(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    """``fsmcheck ARGS`` in ``cwd``; stdout and stderr captured as text.

    PYTHONPATH points at this checkout, so that the console script runs this tree's code
    even when another checkout of fsmcheck is the one installed in editable mode.
    """
    exe = shutil.which("fsmcheck")
    assert exe, "the fsmcheck console script is not installed: pip install -e '.[test]'"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env.pop("FSMCHECK_DEBUG", None)
    proc = subprocess.run([exe, *args], cwd=cwd, capture_output=True, text=True, env=env,
                          timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr
    assert "internal error" not in proc.stderr, proc.stderr
    return proc


def fsmcheck_json(*args: str, cwd: Path = ROOT) -> tuple[int, Any]:
    proc = fsmcheck(*args, "--format", "json", cwd=cwd)
    return proc.returncode, json.loads(proc.stdout)
