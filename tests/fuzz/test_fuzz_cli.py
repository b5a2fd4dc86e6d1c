"""The command line under hostile and broken input (issue 14): never an internal error or
a traceback, an exit code in 0..4, an answer within the limits given, and nothing read
outside the import trees shown.

Each example writes its files in a fresh directory and runs ``fsmcheck`` in this process
(``fsmcheck.cli.main.main``, stdout and stderr captured), with generous ``--timeout`` and
``--max-states`` where a command takes them, so that a slow example ends with exit 3
instead of hanging the suite. ``FSMCHECK_FUZZ_EXAMPLES=N`` runs N examples per test
(the default run is a few hundred in all); a few fixed inputs also run through the
console script in a subprocess, as a user meets them.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsmcheck.cli.main import main

from ..cli.console import fsmcheck
from ..conftest import ROOT, SPECS
from . import inputs as I

EXAMPLES = int(os.environ.get("FSMCHECK_FUZZ_EXAMPLES", "0"))


def fuzz(default: int) -> settings:
    """hypothesis settings: ``default`` examples, or FSMCHECK_FUZZ_EXAMPLES."""
    return settings(max_examples=EXAMPLES or default, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


LIMITS = ["--timeout", "20", "--max-states", "2000"]
SECRET = "SECRET-4f1c9 root:x:0:0"  # outside the tree: must never be shown
LIB = "machine Lib {\n input a\n output y\n initial s\n s -> s when a / y\n}\n"
KISS2 = ".i 1\n.o 1\n.s 2\n1 a b 1\n0 a a 0\n- b a 0\n"
DOT = ('digraph g {\n __start0 [label="" shape=none]\n __start0 -> s0\n'
       ' s0 -> s1 [label="a / x"]\n s1 -> s0 [label="b / y"]\n}\n')
CORPUS = sorted([*SPECS.glob("*.fsm"), *(ROOT / "examples").glob("*.fsm"),
                 *(ROOT / "tests" / "data" / "bad").glob("*.fsm")])


@contextlib.contextmanager
def workspace() -> Iterator[Path]:
    """A fresh directory: ``work/`` (the current directory, with a library to import,
    a KISS2 and a DOT file, a sub-directory) beside ``outside/`` (a secret)."""
    with tempfile.TemporaryDirectory(prefix="fsmcheck-fuzz-") as tmp:
        work = Path(tmp) / "work"
        (work / "sub").mkdir(parents=True)
        (work / "lib.fsm").write_text(LIB)
        (work / "lib.kiss2").write_text(KISS2)
        (work / "lib.dot").write_text(DOT)
        (Path(tmp) / "outside").mkdir()
        (Path(tmp) / "outside" / "secret.fsm").write_text(SECRET + "\n")
        with contextlib.chdir(work):
            yield work


def run(*argv: str) -> tuple[int, str, str]:
    """``fsmcheck ARGV`` in this process, asserting what must hold of every run."""
    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", errors="replace")
    err = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as e:  # argparse: --help, a usage error
            code = e.code if isinstance(e.code, int) else 2
    out.flush()
    text = out.buffer.getvalue().decode("utf-8", "replace")  # type: ignore[attr-defined]
    errors = err.getvalue()
    assert "internal error" not in errors, (argv, errors)
    assert "Traceback" not in errors + text, (argv, errors)
    assert code in (0, 1, 2, 3, 4), (argv, code, errors)
    assert SECRET not in text + errors, argv
    return code, text, errors


def spec_commands(spec: str) -> st.SearchStrategy[list[str]]:
    """A command that loads ``spec``, with the limits it takes."""
    return st.one_of(
        st.sampled_from(["text", "json", "junit", "sarif", "github"]).map(
            lambda f: ["check", *LIMITS, "--format", f, spec]),
        st.just(["info", spec, "M", *LIMITS]),
        st.just(["render", spec, "M", "-o", "out.dot"]),
        st.sampled_from(["dot", "mermaid", "kiss2", "promela", "smv", "scxml"]).map(
            lambda f: ["export", spec, "M", "--format", f]),
        I.input_sequences.map(lambda seq: ["run", spec, "M", "--inputs", seq]),
        st.just(["tree", spec, "M", "--inputs", "a; b", "--max-nodes", "200"]),
        st.just(["wave", spec, "M", "--inputs", "a; a b", "-o", "out.vcd"]),
        st.just(["explore", spec, "M", "-o", "out.html", "--max-states", "200"]),
        st.just(["refines", spec, "M", "N", "--max-states", "2000"]),
        st.just(["minimise", spec, "M"]),
        st.just(["compose", spec, "S"]),
    )


@fuzz(120)
@given(st.data())
def test_generated_specs(data: st.DataObject) -> None:
    text = data.draw(I.spec_text(), "spec")
    with workspace():
        Path("spec.fsm").write_text(text, encoding="utf-8", errors="surrogatepass")
        run("check", *LIMITS, "spec.fsm")
        run(*data.draw(spec_commands("spec.fsm"), "command"))


@fuzz(120)
@given(st.data())
def test_mutated_specs(data: st.DataObject) -> None:
    source = data.draw(st.sampled_from(CORPUS), "file")
    text = data.draw(I.mutated(source.read_text(encoding="utf-8", errors="replace")), "text")
    with workspace() as work:
        for f in SPECS.glob("*.fsm"):  # what the corpus imports
            shutil.copy(f, work / f.name)
        Path("spec.fsm").write_bytes(text.encode("utf-8", "surrogatepass"))
        run("check", *LIMITS, "spec.fsm")
        run(*data.draw(spec_commands("spec.fsm"), "command"))


@fuzz(60)
@given(st.sampled_from(["ltl", "ctl"]).flatmap(lambda logic: st.tuples(
    st.just(logic), I.formulas(logic))), st.sampled_from(["text", "json"]))
def test_formulas(formula: tuple[str, str], fmt: str) -> None:
    logic, text = formula
    with workspace():
        Path("spec.fsm").write_text(
            "machine M {\n input a, b\n output y\n var c : 0..3 = 0\n initial s\n"
            f" s -> t when a / y\n t -> s when b do c := 1\n check {logic} {text}\n}}\n")
        run("check", *LIMITS, "--format", fmt, "spec.fsm")


@fuzz(30)
@given(I.deep_formulas(), st.sampled_from(["check", "info"]))
def test_deep_formulas(formula: tuple[str, str], command: str) -> None:
    logic, text = formula
    with workspace():
        Path("spec.fsm").write_text("machine M {\n input a, b\n var c : 0..3 = 0\n"
                                    f" initial s\n s -> s\n check {logic} {text}\n}}\n")
        argv = ["check", *LIMITS, "spec.fsm"] if command == "check" else [
            "info", "spec.fsm", "M"]
        code, _, err = run(*argv)
        assert code != 2 or "nested too deeply (limit" in err or "expected" in err


@fuzz(60)
@given(I.trace_text(), st.sampled_from(["explore", "render"]))
def test_traces(trace: str, command: str) -> None:
    with workspace():
        shutil.copy(SPECS / "traffic_light.fsm", "light.fsm")
        Path("trace.json").write_text(trace, encoding="utf-8", errors="surrogatepass")
        if command == "explore":
            run("explore", "light.fsm", "TrafficLight", "--trace", "trace.json", "-o",
                "out.html", "--max-states", "200")
        else:
            run("render", "light.fsm", "TrafficLight", "--highlight-trace", "trace.json",
                "-o", "out.dot")


@fuzz(60)
@given(I.log_text(), st.sampled_from(["text", "json"]))
def test_logs(log: tuple[str, str], fmt: str) -> None:
    suffix, text = log
    with workspace():
        shutil.copy(SPECS / "traffic_light.fsm", "light.fsm")
        Path("log" + suffix).write_text(text, encoding="utf-8", errors="surrogatepass")
        run("conform", "light.fsm", "TrafficLight", "log" + suffix, "--format", fmt)


@fuzz(40)
@given(I.input_sequences, st.sampled_from(["run", "tree", "wave"]))
def test_input_sequences(seq: str, command: str) -> None:
    with workspace():
        shutil.copy(SPECS / "traffic_light.fsm", "light.fsm")
        extra = {"run": [], "tree": ["--max-nodes", "200"], "wave": ["-o", "out.vcd"]}
        run(command, "light.fsm", "TrafficLight", "--inputs", seq, *extra[command])


# -- a few, as a user meets them: the console script in a subprocess ---------------------------

HOSTILE = {
    "600 not": "machine M {\n input a\n initial s\n s -> s when " + "!" * 600 + "a\n}\n",
    "500 and": "machine M {\n input a\n initial s\n s -> s when " + "(a && " * 500 + "a"
               + ")" * 500 + "\n}\n",
    "100 parentheses": "machine M {\n input a\n initial s\n s -> s\n check ltl "
                       + "(" * 101 + "a" + ")" * 101 + "\n}\n",
    "AG x 2000": "machine M {\n input a\n initial s\n s -> s\n check ctl " + "AG " * 2000
                 + "a\n}\n",
    "escape": 'machine M {\n output y : {"\x1b[2J"}\n initial s\n s -> s / y = "\x1b[2J"\n}\n',
    "CR only": "# old\rmachine M {\r input a\r initial s\r s -> s when a\r check receptive\r}\r",
    "passwd": 'import "/etc/passwd"\nmachine M {\n initial s\n s -> s\n}\n',
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_the_console_script_never_shows_a_traceback(name: str, tmp_path: Path) -> None:
    (tmp_path / "spec.fsm").write_bytes(HOSTILE[name].encode())
    for argv in (["check", "spec.fsm"], ["info", "spec.fsm", "M"]):
        proc = fsmcheck(*argv, cwd=tmp_path)  # asserts no traceback, no internal error
        assert proc.returncode in (0, 1, 2, 4), proc.stderr
        assert "\x1b" not in proc.stdout + proc.stderr
        assert "root:" not in proc.stdout + proc.stderr
