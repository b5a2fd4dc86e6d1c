"""DOT import: the reader, the Mealy/Moore/DFA readings, errors, the CLI, and the
Automata Wiki and AALpy corpora (every file loads; counts as in the README index;
partial machines are not receptive; ONFSMs are not deterministic; related models are
told apart by a replayed distinguishing trace, or are equivalent)."""

from __future__ import annotations

import doctest
import functools
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest

import fsmcheck.importers.dot as dot_module
from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.determinacy import check_deterministic, check_receptive
from fsmcheck.analyses.minimise import minimise
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import is_trace, possible_updates, run
from fsmcheck.errors import FsmSyntaxError, FsmUsageError, Source
from fsmcheck.importers.dot import (
    DotMachine,
    load_dot,
    parse_dot,
    read_dot,
    read_dot_machine,
    split_label,
)
from fsmcheck.importers.kiss2 import machine_name
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine, Symbol
from fsmcheck.model.signals import valued

S = frozenset
ROOT = Path(__file__).resolve().parents[2]


def _corpus(name: str) -> Path:
    return next((p for p in (ROOT.parent / "shared" / "corpora" / name,
                             Path("/work/shared/corpora") / name) if p.is_dir()),
                ROOT.parent / "shared" / "corpora" / name)


WIKI = _corpus("automata-wiki")
AALPY = _corpus("aalpy-dotmodels")
WIKI_FILES = sorted(WIKI.rglob("*.dot"))
AALPY_FILES = sorted(AALPY.rglob("*.dot"))
needs_corpus = pytest.mark.skipif(not WIKI_FILES or not AALPY_FILES,
                                  reason=f"the DOT corpora are not at {WIKI} and {AALPY}")


def _i(letter: str) -> Symbol:
    return S({valued("i", letter)})


def _o(letter: str) -> Symbol:
    return S({valued("o", letter)})


def test_module_examples() -> None:
    assert doctest.testmod(dot_module, optionflags=doctest.ELLIPSIS).failed == 0


# -- the DOT reader --------------------------------------------------------------------------

def test_reader_syntax() -> None:
    text = r'''/* a comment */ strict digraph "my graph" {
# a preprocessor line
    graph [rankdir=LR]; label = "title"   // graph attributes
    node [shape=circle] edge [color=red]
    "a b" [label="A" + "B", shape=box; width=2 peripheries=2]
    a -> b -> c [label="x \"y\" \\ z"]
    c:port:n -> a [label=<<b>bold</b>>];
    subgraph cluster_0 { d; e } -> a
    { f } -> g
    h [flag]
}'''
    g = read_dot(Source("x.dot", text))
    assert g.name == "my graph" and g.strict
    assert g.attrs == {"rankdir": "LR", "label": "title"}
    assert list(g.nodes) == ["a b", "a", "b", "c", "d", "e", "f", "g", "h"]
    assert dict(g.nodes["a b"].attrs) == {"shape": "box", "label": "AB", "width": "2",
                                          "peripheries": "2"}
    assert g.nodes["h"].attrs["flag"] == "true"
    assert [(e.source, e.target) for e in g.edges] == [
        ("a", "b"), ("b", "c"), ("c", "a"), ("d", "a"), ("e", "a"), ("f", "g")]
    assert g.edges[0].attrs == {"color": "red", "label": 'x "y" \\ z'}
    assert g.edges[2].attrs["label"] == "<b>bold</b>"
    assert g.edges[2].line == 7 and g.edges[2].span.column == 5
    assert g.nodes["a b"].span.line == 5


def test_split_label() -> None:
    assert split_label("a / B") == ("a", "B")
    assert split_label("a/B") == ("a", "B")
    assert split_label("  a  /  B ") == ("a", "B")
    assert split_label("ACK+PSH(V,V,1) / ACK(NEXT,CURRENT,0)") == ("ACK+PSH(V,V,1)",
                                                                  "ACK(NEXT,CURRENT,0)")
    # " / " wins over a bare "/" inside a letter
    assert split_label("a/b / c") == ("a/b", "c")
    assert split_label("go") is None
    with pytest.raises(ValueError, match="2 separators"):
        split_label("a / b / c")


# -- the readings ----------------------------------------------------------------------------

MEALY = """digraph g {
    __start0 [label="" shape="none"];
    "0" [shape="circle" label="zero"];
    "0" -> q1 [label="a / X"];
    "0" -> "0" [label="b/Y"];
    q1 -> "0" [label="a / X"];
    __start0 -> "0";
}
"""


def test_mealy_reading() -> None:
    dm = to_dm(MEALY, "m.dot")
    m = dm.machine
    assert dm.kind == "mealy" and m.name == "m" and m.stutter
    assert m.inputs == ("i=a", "i=b") and m.outputs == ("o=X", "o=Y")
    assert m.states == ("s0", "q1") and m.initial == ("s0",)
    assert dm.state_ids == {"s0": "0", "q1": "q1"}
    assert possible_updates(m, "s0", _i("a")) == {("q1", _o("X"))}
    assert possible_updates(m, "s0", _i("b")) == {("s0", _o("Y"))}
    assert possible_updates(m, "q1", _i("b")) == frozenset()  # partial
    assert possible_updates(m, "q1", S()) == {("q1", S())}  # stutter
    assert [t.line for t in m.transitions] == [4, 5, 6]
    assert check_deterministic(m).holds and not check_receptive(m).holds


def to_dm(text: str, path: str = "t.dot", kind: dot_module.Kind = "auto") -> DotMachine:
    return dot_module.to_machine(read_dot(Source(path, text)), machine_name(path), kind)


def test_state_names_do_not_clash() -> None:
    text = ('digraph { __start0 -> "0"; "0" -> s0 [label="a/b"]; s0 -> "else" [label="a/b"];'
            ' "else" -> "q 1" [label="a/b"]; "q 1" -> "0" [label="a/b"] }')
    dm = to_dm(text)
    assert dm.machine.states == ("s0_2", "s0", "else_", "q_1")
    assert dm.state_ids == {"s0_2": "0", "s0": "s0", "else_": "else", "q_1": "q 1"}


def test_onfsm_edges_are_a_choice() -> None:
    m = parse_dot('digraph { __start0 -> q; q -> q [label="a/0"]; q -> r [label="a/1"];'
                  ' r -> q [label="a/0"] }', "n.dot")
    assert possible_updates(m, "q", _i("a")) == {("q", _o("0")), ("r", _o("1"))}
    r = check_deterministic(m)
    assert not r.holds and r.witnesses[0].state == "q"


def test_moore_reading_emits_the_output_of_the_state_entered() -> None:
    text = """digraph g {
        __start0 [label="" shape="none"]; __start0 -> A;
        A [shape="record", label="{ A | init }"];
        B [label="B|beep"];
        A -> B [label="coin"]; B -> A [label=button]; B -> B [label="coin"];
    }"""
    dm = to_dm(text)
    m = dm.machine
    assert dm.kind == "moore" and dm.initial_output == "init"
    assert possible_updates(m, "A", _i("coin")) == {("B", _o("beep"))}
    assert possible_updates(m, "B", _i("button")) == {("A", _o("init"))}
    assert set(m.outputs) == {"o=init", "o=beep"}
    # a label that is only the output (AALpy's car_alarm)
    dm = to_dm('digraph { __start0 -> p; p [label="N"]; q [label="A"];'
               ' p -> q [label=d]; q -> p [label=d] }')
    assert dm.kind == "moore"
    assert possible_updates(dm.machine, "p", _i("d")) == {("q", _o("A"))}


def test_dfa_reading_emits_accept_on_entering_an_accepting_state() -> None:
    text = ('digraph { s0 [label=s0, shape=doublecircle]; s1 [label=s1];'
            ' s0 -> s1 [label=0]; s0 -> s0 [label=1]; s1 -> s1 [label=0];'
            ' s1 -> s1 [label=1]; __start0 [label="", shape=none];'
            ' __start0 -> s0 [label=""] }')
    dm = to_dm(text)
    m = dm.machine
    assert dm.kind == "dfa" and dm.initial_output == "accept"
    assert m.outputs == ("accept",)
    assert possible_updates(m, "s0", _i("1")) == {("s0", S({"accept"}))}
    assert possible_updates(m, "s0", _i("0")) == {("s1", S())}
    # the word 1 1 0 is rejected: the last reaction emits nothing
    t = run(m, [_i("1"), _i("1"), _i("0")])
    assert [s.output for s in t.steps] == [S({"accept"}), S({"accept"}), S()]


def test_a_mixed_file_is_a_dfa_over_whole_labels() -> None:
    text = ('digraph { s0 [label="s0"]; s1 [label="s1", shape=doublecircle];'
            ' s0 -> s1 [label="1"]; s0 -> s0 [label="( / push(()"];'
            ' __start0 -> s0 }')
    dm = to_dm(text)
    assert dm.kind == "dfa" and dm.machine.inputs == ("i=1", "i=( / push(()")


def test_kind_can_be_forced() -> None:
    text = 'digraph { __start0 -> a; a [shape=doublecircle, label="a|x"]; a -> a [label=go] }'
    assert to_dm(text).kind == "moore"
    dfa = to_dm(text, kind="dfa").machine
    assert possible_updates(dfa, "a", _i("go")) == {("a", S({"accept"}))}
    with pytest.raises(FsmSyntaxError, match="has no '/'"):
        to_dm(text, kind="mealy")
    with pytest.raises(FsmUsageError, match="kind must be one of"):
        to_dm(text, kind="nfa")  # type: ignore[arg-type]


def test_several_start_edges_give_several_initial_states() -> None:
    m = parse_dot('digraph { __start0 -> a; __start1 -> b; a -> b [label="x/y"] }')
    assert m.initial == ("a", "b")
    assert not check_deterministic(m).holds


@pytest.mark.parametrize(("text", "where", "message"), [
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a / b / c"];\n}\n', "3:19",
     "the label 'a / b / c' has 2 separators"),
    ('digraph g {\n  s0 -> s1 [label="a/b"];\n}\n', "1:1", "no initial state"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a/b"\n}\n', "4:1",
     "expected an attribute name or ']', found '}'"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a/b];\n}\n', "3:19",
     "unterminated string"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a/b"];\n  s1 -> s0;\n}\n', "4:3",
     "the edge has no label"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a/b"];\n  s1 -> s0 [label=c];\n}\n',
     "4:19", "the edge's label has no '/'"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label=" / b"];\n}\n', "3:19",
     "the edge's label has an empty input letter"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a /"];\n}\n', "3:19",
     "the edge's label has an empty output letter"),
    ('graph g {\n  a -- b\n}\n', "1:1", "an undirected graph"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -- s1;\n}\n', "3:6", "'--' is an undirected edge"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> s1 @\n}\n', "3:12", "unexpected character '@'"),
    ('digraph g {\n  __start0 -> s0; /* open\n}\n', "2:19", "unterminated comment"),
    ('digraph g {\n  __start0 -> s0;\n', "2:18", "expected '}' to close the graph, found "
     "the end of the file"),
    ('digraph g { __start0 -> s0; s0 -> s0 [label="a/b"] }\ndigraph h {}\n', "2:1",
     "text after the graph's closing '}'"),
    ('digraph g {\n  __start0 -> s0;\n  s0 -> __start0 [label="a/b"];\n}\n', "3:3",
     "an edge into the start node"),
    ('digraph g {\n  node -> s0;\n}\n', "2:3", "expected a node, an edge or an attribute"),
    ('digraph g {\n  __start0;\n}\n', "1:1", "the graph has no state"),
    ('flowchart {}', "1:1", "expected 'digraph'"),
])
def test_malformed_files_are_located(text: str, where: str, message: str) -> None:
    with pytest.raises(FsmSyntaxError) as exc:
        parse_dot(text, "bad.dot")
    rendered = exc.value.render()
    assert rendered.startswith(f"bad.dot:{where}: error: {message}"), rendered
    assert "^" in rendered


# -- the loader and the command line ---------------------------------------------------------

def test_loader_reads_dot_files_and_checks_both_properties(tmp_path: Path) -> None:
    f = tmp_path / "toy.dot"
    f.write_text(MEALY)
    spec = load_file(f)
    assert spec.own == ("toy",)
    assert [c.kind for c in spec.checks] == ["deterministic", "receptive"]
    assert spec.checks[0].line == 4


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fsmcheck", *args], capture_output=True,
                          text=True)


def test_cli_check_run_and_import(tmp_path: Path) -> None:
    f = tmp_path / "toy.dot"
    f.write_text(MEALY)
    r = _cli("check", str(f))
    assert r.returncode == 1, r.stderr
    assert "toy: check deterministic ... holds" in r.stdout
    assert "update(q1, {i=b}) enables no transition" in r.stdout
    r = _cli("run", str(f), "toy", "--inputs", "i=a; absent; i=a; i=b")
    assert r.returncode == 0, r.stderr
    assert "final: s0" in r.stdout and "{o=X}" in r.stdout
    r = _cli("import", "dot", str(f))
    assert r.returncode == 0, r.stderr
    assert "# Imported from toy.dot (mealy machine in DOT)" in r.stdout
    assert "input i : {a, b}" in r.stdout and "s0 -> q1 when i == a / o = X" in r.stdout
    assert "States renamed from their DOT ids: s0 = '0'" in r.stdout
    back = load_text(r.stdout).machine("toy")
    assert without_lines(back) == without_lines(load_dot(f))
    out = tmp_path / "toy.fsm"
    r = _cli("import", "dot", "--kind", "mealy", str(f), "-o", str(out))
    assert r.returncode == 0 and out.read_text() == to_fsm_text(
        load_dot(f), _import_comments(r, out))


def _import_comments(r: subprocess.CompletedProcess[str], out: Path) -> list[str]:
    return [ln[2:] for ln in out.read_text().splitlines() if ln.startswith("# ")]


def test_cli_reports_a_malformed_file_without_traceback(tmp_path: Path) -> None:
    f = tmp_path / "bad.dot"
    f.write_text('digraph g {\n  __start0 -> s0;\n  s0 -> s1 [label="a / b / c"];\n}\n')
    for cmd in (["check", str(f)], ["import", "dot", str(f)], ["info", str(f), "bad"]):
        r = _cli(*cmd)
        assert r.returncode == 2, (cmd, r.stdout, r.stderr)
        assert f"{f}:3:19: error: the label 'a / b / c' has 2 separators" in r.stderr
        assert "Traceback" not in r.stderr


def test_a_spec_can_import_two_dot_models(tmp_path: Path) -> None:
    (tmp_path / "a.dot").write_text('digraph { __start0 -> p; p -> q [label="x / 0"];'
                                    ' q -> p [label="x / 1"] }')
    (tmp_path / "b.dot").write_text('digraph { __start0 -> p; p -> p [label="x / 0"] }')
    (tmp_path / "c.dot").write_text('digraph { __start0 -> u; u -> v [label="x / 0"];'
                                    ' v -> w [label="x / 1"]; w -> w [label="x / 0"] }')
    (tmp_path / "spec.fsm").write_text('import "a.dot"\nimport "b.dot"\nimport "c.dot"\n'
                                       "machine Alternating {\n"
                                       "    input i : {x}\n    output o : {\"0\", \"1\"}\n"
                                       "    initial p\n    stutter\n"
                                       "    p -> q when i == x / o = \"0\"\n"
                                       "    q -> p when i == x / o = \"1\"\n"
                                       "    check equivalent a\n"
                                       "    check not equivalent c\n"
                                       "}\n")
    spec = load_file(tmp_path / "spec.fsm")
    assert {"a", "b", "c", "Alternating"} <= set(spec.machines)
    r = _cli("check", str(tmp_path / "spec.fsm"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "check equivalent a ... holds" in r.stdout
    a, c = spec.machine("a"), spec.machine("c")
    res = check_containment(c, a)
    assert not res.holds and res.counterexample is not None
    outputs = [sorted(s.output) for s in res.counterexample.steps]
    assert outputs == [["o=0"], ["o=1"], ["o=0"], ["o=0"]]
    assert is_trace(c, res.counterexample) is None


# -- the corpora -----------------------------------------------------------------------------

@functools.lru_cache(maxsize=48)  # the big ASML models load once, and are let go
def _load(path: Path) -> DotMachine:
    return read_dot_machine(path)


def _index() -> dict[str, tuple[int, int, int, str, str]]:
    """The README's index: path -> (states, transitions, inputs, complete, initial)."""
    text = (WIKI / "README.md").read_text(encoding="utf-8").split("```")[-2]
    out = {}
    for line in text.strip().splitlines():
        p, st, tr, inp, comp, init, _size = line.split()
        out[p] = (int(st), int(tr), int(inp), comp, init)
    return out


@needs_corpus
def test_the_corpora_have_159_and_33_files() -> None:
    assert len(WIKI_FILES) == 159 and len(AALPY_FILES) == 33
    assert len(_index()) == 159


@needs_corpus
@pytest.mark.parametrize("path", WIKI_FILES + AALPY_FILES,
                         ids=lambda p: str(p.relative_to(p.parents[1] if p.parent.name
                                                          not in ("automata-wiki",
                                                                  "aalpy-dotmodels")
                                                          else p.parent)))
def test_every_corpus_file_loads(path: Path) -> None:
    dm = _load(path)
    m = dm.machine
    assert m.name == machine_name(path) and m.states and m.transitions
    text = path.read_text(encoding="utf-8")
    edges = text.count("->") - text.count("__start0 ->")
    assert len(m.transitions) == edges  # one transition per edge
    lines = text.splitlines()
    assert all(t.line and "->" in lines[t.line - 1] for t in m.transitions)
    if path.is_relative_to(WIKI):
        states, transitions, inputs, complete, initial = _index()[
            str(path.relative_to(WIKI))]
        assert dm.kind == "mealy"
        assert (len(m.states), len(m.transitions), len(m.inputs)) == (states, transitions,
                                                                     inputs)
        assert dm.state_ids[m.initial[0]] == initial
        # complete: every state has an edge for every input letter
        by_state: dict[str, set[str]] = {}
        for t in m.transitions:
            by_state.setdefault(t.source, set()).add(str(t.guard))
        full = all(len(by_state.get(s, ())) == len(m.inputs) for s in m.states)
        assert full == (complete == "complete")


@needs_corpus
def test_kinds_of_the_aalpy_models() -> None:
    kinds = {str(p.relative_to(AALPY)): _load(p).kind for p in AALPY_FILES}
    assert {p for p, k in kinds.items() if k == "moore"} == {
        "Angluin_Moore.dot", "SimpleABC/simple_abc_moore.dot", "car_alarm.dot",
        "coffee_moore.dot", "mooreModel.dot"}
    assert {p for p, k in kinds.items() if k == "dfa"} == {
        "SimpleABC/simple_abc_dfa.dot", "arithmetics.dot",
        *(f"tomitaGrammars/tomita_{k}.dot" for k in range(1, 8))}


PARTIAL = ["FromRhapsodyToDezyne/model2.dot",
           *(f"Xray_system_PCS/learnresult{k}.dot" for k in range(1, 7))]


@needs_corpus
@pytest.mark.parametrize("rel", PARTIAL)
def test_partial_models_are_not_receptive(rel: str) -> None:
    m = _load(WIKI / rel).machine
    r = check_receptive(m)
    assert not r.holds and r.witnesses
    for w in r.witnesses:
        assert w.state is not None and len(w.input) == 1
        assert possible_updates(m, w.state, w.input) == frozenset()
    assert check_deterministic(m).holds


@needs_corpus
@pytest.mark.parametrize("k", range(6))
def test_onfsm_models(k: int) -> None:
    m = _load(AALPY / f"onfsm_{k}.dot").machine
    r = check_deterministic(m)
    assert r.holds == (k in (0, 3))
    for w in r.witnesses:
        assert w.state is not None
        assert len(possible_updates(m, w.state, w.input)) >= 2
    assert check_receptive(m).holds


@needs_corpus
def test_toy_models_lee_yannakakis() -> None:
    dist = _load(WIKI / "ToyModels/lee_yannakakis_distinguishable.dot").machine
    nondist = _load(WIKI / "ToyModels/lee_yannakakis_non_distinguishable.dot").machine
    # every state of the distinguishable machine is told apart from every other one
    assert len(minimise(dist).machine.states) == 6
    assert len(minimise(nondist).machine.states) == 3
    r = check_bisimulation(dist, nondist)
    assert not r.holds and r.counterexample is not None
    one = dist if r.trace_of == dist.name else nondist
    assert is_trace(one, r.counterexample) is None
    _assert_distinguishes(dist, nondist)


def _letters(m: Machine) -> list[Symbol]:
    return [S({n}) for n in m.inputs]


def _shortest_distinguishing(a: Machine, b: Machine) -> list[Symbol] | None:
    """An independent oracle for deterministic machines: breadth-first over state
    pairs, the shortest input word after which one reacts and the other does not, or
    both react with different outputs."""
    start = (a.initial[0], b.initial[0])
    letters = sorted({x for m in (a, b) for x in _letters(m)}, key=sorted)
    parent: dict[tuple[str, str], tuple[tuple[str, str], Symbol] | None] = {start: None}
    queue = deque([start])

    def word(pair: tuple[str, str], last: Symbol) -> list[Symbol]:
        out = [last]
        node = parent[pair]
        while node is not None:
            pair, x = node
            out.append(x)
            node = parent[pair]
        return out[::-1]

    while queue:
        pair = queue.popleft()
        for x in letters:
            ra, rb = possible_updates(a, pair[0], x), possible_updates(b, pair[1], x)
            if not ra and not rb:
                continue
            if not ra or not rb or {o for _s, o in ra} != {o for _s, o in rb}:
                return word(pair, x)
            nxt = (next(iter(ra))[0], next(iter(rb))[0])
            if nxt not in parent:
                parent[nxt] = (pair, x)
                queue.append(nxt)
    return None


def _aligned(a: Machine, b: Machine) -> tuple[Machine, Machine]:
    return dot_module.common_alphabet(a, b)  # type: ignore[return-value]


def _assert_distinguishes(a: Machine, b: Machine) -> list[Symbol] | None:
    """Containment both ways by the tool, against the oracle; counterexamples replay."""
    a, b = _aligned(a, b)
    oracle = _shortest_distinguishing(a, b)
    results = [(x, y, check_containment(x, y)) for x, y in ((a, b), (b, a))]
    if oracle is None:
        assert all(r.holds for _x, _y, r in results)
        assert check_bisimulation(a, b).holds
        return None
    failing = [(x, y, r) for x, y, r in results if not r.holds]
    assert failing
    lengths = []
    for x, y, r in failing:
        cex = r.counterexample
        assert cex is not None and is_trace(x, cex) is None
        inputs = [s.input for s in cex.steps]
        assert all(len(i) == 1 for i in inputs)  # one letter per reaction
        # the other machine cannot produce the same outputs on these inputs
        assert all(len(i) <= 1 for i in inputs)
        other = [s.output for s in run(y, inputs[:-1]).steps] if len(inputs) > 1 else []
        assert other == [s.output for s in cex.steps[:-1]]
        last = run(y, inputs[:-1])
        assert (cex.steps[-1].output not in
                {o for _t, o in possible_updates(y, last.final, inputs[-1])})
        lengths.append(len(inputs))
    assert min(lengths) == len(oracle)
    bis = check_bisimulation(a, b)
    assert not bis.holds and bis.counterexample is not None
    assert is_trace(a if bis.trace_of == a.name else b, bis.counterexample) is None
    return oracle


DIFFERENT = [
    ("TCP/TCP_Linux_Client.dot", "TCP/TCP_FreeBSD_Client.dot"),
    ("TCP/TCP_Linux_Client.dot", "TCP/TCP_Windows8_Client.dot"),
    ("TCP/TCP_FreeBSD_Server.dot", "TCP/TCP_Linux_Server.dot"),
    ("MQTT/emqtt__simple.dot", "MQTT/ActiveMQ__simple.dot"),
    ("MQTT/emqtt__non_clean.dot", "MQTT/VerneMQ__non_clean.dot"),
    ("SSH/DropBear.dot", "SSH/OpenSSH.dot"),
    ("TLS/OpenSSL_1.0.1g_client_regular.dot", "TLS/OpenSSL_1.0.1j_client_regular.dot"),
    ("Xray_system_PCS/learnresult1.dot", "Xray_system_PCS/learnresult3.dot"),
]
EQUIVALENT = [
    ("MQTT/emqtt__simple.dot", "MQTT/VerneMQ__simple.dot"),
    ("MQTT/emqtt__two_client_same_id.dot", "MQTT/VerneMQ__two_client_same_id.dot"),
    ("TLS/OpenSSL_1.0.1j_client_regular.dot", "TLS/OpenSSL_1.0.2_client_regular.dot"),
    ("Bankcard/4_learnresult_MAESTRO_fix.dot", "Bankcard/ASN_learnresult_MAESTRO_fix.dot"),
    ("Xray_system_PCS/learnresult3.dot", "Xray_system_PCS/learnresult4.dot"),
]


@needs_corpus
@pytest.mark.parametrize(("a", "b"), DIFFERENT, ids=lambda p: Path(p).stem)
def test_related_models_are_told_apart(a: str, b: str) -> None:
    word = _assert_distinguishes(_load(WIKI / a).machine, _load(WIKI / b).machine)
    assert word is not None


@needs_corpus
@pytest.mark.parametrize(("a", "b"), EQUIVALENT, ids=lambda p: Path(p).stem)
def test_some_related_models_are_equivalent(a: str, b: str) -> None:
    assert _assert_distinguishes(_load(WIKI / a).machine, _load(WIKI / b).machine) is None


@needs_corpus
def test_tcp_clients_distinguishing_trace() -> None:
    linux, freebsd = _aligned(_load(WIKI / "TCP/TCP_Linux_Client.dot").machine,
                              _load(WIKI / "TCP/TCP_FreeBSD_Client.dot").machine)
    r = check_containment(freebsd, linux)
    assert not r.holds and r.counterexample is not None
    steps = r.counterexample.steps
    assert [sorted(s.input) for s in steps] == [["i=CONNECT"], ["i=SYN+ACK(V,V,0)"],
                                                ["i=SYN+ACK(V,V,0)"]]
    assert steps[-1].output == _o("ACK+RST(NEXT,CURRENT,0)")
    assert steps[-1].line == 53  # the FreeBSD file's edge
    assert run(linux, [s.input for s in steps]).steps[-1].output != steps[-1].output
