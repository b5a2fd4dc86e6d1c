"""The explorer's inline diagrams: what the whitelist keeps of Graphviz's SVG. The
initial-state arrows (which Graphviz wraps in a link for their tooltip) must survive,
each starting at its own dot and ending on its own state."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

import pytest

from fsmcheck.explorer.svg import diagram_svg
from fsmcheck.lang.loader import load_file
from fsmcheck.render.diagram import find_renderer

from ..conftest import SPECS

pytestmark = pytest.mark.skipif(find_renderer() is None, reason="no Graphviz program")

_NS = "{http://www.w3.org/2000/svg}"
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?")
Point = tuple[float, float]


def groups(svg: str, cls: str) -> dict[str, ET.Element]:
    """The node or edge groups of an SVG, by their title (``red``, ``_init->red``)."""
    out = {}
    for g in ET.fromstring(svg).iter(f"{_NS}g"):
        title = g.find(f"{_NS}title")
        if g.get("class") == cls and title is not None and title.text:
            out[title.text] = g
    return out


def centre(node: ET.Element) -> tuple[Point, float]:
    """The centre and radius of a node drawn as a circle (or a point)."""
    e = node.find(f"{_NS}ellipse")
    assert e is not None
    return (float(e.get("cx", "")), float(e.get("cy", ""))), float(e.get("rx", ""))


def pairs(text: str) -> list[Point]:
    xs = [float(v) for v in _NUMBER.findall(text)]
    return list(zip(xs[::2], xs[1::2], strict=True))


@pytest.mark.parametrize(("file", "name"), [("cars.fsm", "Cars"),
                                            ("traffic_light.fsm", "TrafficLight")])
def test_every_initial_arrow_runs_from_its_dot_to_its_state(file: str, name: str) -> None:
    machine = load_file(SPECS / file).machine(name)
    svg, why = diagram_svg(machine)
    assert svg is not None, why
    assert "<a" not in svg  # the tooltip's link is dropped, its drawing kept
    nodes, edges = groups(svg, "node"), groups(svg, "edge")
    arrows = {title: g for title, g in edges.items() if title.startswith("_init")}
    assert len(arrows) == len(machine.initial)
    targets = []
    for title, g in arrows.items():
        dot_id, state = title.split("->")
        (dx, dy), dot_r = centre(nodes[dot_id])
        (sx, sy), state_r = centre(nodes[state])
        path, head = next(g.iter(f"{_NS}path"), None), next(g.iter(f"{_NS}polygon"), None)
        assert path is not None and head is not None, f"{title} is drawn without its arrow"
        start = pairs(path.get("d", ""))[0]
        tip = min(pairs(head.get("points", "")), key=lambda p: math.dist(p, (sx, sy)))
        assert math.dist(start, (dx, dy)) < dot_r + 2  # leaves its own dot
        assert abs(math.dist(tip, (sx, sy)) - state_r) < 2  # touches its own state
        for other in machine.states:  # and no other state
            if other != state:
                (ox, oy), other_r = centre(nodes[other])
                assert math.dist(tip, (ox, oy)) > other_r + 2
        targets.append(state)
    assert sorted(targets) == sorted(machine.initial)
