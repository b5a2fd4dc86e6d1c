"""State diagrams for the page: Graphviz's SVG, re-written from a whitelist.

The SVG comes from :mod:`fsmcheck.render.diagram`. It is parsed as XML and written out
again with only drawing elements and attributes (no scripts, links, ``on*`` handlers or
foreign content), every text and attribute escaped here, so that names such as
``<img src=x onerror=alert(1)>`` stay text when the SVG is inlined in the HTML. Node and
edge groups get ``data-node`` / ``data-edge`` indices (a state's position in the
machine's ``states``, an edge's in :func:`~fsmcheck.explorer.data.edge_groups`), which
is how the page highlights them without putting names in selectors.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from xml.sax.saxutils import escape, quoteattr

from ..errors import FsmError
from ..model.machine import Machine
from ..render.diagram import machine_dot, render_dot
from .data import edge_groups

_SVG = "{http://www.w3.org/2000/svg}"
_ELEMENTS = {"svg", "g", "title", "polygon", "polyline", "ellipse", "path", "text", "rect",
             "line", "circle", "tspan"}
_ATTRIBUTES = {"width", "height", "viewBox", "transform", "class", "fill", "stroke",
               "stroke-width", "stroke-dasharray", "stroke-opacity", "fill-opacity",
               "points", "d", "cx", "cy", "rx", "ry", "r", "x", "y", "x1", "y1", "x2", "y2",
               "text-anchor", "font-family", "font-size", "font-weight", "font-style"}

#: Machines larger than this are not laid out (Graphviz would take minutes); the page
#: says so instead of drawing.
MAX_DRAWN_STATES = 150
MAX_DRAWN_EDGES = 600


def diagram_svg(machine: Machine) -> tuple[str | None, str]:
    """The machine's diagram as safe inline SVG, or None and the reason it is not drawn."""
    groups = edge_groups(machine)
    if len(machine.states) > MAX_DRAWN_STATES or len(groups) > MAX_DRAWN_EDGES:
        return None, (f"{machine.name} has {len(machine.states)} states and {len(groups)} "
                      f"edges: too large to lay out (at most {MAX_DRAWN_STATES} states)")
    try:
        raw = render_dot(machine_dot(machine), "svg")
    except FsmError as err:
        return None, err.diagnostics[0].message
    return sanitize(raw, machine), ""


def sanitize(raw: bytes, machine: Machine) -> str:
    """Graphviz SVG re-written from the whitelist, nodes and edges numbered."""
    root = ET.fromstring(raw)  # Graphviz's own output: no entities beyond XML's
    nodes = {s: k for k, s in enumerate(machine.states)}
    edges = {f"{a}->{b}": k for k, (a, b) in enumerate(edge_groups(machine))}
    out: list[str] = []
    _write(root, out, nodes, edges)
    return "".join(out)


def _write(el: ET.Element, out: list[str], nodes: dict[str, int],
           edges: dict[str, int]) -> None:
    tag = el.tag.removeprefix(_SVG)
    if tag == "a":
        # Graphviz wraps the drawing of an element with a tooltip (the initial-state
        # arrows) in a link: the drawing stays, the link goes.
        for child in el:
            _write(child, out, nodes, edges)
        return
    if tag not in _ELEMENTS:
        return
    attrs = {k: v for k, v in el.attrib.items() if k in _ATTRIBUTES}
    if tag == "svg":
        attrs["xmlns"] = "http://www.w3.org/2000/svg"
    if tag == "g" and el.get("class") in ("node", "edge"):
        title = el.find(f"{_SVG}title")
        name = title.text if title is not None and title.text else ""
        if el.get("class") == "node" and name in nodes:
            attrs["data-node"] = str(nodes[name])
        elif el.get("class") == "edge" and name in edges:
            attrs["data-edge"] = str(edges[name])
    out.append(f"<{tag}" + "".join(f" {k}={quoteattr(v)}" for k, v in attrs.items()) + ">")
    if el.text and tag in ("text", "title", "tspan"):
        out.append(escape(el.text))
    for child in el:
        _write(child, out, nodes, edges)
        if child.tail and tag in ("text", "tspan"):
            out.append(escape(child.tail))
    out.append(f"</{tag}>")
