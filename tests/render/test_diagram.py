"""State diagrams: DOT conventions, escaping, highlighting, rendering, the CLI."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import given, settings

from fsmcheck.analyses.simulate import run
from fsmcheck.cli.inputs import parse_inputs
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine, Transition
from fsmcheck.model.trace import Step, Trace
from fsmcheck.render import diagram, notebook
from fsmcheck.render.diagram import machine_dot, render_dot

from ..random_machines import machines_with_variables
from .conftest import (
    EXAMPLE_1_10,
    RENDERER,
    ROOT,
    SPECS,
    assert_clean_error,
    fsmcheck,
    needs_renderer,
    ring_machine,
)

SVG = "{http://www.w3.org/2000/svg}"
SEED = [("traffic_light.fsm", "TrafficLight"), ("cars.fsm", "Cars"),
        ("light_order.fsm", "LightOrder")]


def traffic_light() -> Machine:
    return load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")


def edges(dot: str) -> list[tuple[str, str, str]]:
    """(tail, head, attributes) of every edge line of a DOT text."""
    out = []
    for line in dot.splitlines():
        m = re.match(r'\s*("(?:[^"\\]|\\.)*"|\w+) -> ("(?:[^"\\]|\\.)*"|\w+)(?: \[(.*)\])?$',
                     line)
        if m:
            out.append((m.group(1), m.group(2), m.group(3) or ""))
    return out


def svg_texts(svg: bytes | str) -> list[str]:
    root = ET.fromstring(svg)
    return [t.text or "" for t in root.iter(f"{SVG}text")]


# -- the DOT text ---------------------------------------------------------------------------


def test_traffic_light_labels_are_the_seeds_notation() -> None:
    dot = machine_dot(traffic_light())
    assert "rankdir=LR" in dot
    labels = {(t, h): a for t, h, a in edges(dot)}
    # Figure 1.5 as figures.md writes it.
    assert labels[("red", "green")] == 'label="timeR ∧ isCar / sigG"'
    assert labels[("red", "red")] == 'label="else / sigR"'
    assert labels[("green", "yellow")] == 'label="timeG / sigY"'
    assert labels[("yellow", "yellow")] == 'label="else / sigY"'
    assert len(edges(dot)) == 6 + 1  # six transitions and the initial arrow


def test_initial_states_get_an_arrow_from_a_point() -> None:
    cars = load_file(SPECS / "cars.fsm").machine("Cars")
    dot = machine_dot(cars)
    points = re.findall(r"^\s*(\w+) \[label=\"\" shape=point", dot, re.M)
    assert len(points) == 2
    heads = sorted(h for t, h, _a in edges(dot) if t in points)
    assert heads == ["car", "noCar"]


def test_parallel_transitions_are_merged_into_one_multiline_edge() -> None:
    m = load_text("""machine P {
        input a, b
        output x
        initial s
        s -> t when a / x
        s -> t when b && !a
        s -> s else
        t -> s
    }""").machine("P")
    dot = machine_dot(m)
    st = [a for t, h, a in edges(dot) if (t, h) == ("s", "t")]
    assert len(st) == 1
    assert st[0] == 'label="a / x\\lb ∧ ¬a\\l"'


def test_states_without_outgoing_transitions_are_marked() -> None:
    m = load_text("""machine D {
        input go
        initial a
        a -> b when go
        a -> a else
    }""").machine("D")
    dot = machine_dot(m)
    node_b = next(ln for ln in dot.splitlines() if ln.strip().startswith("b ["))
    node_a = next(ln for ln in dot.splitlines() if ln.strip().startswith("a ["))
    assert "peripheries=2" in node_b and "no outgoing transitions" in node_b
    assert "peripheries" not in node_a
    assert "double border: no outgoing transitions" in dot
    assert "double border" not in machine_dot(traffic_light())


def test_extended_state_shows_assignments_and_variables() -> None:
    m = load_text("""machine C {
        output tick
        var n : 0..3 = 0
        initial run
        run -> run when n == 3 / tick do n := 0
        run -> run else do n := n + 1
    }""").machine("C")
    dot = machine_dot(m)
    assert "n = 3 / tick do n := 0" in dot.replace("==", "=")
    assert "else do n := n + 1" in dot
    assert "n : 0..3 = 0" in dot


NASTY = ['a"b', "<x>", "back\\slash", "<b>bold</b>", "two words"]


def nasty_machine() -> Machine:
    return Machine.build("Nasty", inputs=["go"], outputs=[], states=NASTY,
                         initial=['a"b'],
                         transitions=[(NASTY[i], NASTY[i + 1], None, [])
                                      for i in range(len(NASTY) - 1)])


def test_names_are_escaped_in_dot() -> None:
    dot = machine_dot(nasty_machine())
    assert '"<x>" [label="<x>"]' in dot  # quoted: not an HTML label
    assert '"a\\"b" [label="a\\"b"]' in dot
    assert '"back\\\\slash" [label="back\\\\slash"' in dot  # a literal backslash
    assert "<<" not in dot


@needs_renderer
def test_names_are_escaped_in_svg() -> None:
    svg = render_dot(machine_dot(nasty_machine()), "svg")
    texts = svg_texts(svg)
    for name in NASTY:
        assert name in texts, (name, texts)


# -- highlighting a trace ------------------------------------------------------------------


def test_highlighted_trace_numbers_the_steps_on_taken_edges() -> None:
    m = traffic_light()
    trace = run(m, parse_inputs(EXAMPLE_1_10))
    dot = machine_dot(m, Trace.from_json(json.loads(json.dumps(trace.to_json()))))
    labels = {(t, h): a for t, h, a in edges(dot)}
    # Example 1.10: red (else) at steps 0 and 5, red -> green at 1, green (else) at 2,
    # green -> yellow at 3, yellow -> red at 4; yellow's self-loop is not taken.
    assert "else / sigR [steps 0, 5]" in labels[("red", "red")]
    assert "timeR ∧ isCar / sigG [step 1]" in labels[("red", "green")]
    assert "else / sigG [step 2]" in labels[("green", "green")]
    assert "[step 3]" in labels[("green", "yellow")]
    assert "[step 4]" in labels[("yellow", "red")]
    assert "step" not in labels[("yellow", "yellow")]
    assert "gray" in labels[("yellow", "yellow")]
    assert "penwidth" in labels[("red", "green")]


def test_highlighting_something_that_is_not_a_trace_is_a_usage_error() -> None:
    m = traffic_light()
    bad = Trace((Step("red", frozenset({"timeR"}), frozenset({"sigG"})),), "green")
    with pytest.raises(FsmUsageError, match="not a trace of TrafficLight"):
        machine_dot(m, bad)
    with pytest.raises(FsmUsageError, match="'blue', which is not a state"):
        machine_dot(m, Trace((), "blue"))


# -- rendering -----------------------------------------------------------------------------


@needs_renderer
@pytest.mark.parametrize(("file", "name"), SEED)
def test_seed_machines_render_to_svg_with_every_state(file: str, name: str) -> None:
    m = load_file(SPECS / file).machine(name)
    texts = svg_texts(render_dot(machine_dot(m), "svg"))
    for s in m.states:
        assert s in texts


@needs_renderer
def test_a_thirty_state_machine_renders() -> None:
    m = ring_machine(30)
    svg = render_dot(machine_dot(m), "svg")
    texts = svg_texts(svg)
    assert all(s in texts for s in m.states)
    assert b"Generated by graphviz" not in svg  # no version in the output


@needs_renderer
def test_png_is_a_png() -> None:
    assert render_dot(machine_dot(traffic_light()), "png").startswith(b"\x89PNG\r\n\x1a\n")


@pytest.mark.skipif(RENDERER is None or "pdf" not in RENDERER.formats,
                    reason="PDF needs Graphviz's dot (apt-get install graphviz)")
def test_pdf_is_a_pdf() -> None:
    assert render_dot(machine_dot(traffic_light()), "pdf").startswith(b"%PDF")


def test_without_a_renderer_the_message_says_how_to_install_one(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(diagram, "find_renderer", lambda prefer=None: None)
    with pytest.raises(FsmUsageError) as info:
        render_dot(machine_dot(traffic_light()), "svg")
    text = info.value.render()
    assert "needs Graphviz's 'dot' program" in text
    assert "apt-get install graphviz" in text and "pip install graphviz-pure" in text


def test_graphviz_pure_cannot_write_pdf() -> None:
    pure = diagram.Renderer("graphviz-pure", "/nonexistent/graphviz-pure", ("svg", "png"))
    with pytest.raises(FsmUsageError, match=r"cannot write \.pdf"):
        render_dot("digraph {}", "pdf", pure)


def test_notebook_bundle_never_raises(monkeypatch: pytest.MonkeyPatch) -> None:
    m = traffic_light()
    monkeypatch.setattr(diagram, "find_renderer", lambda prefer=None: None)
    bundle = notebook.mimebundle(m)
    assert "image/svg+xml" not in bundle
    assert bundle["text/vnd.graphviz"].startswith("digraph TrafficLight")
    assert notebook.svg(m) is None


@needs_renderer
def test_notebook_svg_is_the_diagram() -> None:
    svg = notebook.svg(traffic_light())
    assert svg is not None and "yellow" in svg_texts(svg)


@needs_renderer
def test_ipython_shows_a_machine_as_its_diagram() -> None:
    shell_module = pytest.importorskip("IPython.core.interactiveshell")
    import fsmcheck

    shell = shell_module.InteractiveShell.instance()
    fsmcheck.load_ipython_extension(shell)
    data, _ = shell.display_formatter.format(traffic_light())
    assert "yellow" in svg_texts(data["image/svg+xml"])
    assert data["text/vnd.graphviz"].startswith("digraph TrafficLight")


# -- the command ---------------------------------------------------------------------------


@needs_renderer
@pytest.mark.parametrize("ext", ["svg", "png", "dot"])
def test_render_command_writes_each_format(tmp_path: Path, ext: str) -> None:
    out = tmp_path / f"tl.{ext}"
    done = fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight", "-o", str(out))
    assert done.returncode == 0, done.stderr
    data = out.read_bytes()
    if ext == "svg":
        assert {"red", "green", "yellow"} <= set(svg_texts(data))
    elif ext == "png":
        assert data.startswith(b"\x89PNG")
    else:
        assert data.decode() == machine_dot(traffic_light())


def test_render_to_dot_needs_no_renderer(tmp_path: Path) -> None:
    out = tmp_path / "tl.dot"
    done = fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight", "-o", str(out),
                    env={"FSMCHECK_DOT": "no-such-dot-program"})
    assert done.returncode == 0, done.stderr
    assert out.read_text().startswith("digraph TrafficLight")
    stdout = fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight")
    assert stdout.stdout == machine_dot(traffic_light())


def test_render_without_dot_says_so_and_how_to_fix_it(tmp_path: Path) -> None:
    out = tmp_path / "tl.svg"
    done = fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight", "-o", str(out),
                    env={"FSMCHECK_DOT": "no-such-dot-program"})
    assert_clean_error(done, "needs Graphviz's 'dot' program", "apt-get install graphviz")
    assert not out.exists()


@needs_renderer
def test_render_highlight_trace_from_run_json(tmp_path: Path) -> None:
    trace = fsmcheck("run", "specs/traffic_light.fsm", "TrafficLight", "--inputs",
                     EXAMPLE_1_10, "--format", "json")
    assert trace.returncode == 0, trace.stderr
    path = tmp_path / "trace.json"
    path.write_text(trace.stdout)
    out = tmp_path / "tl.svg"
    done = fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight", "-o", str(out),
                    "--highlight-trace", str(path))
    assert done.returncode == 0, done.stderr
    assert "else / sigR [steps 0, 5]" in svg_texts(out.read_bytes())


def test_render_bad_arguments(tmp_path: Path) -> None:
    tl = ("specs/traffic_light.fsm",)
    assert_clean_error(fsmcheck("render", *tl, "TrafficLite", "-o", str(tmp_path / "x.dot")),
                       "no machine 'TrafficLite'", "did you mean 'TrafficLight'?")
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o", str(tmp_path / "x.gif")),
                       "'.gif' is not a supported output format")
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o",
                                str(tmp_path / "nowhere" / "x.dot")), "cannot write")
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o", str(tmp_path / "x")),
                       "no extension")
    (tmp_path / "d.svg").mkdir()
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o", str(tmp_path / "d.svg")),
                       "it is a directory")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o", str(tmp_path / "x.dot"),
                                "--highlight-trace", str(bad)), "not a JSON trace")
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"steps": [{"state": "red", "input": [], "output": ["sigG"]}],
                                 "final": "green"}))
    assert_clean_error(fsmcheck("render", *tl, "TrafficLight", "-o", str(tmp_path / "x.dot"),
                                "--highlight-trace", str(other)), "not a trace of TrafficLight")


def test_a_systems_states_are_boxes_with_one_line_per_member() -> None:
    from .test_wave import SYSTEM

    m = load_text(SYSTEM).machine("S")
    dot = machine_dot(m, run(m, [frozenset()] * 2))
    assert 'label="A.a0\\lB.b0\\l"' in dot
    assert "shape=box" in dot and "shape=circle" not in dot
    assert "true / x, y [step 0]" in dot


def test_reachable_view_of_an_extended_machine() -> None:
    m = load_text("""machine C {
        input go
        output tick
        var n : 0..3 = 0
        initial run
        run -> run when go && n == 2 / tick do n := 0
        run -> run when go && n != 2 do n := n + 1
        run -> run when !go
    }""").machine("C")
    view = diagram.reachable_dot(m)
    assert (view.states, view.truncated) == (3, False)  # n = 0, 1, 2; 3 is never reached
    assert 'r2 [label="run\\ln=2\\l"]' in view.dot
    assert "r2 -> r0" in view.dot and "go ∧ n = 2 / tick" in view.dot.replace("==", "=")
    cut = diagram.reachable_dot(m, max_states=2)
    assert (cut.states, cut.truncated) == (2, True)


def test_render_reachable_command(tmp_path: Path) -> None:
    from .test_wave import SYSTEM

    spec = tmp_path / "s.fsm"
    spec.write_text(SYSTEM)
    done = fsmcheck("render", str(spec), "S", "--reachable")
    assert done.returncode == 0, done.stderr
    assert "2 states" in done.stdout and "/ x, y" in done.stdout
    cut = fsmcheck("render", str(spec), "S", "--reachable", "--max-states", "1")
    assert cut.returncode == 3 and "--max-states" in cut.stderr


COUNTER = """machine Counter {
    input up
    output top
    var n : 0..1000000 = 0
    initial s
    s -> s when up && n < 1000000 do n := n + 1
    s -> s when up && n == 1000000 / top do n := 0
    s -> s when !up
}"""


@pytest.mark.parametrize(("limit", "option"), [
    (["--max-states", "20"], "the state limit (--max-states)"),
    (["--max-states", "100000000", "--timeout", "0.3"], "the time limit (--timeout)"),
    (["--max-states", "100000000", "--max-memory", "1M"], "the memory limit (--max-memory)"),
])
def test_render_reachable_honours_the_limits(tmp_path: Path, limit: list[str],
                                             option: str) -> None:
    spec = tmp_path / "c.fsm"
    spec.write_text(COUNTER)
    out = tmp_path / "c.dot"
    p = fsmcheck("render", str(spec), "Counter", "--reachable", *limit, "-o", str(out))
    assert p.returncode == 3, p.stderr
    stats = re.search(rf"cut at (\d+) reachable states by {re.escape(option)}: explored "
                      r"([\d,]+) states, ([\d,]+) reactions, depth (\d+) in [\d.]+ s", p.stderr)
    assert stats is not None, p.stderr
    drawn = int(stats.group(1))
    assert out.read_text().count("[label=\"s\\ln=") == drawn  # the states found, drawn
    assert f"{drawn} states (cut at" in out.read_text() or "stopped at" in out.read_text()


def _reachable_reference(m: Machine) -> tuple[set[str], dict[tuple[str, str], set[str]]]:
    """The reachable (mode, valuation) pairs of a machine as node labels, and the lines
    of the edge between two of them: breadth first over every input symbol with the
    simulator; a transition's line is ``/ outputs`` when every input symbol takes it
    there, its label otherwise, and stuttering is ``absent / (stutter)``."""
    from fsmcheck.analyses.simulate import reactions
    from fsmcheck.model.signals import symbols

    def name(state: str, vals: tuple[tuple[str, int | bool], ...]) -> str:
        text = ", ".join(f"{k}={str(v).lower()}" for k, v in vals)
        return f"{state}\\l{text}\\l" if vals else f"{state}\\l"

    start = tuple((v.name, v.initial) for v in m.variables)
    seen = {(s, start) for s in m.initial}
    todo = list(seen)
    every = list(symbols(m.inputs))
    taking: dict[tuple[str, str, Transition | None], set[frozenset[str]]] = {}
    while todo:
        state, vals = todo.pop()
        for x in every:
            for r in reactions(m, state, x, vals):
                if r.violation:
                    continue
                key = (name(state, vals), name(r.target, r.valuation), r.transition)
                taking.setdefault(key, set()).add(x)
                if (r.target, r.valuation) not in seen:
                    seen.add((r.target, r.valuation))
                    todo.append((r.target, r.valuation))
    lines: dict[tuple[str, str], set[str]] = {}
    for (a, b, t), xs in taking.items():
        if t is None:
            line = "absent / (stutter)"
        elif len(xs) == len(every):
            line = "/ " + (", ".join(sorted(t.outputs)) or "absent")
        else:
            line = t.label
        lines.setdefault((a, b), set()).add(line)
    return {name(s, v) for s, v in seen}, lines


@settings(max_examples=60, deadline=None)
@given(machines_with_variables())
def test_the_reachable_view_draws_every_reachable_state_and_transition(m: Machine) -> None:
    view = diagram.reachable_dot(m)
    labels = dict(re.findall(r'^\s*(r\d+) \[label="((?:[^"\\]|\\.)*)"', view.dot, re.M))
    want_nodes, want_lines = _reachable_reference(m)
    assert not view.truncated and view.states == len(want_nodes)
    assert sorted(labels.values()) == sorted(want_nodes)
    drawn: dict[tuple[str, str], set[str]] = {}
    for a, b, text in re.findall(r'^\s*(r\d+) -> (r\d+) \[label=("(?:[^"\\]|\\.)*"|\S+)\]',
                                 view.dot, re.M):
        text = text[1:-1].replace('\\"', '"') if text.startswith('"') else text
        drawn[(labels[a], labels[b])] = {line for line in text.split("\\l") if line}
    assert drawn == want_lines


def test_read_trace_accepts_run_and_check_json(tmp_path: Path) -> None:
    from fsmcheck.cli.render_cmd import read_trace

    trace = run(traffic_light(), parse_inputs("timeR; timeR isCar"))
    shapes = {
        "run.json": trace.to_json(),
        "all.json": {"traces": [trace.to_json()], "truncated": False},
        "refines.json": {"subject": "TrafficLight", "counterexample": trace.to_json()},
        "check.json": {"results": [
            {"subject": "Other", "counterexample": {"steps": [], "final": "x"}},
            {"subject": "TrafficLight", "counterexample": trace.to_json()}]},
    }
    for name, data in shapes.items():
        path = tmp_path / name
        path.write_text(json.dumps(data))
        assert read_trace(str(path), "TrafficLight").states == trace.states, name
    path = tmp_path / "two.json"
    path.write_text(json.dumps({"traces": [trace.to_json()] * 2}))
    with pytest.raises(FsmUsageError, match="holds 2 traces"):
        read_trace(str(path), "TrafficLight")
    path.write_text(json.dumps({"steps": "nope"}))
    with pytest.raises(FsmUsageError, match="not a trace"):
        read_trace(str(path), "TrafficLight")


def test_graphviz_pure_png_gets_the_fsm_notation(monkeypatch: pytest.MonkeyPatch) -> None:
    import subprocess

    seen: list[bytes] = []

    def fake_run(cmd: list[str], input: bytes, **kw: object) -> subprocess.CompletedProcess[bytes]:
        seen.append(input)
        return subprocess.CompletedProcess(cmd, 0, b"\x89PNG", b"")

    monkeypatch.setattr(diagram.subprocess, "run", fake_run)
    pure = diagram.Renderer("graphviz-pure", "graphviz-pure", ("svg", "png"))
    dot = machine_dot(traffic_light())
    render_dot(dot, "png", pure)  # its fonts have no ∧: the PNG would show a box
    render_dot(dot, "svg", pure)  # a browser draws SVG text with its own fonts
    assert "timeR && isCar / sigG" in seen[0].decode()
    assert "timeR ∧ isCar / sigG" in seen[1].decode()


def test_output_extension_and_format_must_agree(tmp_path: Path) -> None:
    assert_clean_error(fsmcheck("render", "specs/traffic_light.fsm", "TrafficLight", "-o",
                                str(tmp_path / "x.svg"), "--format", "dot"), "disagree")


KISS2 = ROOT.parent / "shared" / "corpora" / "kiss2" / "styr.kiss2"


@needs_renderer
@pytest.mark.skipif(not KISS2.is_file(), reason=f"the KISS2 corpus is not at {KISS2.parent}")
def test_a_thirty_state_kiss2_machine_renders(tmp_path: Path) -> None:
    m = load_file(KISS2).machine("styr")
    assert len(m.states) == 30
    out = tmp_path / "styr.svg"
    done = fsmcheck("render", str(KISS2), "styr", "-o", str(out))
    assert done.returncode == 0, done.stderr
    texts = svg_texts(out.read_bytes())
    assert all(s in texts for s in m.states)


def test_the_initial_point_never_takes_a_states_name() -> None:
    m = Machine.build("I", inputs=[], outputs=[], states=["_init", "b"], initial=["_init"],
                      transitions=[("_init", "b", None, [])])
    dot = machine_dot(m)
    assert '__init [label="" shape=point' in dot
    assert "__init -> _init" in dot
