"""Computation trees (analyses/tree.py) and their text, JSON and DOT forms, and the CLI."""

from __future__ import annotations

import json
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from fsmcheck.analyses.simulate import behaviors, is_trace
from fsmcheck.analyses.tree import ComputationTree, TreeNode, computation_tree
from fsmcheck.cli.inputs import parse_inputs
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine
from fsmcheck.model.trace import Step, Trace
from fsmcheck.render.diagram import render_dot
from fsmcheck.render.tree import tree_dot, tree_text

from .conftest import EXAMPLE_1_10, SPECS, assert_clean_error, fsmcheck, needs_renderer

FIRST_THREE = parse_inputs(EXAMPLE_1_10)[:3]


def light_order() -> Machine:
    return load_file(SPECS / "light_order.fsm").machine("LightOrder")


def paths(node: TreeNode, prefix: tuple[Step, ...] = ()) -> list[Trace]:
    """Every root-to-leaf path as a trace (a small recursive walk, independent of walk())."""
    if not node.children:
        return [Trace(prefix, node.state, node.vars)]
    out = []
    for e in node.children:
        out += paths(e.node, (*prefix, Step(node.state, e.input, e.output, node.vars)))
    return out


def test_figure_1_8_has_fifteen_nodes() -> None:
    tree = computation_tree(light_order(), FIRST_THREE)
    assert tree.size == 15  # 1 + 2 + 4 + 8 (figures.md)
    assert not tree.truncated
    assert len(tree.roots) == 1 and tree.roots[0].state == "red"


def test_the_tree_holds_exactly_the_traces_of_the_machine() -> None:
    m = light_order()
    tree = computation_tree(m, FIRST_THREE)
    leaves = paths(tree.roots[0])
    assert len(leaves) == 8
    for t in leaves:
        assert is_trace(m, t) is None
        assert t.inputs == tuple(FIRST_THREE)
    assert {t.outputs for t in leaves} == behaviors(m, FIRST_THREE)


def test_example_1_11s_output_sequences_are_branches() -> None:
    m = light_order()
    six = parse_inputs(EXAMPLE_1_10)
    outputs = {t.outputs for t in paths(computation_tree(m, six).roots[0])}
    r, g, y = frozenset({"sigR"}), frozenset({"sigG"}), frozenset({"sigY"})
    assert (r, g, g, y, r, r) in outputs
    assert (r, r, r, g, g, g) in outputs


def test_several_initial_states_give_several_roots() -> None:
    cars = load_file(SPECS / "cars.fsm").machine("Cars")
    tree = computation_tree(cars, [frozenset(), frozenset()])
    assert [r.state for r in tree.roots] == ["noCar", "car"]
    assert tree.size == 2 * (1 + 2 + 4)
    data = tree.to_json()
    assert "root" not in data and len(data["roots"]) == 2


def test_max_nodes_cuts_breadth_first() -> None:
    tree = computation_tree(light_order(), FIRST_THREE, max_nodes=9)
    assert tree.truncated
    assert tree.size <= 9
    root = tree.roots[0]
    # Depths 0..2 are complete (1 + 2 + 4 = 7); depth 3 is partial.
    assert [len(e.node.children) for e in root.children] == [2, 2]
    cut = [n for n in root.walk() if n.cut]
    assert cut and all(not n.children for n in cut)


def test_a_blocked_node_says_why() -> None:
    m = load_text("""machine B {
        input go
        initial a
        a -> b when go
        b -> b when go
    }""").machine("B")
    tree = computation_tree(m, parse_inputs("go; absent"))
    b = tree.roots[0].children[0].node
    assert b.state == "b" and not b.children
    assert b.blocked is not None and "no transition is enabled in b" in b.blocked
    assert "blocked" in tree.to_json()["root"]["children"][0]["node"]


def test_json_shape_is_the_cli_contract() -> None:
    data = computation_tree(light_order(), FIRST_THREE[:1]).to_json()
    assert data == {
        "root": {"state": "red", "children": [
            {"input": ["timeR"], "output": ["sigR"],
             "node": {"state": "red", "children": []}},
            {"input": ["timeR"], "output": ["sigG"],
             "node": {"state": "green", "children": []}},
        ]},
        "truncated": False,
    }


def test_text_tree() -> None:
    text = tree_text(computation_tree(light_order(), FIRST_THREE[:2]))
    assert text == "\n".join([
        "red",
        "├── {timeR} / {sigR} → red",
        "│   ├── {timeR, isCar} / {sigR} → red",
        "│   └── {timeR, isCar} / {sigG} → green",
        "└── {timeR} / {sigG} → green",
        "    ├── {timeR, isCar} / {sigG} → green",
        "    └── {timeR, isCar} / {sigY} → yellow",
    ])


def test_a_deep_tree_needs_no_recursion() -> None:
    tl = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    tree = computation_tree(tl, [frozenset()] * 2000)  # deeper than the recursion limit
    assert tree.size == 2001
    assert len(tree_text(tree).splitlines()) == 2001
    node, depth = tree.to_json()["root"], 0
    while node["children"]:
        node, depth = node["children"][0]["node"], depth + 1
    assert depth == 2000


def test_tree_command_json_of_a_deep_tree() -> None:
    done = fsmcheck("tree", "specs/traffic_light.fsm", "TrafficLight", "--inputs",
                    "; ".join(["absent"] * 2000), "--format", "json")
    assert done.returncode == 0, done.stderr[-500:]
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(20_000)  # the reader needs it as much as the writer did
    try:
        assert json.loads(done.stdout)["root"]["state"] == "red"
    finally:
        sys.setrecursionlimit(limit)


def test_dot_has_one_node_per_tree_node_and_labelled_edges() -> None:
    tree = computation_tree(light_order(), FIRST_THREE)
    dot = tree_dot(tree)
    assert dot.count(" -> ") == 14 + 1  # the tree edges and the arrow into the root
    assert 'label="{timeR, isCar} / {sigY}"' in dot
    assert "15 nodes" in dot


@needs_renderer
def test_tree_svg_contains_the_states() -> None:
    tree: ComputationTree = computation_tree(light_order(), FIRST_THREE)
    root = ET.fromstring(render_dot(tree_dot(tree), "svg"))
    texts = [t.text for t in root.iter("{http://www.w3.org/2000/svg}text")]
    assert (texts.count("red"), texts.count("green"), texts.count("yellow")) == (5, 6, 4)


# -- the command ---------------------------------------------------------------------------


def test_tree_command_text_and_json() -> None:
    args = ("tree", "specs/light_order.fsm", "LightOrder", "--inputs", "timeR; timeR isCar; absent")
    text = fsmcheck(*args)
    assert text.returncode == 0, text.stderr
    assert len(text.stdout.strip().splitlines()) == 15
    data = json.loads(fsmcheck(*args, "--format", "json").stdout)
    assert data["truncated"] is False and data["root"]["state"] == "red"


def test_tree_command_exits_3_with_the_partial_tree_when_cut() -> None:
    done = fsmcheck("tree", "specs/light_order.fsm", "LightOrder", "--inputs",
                    "timeR; timeR isCar; absent", "--max-nodes", "5", "--format", "json")
    assert done.returncode == 3
    data = json.loads(done.stdout)
    assert data["truncated"] is True
    assert "--max-nodes" in done.stderr


@pytest.mark.parametrize(("limit", "option"), [
    (["--timeout", "0.3"], "the time limit (--timeout)"),
    (["--max-memory", "1M"], "the memory limit (--max-memory)"),
])
def test_the_time_and_memory_limits_cut_the_tree(limit: list[str], option: str) -> None:
    # LightOrder doubles the nodes on every absent input: 2^40 leaves are never unfolded.
    done = fsmcheck("tree", "specs/light_order.fsm", "LightOrder", "--inputs",
                    "; ".join(["absent"] * 40), "--max-nodes", "1000000000", "--format", "json",
                    *limit)
    assert done.returncode == 3, done.stderr
    assert re.search(rf"the tree was cut at \d+ nodes by {re.escape(option)}", done.stderr)
    tree = json.loads(done.stdout)
    assert tree["truncated"] is True
    cut = [n for n in _json_nodes(tree["root"]) if n.get("truncated")]
    assert cut and all(not n["children"] for n in cut)


def _json_nodes(node: dict[str, object]) -> list[dict[str, object]]:
    out, todo = [], [node]
    while todo:
        n = todo.pop()
        out.append(n)
        todo.extend(c["node"] for c in n["children"])  # type: ignore[attr-defined, index]
    return out


@needs_renderer
@pytest.mark.parametrize("ext", ["svg", "png", "dot", "json", "txt"])
def test_tree_command_output_files(tmp_path: Path, ext: str) -> None:
    out = tmp_path / f"tree.{ext}"
    done = fsmcheck("tree", "specs/light_order.fsm", "LightOrder", "--inputs",
                    "timeR; timeR isCar; absent", "-o", str(out))
    assert done.returncode == 0, done.stderr
    data = out.read_bytes()
    if ext == "svg":
        ET.fromstring(data)
    elif ext == "png":
        assert data.startswith(b"\x89PNG")
    elif ext == "dot":
        assert data.startswith(b"digraph")
    elif ext == "json":
        assert json.loads(data)["root"]["state"] == "red"
    else:
        assert data.decode().startswith("red\n")


def test_tree_command_bad_arguments(tmp_path: Path) -> None:
    lo = ("tree", "specs/light_order.fsm")
    assert_clean_error(fsmcheck(*lo, "LightOrdr", "--inputs", "timeR"),
                       "no machine 'LightOrdr'")
    assert_clean_error(fsmcheck(*lo, "LightOrder", "--inputs", "timeR", "-o",
                                str(tmp_path / "t.gif")), "'.gif' is not a supported")
    assert_clean_error(fsmcheck(*lo, "LightOrder", "--inputs", "timeRR"),
                       "'timeRR' is not an input")
    assert_clean_error(fsmcheck(*lo, "LightOrder", "--inputs", "timeR", "--max-nodes", "0"),
                       "--max-nodes must be at least 1")
    assert_clean_error(fsmcheck(*lo, "LightOrder", "--inputs", "timeR", "-o",
                                str(tmp_path / "no" / "t.json")), "cannot write")
