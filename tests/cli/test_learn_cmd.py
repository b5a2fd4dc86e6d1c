"""``fsmcheck learn``: black-box learning with AALpy, checked against the specification.

The learned models and counterexamples are checked here with this file's own
references: the plain simulator's ``update`` on the specification, and the example
implementations run directly.
"""

from __future__ import annotations

import itertools
import json
import sys
from collections import deque
from pathlib import Path

import pytest

from fsmcheck.analyses.blackbox import QueryCache, parse_symbol_line
from fsmcheck.analyses.simulate import update
from fsmcheck.cli.main import main
from fsmcheck.lang.loader import load_file
from fsmcheck.model.machine import Machine, Symbol
from fsmcheck.model.signals import symbols

from ..conftest import ROOT

pytest.importorskip("aalpy")

TL = str(ROOT / "specs" / "traffic_light.fsm")
LIGHTS = "examples.light_impls"


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def same_behaviors(a: Machine, b: Machine) -> bool:
    """Product breadth-first search over every input symbol (deterministic machines)."""
    start = (a.initial[0], b.initial[0])
    seen, queue = {start}, deque([start])
    while queue:
        p, q = queue.popleft()
        for x in symbols(a.inputs):
            ra, rb = update(a, p, x), update(b, q, x)
            assert ra is not None and rb is not None
            if ra[1] != rb[1]:
                return False
            if (ra[0], rb[0]) not in seen:
                seen.add((ra[0], rb[0]))
                queue.append((ra[0], rb[0]))
    return True


def test_the_correct_light_is_learned_equivalent_to_traffic_light(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "learned.fsm"
    code, text, _err = run(capsys, "learn", f"{LIGHTS}:Light", "--spec", TL, "TrafficLight",
                           "-o", str(out), "--random-tests", "200")
    assert code == 0, text
    assert "Learned equivalent TrafficLight ... holds" in text
    learned = load_file(out).machine("Learned")
    assert len(learned.states) == 3
    assert same_behaviors(learned, load_file(TL).machine("TrafficLight"))


def test_the_tired_light_is_caught_after_its_fifth_cycle(
        capsys: pytest.CaptureFixture[str]) -> None:
    code, text, _err = run(capsys, "learn", f"{LIGHTS}:TiredLight", "--spec", TL,
                           "TrafficLight", "--format", "json", "--random-tests", "300")
    assert code == 1
    data = json.loads(text)
    assert data["status"] == "fails" and data["counterexample"]["replayed"]
    steps = data["counterexample"]["steps"]
    inputs = [frozenset(s["input"]) for s in steps]
    outputs = [frozenset(s["output"]) for s in steps]
    # The implementation itself produces it...
    from examples.light_impls import TiredLight
    impl = TiredLight()
    assert [frozenset(impl.react(x)) for x in inputs] == outputs
    # ...and the specification cannot, first at the last step: green on timeG, no yellow.
    tl = load_file(TL).machine("TrafficLight")
    state, matched = "red", 0
    for x, y in zip(inputs, outputs, strict=True):
        r = update(tl, state, x)
        assert r is not None
        if r[1] != y:
            break
        state, matched = r[0], matched + 1
    assert matched == len(steps) - 1 and state == "green" and outputs[-1] == {"sigR"}
    assert sum(1 for y in outputs if y == {"sigY"}) == 5  # five cycles through yellow


def test_the_text_report_shows_the_step_where_the_spec_runs_out(
        capsys: pytest.CaptureFixture[str]) -> None:
    code, text, _err = run(capsys, "learn", f"{LIGHTS}:TiredLight", "--spec", TL,
                           "TrafficLight", "--random-tests", "300")
    assert code == 1
    assert "counterexample, replayed on examples.light_impls:TiredLight:" in text
    assert "16    {timeG}         {sigR}  {green}" in text
    assert "at step 16 no state of TrafficLight can react so" in text
    assert "membership" in text and "equivalence" in text and "the target ran" in text


TOGGLE = """machine Toggle {
    input t
    output on, off
    initial a
    a -> b when t / on
    a -> a else / off
    b -> a when t / off
    b -> b else / on
}
"""

PROGRAM = """import sys, time
state = False
for line in sys.stdin:
    line = line.strip()
    if line == "reset":
        state = False
        continue
    if line == "t":
        state = not state
    if MODE == "hang" and line == "t" and not state:
        time.sleep(30)
    if MODE == "crash" and line == "t" and not state:
        sys.exit("boom")
    if MODE == "chatty":  # more than a pipe holds, at every reaction
        print("debug: " + "x" * 100_000, file=sys.stderr, flush=True)
    print("on" if state else "off", flush=True)
"""


def _program(tmp_path: Path, mode: str) -> str:
    path = tmp_path / f"toggle_{mode}.py"
    path.write_text(f"MODE = {mode!r}\n" + PROGRAM)
    return f"{sys.executable} {path}"


@pytest.mark.parametrize("mode", ["ok", "chatty"])  # chatty: its standard error is drained
def test_a_command_target_is_learned(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                     mode: str) -> None:
    spec = tmp_path / "toggle.fsm"
    spec.write_text(TOGGLE)
    code, text, _err = run(capsys, "learn", "--command", _program(tmp_path, mode), "--reset",
                           "reset", "--spec", str(spec), "Toggle", "--random-tests", "20",
                           "--target-timeout", "3")
    assert code == 0, text
    assert "Learned equivalent Toggle ... holds" in text


@pytest.mark.parametrize(("mode", "words"), [("hang", "did not answer within 1 s (hung)"),
                                              ("crash", "exited with code 1")])
def test_a_hung_or_crashing_command_names_the_inputs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], mode: str, words: str) -> None:
    spec = tmp_path / "toggle.fsm"
    spec.write_text(TOGGLE)
    code, _text, err = run(capsys, "learn", "--command", _program(tmp_path, mode),
                           "--target-timeout", "1", "--spec", str(spec), "Toggle")
    assert code == 2
    assert words in err
    assert "on the inputs {t}; {t}" in err  # the second t turns it off: there it fails
    if mode == "crash":
        assert "boom" in err


def test_a_raising_python_target_names_the_inputs(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "flaky_light.py").write_text(
        "class Flaky:\n"
        "    def __init__(self):\n        self.n = 0\n"
        "    def react(self, inputs):\n"
        "        self.n += 1\n"
        "        if self.n == 3:\n            raise RuntimeError('third reaction')\n"
        "        return {'sigR'}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    code, _text, err = run(capsys, "learn", "flaky_light:Flaky", "--spec", TL, "TrafficLight")
    assert code == 2
    assert "raised RuntimeError: third reaction, on the inputs " in err
    assert err.split("on the inputs ")[1].count(";") == 2  # the three inputs of the run
    code, _text, err = run(capsys, "learn", "no_such_module:make", "--spec", TL,
                           "TrafficLight")
    assert code == 2 and "cannot import no_such_module" in err


class _Counting:
    description = "counting"

    def __init__(self) -> None:
        self.resets = 0
        self.n = 0

    def reset(self) -> None:
        self.resets += 1
        self.n = 0

    def react(self, x: Symbol, history: object) -> Symbol:
        self.n += 1
        return frozenset({f"o{self.n}"}) if x else frozenset()

    def close(self) -> None:
        pass


def test_the_cache_answers_prefixes_and_counts_what_reaches_the_target() -> None:
    target = _Counting()
    cache = QueryCache(target)
    a, b = frozenset({"a"}), frozenset()
    word = [a, b, a]
    full = cache.query(word)
    assert full == [frozenset({"o1"}), b, frozenset({"o3"})]
    for k in range(4):
        assert cache.query(word[:k]) == full[:k]
    assert (cache.runs, cache.steps, target.resets) == (1, 3, 1)
    assert cache.hits == 4
    cache.run(word)  # a replay reaches the target
    assert (cache.runs, target.resets) == (2, 2)


def test_output_lines() -> None:
    cases = {"sigR sigG": {"sigR", "sigG"}, "{sigR, sigG}": {"sigR", "sigG"},
             "absent": set(), "": set(), "  sigY\n": {"sigY"}}
    for line, want in cases.items():
        assert parse_symbol_line(line) == frozenset(want)
    for bad in ("1x", "a-b", "{a, b"):
        assert parse_symbol_line(bad) is None
    assert list(itertools.islice(symbols(["t"]), 2)) == [frozenset(), frozenset({"t"})]
