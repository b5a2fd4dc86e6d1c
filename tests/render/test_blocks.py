"""Systems as block diagrams: one box per member around its own state diagram, the
signals between members as arrows, the system's inputs and outputs at the sides, nested
systems as boxes of boxes; ``--flat`` keeps the product. The pictures are read back from
Graphviz's SVG (boxes, nodes and edges by their titles, positions from their shapes);
what they must show is worked out here from the members' own signals."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest

from fsmcheck.compose.flatten import flatten
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.signals import signal_of
from fsmcheck.model.system import System, rename_system
from fsmcheck.render.blocks import system_dot
from fsmcheck.render.diagram import render_dot

from ..compose.helpers import lights_text
from .conftest import SPECS, fsmcheck, needs_renderer

pytestmark = needs_renderer

SVG = "{http://www.w3.org/2000/svg}"
Box = tuple[float, float, float, float]  # x0, y0, x1, y1 (SVG coordinates)

WATCH = """
machine Watch {
    input sigG1, sigG2
    output both
    initial w
    w -> w when sigG1 && sigG2 / both
    w -> w else
}
"""


class Picture:
    """A block diagram's SVG: its boxes (clusters), nodes and edges, by their titles."""

    def __init__(self, svg: bytes) -> None:
        root = ET.fromstring(svg)
        self.width = float(root.get("width", "0pt").removesuffix("pt"))
        self.boxes: dict[str, ET.Element] = {}
        self.nodes: dict[str, ET.Element] = {}
        self.edges: dict[str, ET.Element] = {}
        kinds = {"cluster": self.boxes, "node": self.nodes, "edge": self.edges}
        for g in root.iter(f"{SVG}g"):
            kind = kinds.get(g.get("class", ""))
            if kind is not None:
                kind[g.findtext(f"{SVG}title") or ""] = g

    def box(self, name: str) -> Box:
        return extent(self.boxes[f"cluster_{name}"])

    def inside(self, node: str, box: str) -> bool:
        x0, y0, x1, y1 = extent(self.nodes[node], with_text=False)
        b = self.box(box)
        return b[0] < (x0 + x1) / 2 < b[2] and b[1] < (y0 + y1) / 2 < b[3]

    def wires(self) -> dict[tuple[str, str], str]:
        """Drawn edges from one box to another: (emitter, reader) -> head node."""
        out = {}
        for name, g in self.edges.items():
            tail, _, head = name.partition("->")
            a, b = tail.split("/")[0], head.split("/")[0]
            if "/" in tail and "/" in head and a != b and g.find(f"{SVG}path") is not None:
                out[(a, b)] = head
        return out


def texts(g: ET.Element) -> list[str]:
    return [(t.text or "").strip("\u00a0 ") for t in g.iter(f"{SVG}text")]


def extent(g: ET.Element, with_text: bool = True) -> Box:
    """The bounding box of the shapes (and texts) of a group."""
    xs: list[float] = []
    ys: list[float] = []
    for el in g.iter():
        tag = el.tag.removeprefix(SVG)
        if tag == "ellipse":
            cx, cy = float(el.get("cx", "")), float(el.get("cy", ""))
            rx, ry = float(el.get("rx", "")), float(el.get("ry", ""))
            xs += [cx - rx, cx + rx]
            ys += [cy - ry, cy + ry]
        elif tag in ("polygon", "path"):
            nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?",
                                                 el.get("points") or el.get("d") or "")]
            xs += nums[::2]
            ys += nums[1::2]
        elif tag == "text" and with_text:
            xs.append(float(el.get("x", "")))
            ys.append(float(el.get("y", "")))
    return min(xs), min(ys), max(xs), max(ys)


def expected_wires(system: System, prefix: str = "") -> dict[tuple[str, str], list[str]]:
    """(emitter, reader) -> the signals from one member's outputs to the other's inputs,
    by name, as the seed's cascade connects them."""
    out: dict[tuple[str, str], list[str]] = {}
    for a in system.members:
        for b in system.members:
            shared = [o for o in a.machine.outputs if o in b.machine.inputs]
            if a is not b and shared:
                out[(prefix + a.name, prefix + b.name)] = list(
                    dict.fromkeys(map(signal_of, shared)))
    return out


def draw(system: System) -> Picture:
    return Picture(render_dot(system_dot(system), "svg"))


@pytest.fixture(scope="module")
def intersection(tmp_path_factory: pytest.TempPathFactory) -> tuple[System, Picture]:
    out = tmp_path_factory.mktemp("blocks") / "x.svg"
    p = fsmcheck("render", str(SPECS / "intersection.fsm"), "Intersection", "-o", str(out))
    assert p.returncode == 0, p.stderr
    system = load_file(SPECS / "intersection.fsm").systems["Intersection"]
    return system, Picture(out.read_bytes())


def test_the_intersection_is_one_box_per_member_around_its_state_diagram(
        intersection: tuple[System, Picture]) -> None:
    system, pic = intersection
    names = [m.name for m in system.members]
    assert sorted(pic.boxes) == sorted(f"cluster_{n}" for n in names)
    for m in system.members:
        assert texts(pic.boxes[f"cluster_{m.name}"])[0] == m.name
        for s in m.machine.states:
            assert pic.inside(f"{m.name}/{s}", m.name), (m.name, s)
            assert not any(pic.inside(f"{m.name}/{s}", o) for o in names if o != m.name)
        for t in m.machine.transitions:
            assert f"{m.name}/{t.source}->{m.name}/{t.target}" in pic.edges
        # its initial mark: an arrow from a point inside the box into the initial state
        marks = [e for e in pic.edges if e.startswith(f"{m.name}/_init")]
        assert [e.split("->")[1] for e in marks] == [f"{m.name}/{s}" for s in m.machine.initial]
        assert all(pic.inside(e.split("->")[0], m.name) for e in marks)
    # the boxes stacked: the picture is about as wide as the widest member, far from the
    # product's 10,000 points, so that it reads at the width of an A4 page
    assert pic.width < 1000


def test_the_intersection_wires_are_the_signals_between_members(
        intersection: tuple[System, Picture]) -> None:
    system, pic = intersection
    expected = expected_wires(system)
    assert expected == {("Environment", "TrafficLight"): ["timeR", "timeG", "timeY", "isCar"],
                        ("TrafficLight", "PedestrianLight"): ["sigR", "sigG", "sigY"],
                        ("TrafficLight", "CycleMonitor"): ["sigR", "sigG", "sigY"]}
    drawn = pic.wires()
    assert set(drawn) == set(expected)
    for pair, head in drawn.items():
        # the arrow ends at the reader's initial point, the signals written beside it
        assert head == f"{pair[1]}/_init"
        assert ", ".join(expected[pair]) in texts(pic.nodes[head])
    # each member's outputs leave its box to the right, level with it
    outputs = {tuple(texts(g)): extent(g) for n, g in pic.nodes.items()
               if n.startswith("_out")}
    emitters = {m.machine.outputs: m.name for m in system.members if m.machine.outputs}
    assert set(outputs) == set(emitters)
    for names, (x0, y0, _x1, y1) in outputs.items():
        box = pic.box(emitters[names])
        assert x0 > box[2] and box[1] < (y0 + y1) / 2 < box[3]


def test_inputs_enter_from_the_left_and_a_hidden_wire_is_dashed() -> None:
    system = load_file(SPECS / "signal_head.fsm").systems["SignalHead"]
    pic = draw(system)
    assert set(pic.wires()) == set(expected_wires(system)) == {("Controller", "LampDriver")}
    wire = pic.edges["Controller/red->LampDriver/_init"].find(f"{SVG}path")
    assert wire is not None and wire.get("stroke-dasharray")  # `hide light`
    assert texts(pic.nodes["LampDriver/_init"]) == ["light"]  # once, not per value
    inputs = [g for n, g in pic.nodes.items() if n.startswith("_in")]
    assert [texts(g) for g in inputs] == [list(system.inputs)]
    left = min(pic.box(m.name)[0] for m in system.members)
    assert extent(inputs[0])[2] < left
    assert any(e.startswith("_in") and e.endswith("->Controller/_init") for e in pic.edges)


def test_a_feedback_loop_is_an_arrow_each_way() -> None:
    system = load_file(SPECS.parent / "tests/compose/data/feedback.fsm").systems["Loop"]
    assert system.cycles
    assert set(draw(system).wires()) == {("A", "B"), ("B", "A")}


def test_a_system_of_systems_is_a_box_of_boxes_wired_to_the_members_inside() -> None:
    spec = load_text(lights_text(2, 2) + WATCH + """
system Both {
    compose L = Lights(sigG1 -> green1), Watch(sigG1 -> green1)
}
""")
    both = spec.systems["Both"]
    inner = spec.systems["Lights"]
    pic = draw(both)
    assert sorted(pic.boxes) == ["cluster_L", "cluster_L.l1", "cluster_L.l2", "cluster_Watch"]
    outer = pic.box("L")
    for m in inner.members:
        b = pic.box(f"L.{m.name}")
        assert outer[0] <= b[0] and outer[1] <= b[1] and b[2] <= outer[2] and b[3] <= outer[3]
        for s in m.machine.states:
            assert pic.inside(f"L.{m.name}/{s}", f"L.{m.name}")
    # the renaming reaches the member inside: l1's sigG1 is green1 on the wire
    assert set(pic.wires()) == {("L.l1", "Watch"), ("L.l2", "Watch")}
    assert texts(pic.nodes["Watch/_init"]) == ["green1", "sigG2"]
    assert set(expected_wires(inner)) == set()  # the lights do not talk to each other


def test_renaming_a_system_onto_one_of_its_hidden_signals_gives_up_its_boxes() -> None:
    spec = load_file(SPECS / "signal_head.fsm")
    head = spec.systems["SignalHead"]
    assert rename_system(head, "H", {"sigR": "light=red"}) is None
    renamed = rename_system(head, "H", {"sigR": "red"})
    assert renamed is not None and renamed.name == "H"
    assert renamed.members[1].machine.outputs == ("red", "sigG", "sigY")
    assert renamed.hidden == head.hidden


def test_flat_draws_the_product(tmp_path: pytest.TempPathFactory) -> None:
    out = f"{tmp_path}/flat.dot"
    p = fsmcheck("render", str(SPECS / "signal_head.fsm"), "SignalHead", "--flat", "-o", out)
    assert p.returncode == 0, p.stderr
    with open(out, encoding="utf-8") as f:
        dot = f.read()
    assert "cluster" not in dot
    product = flatten(load_file(SPECS / "signal_head.fsm").systems["SignalHead"])
    labels = re.findall(r'label="(Controller\.\w+)\\lLampDriver\.(\w+)\\l"', dot)
    assert len(labels) == len(product.states) == 3
