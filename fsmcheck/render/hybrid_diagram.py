"""A hybrid automaton's diagram as the seed's Figure 1.12 draws one: each mode a box with
its name, its flows and its invariant; each transition an arrow labelled with its guard,
its outputs and its resets; the initial arrow with the initial values."""

from __future__ import annotations

from ..model.hybrid import HybridAutomaton, number_text
from .diagram import DotEdge, DotNode, graph_dot


def hybrid_dot(a: HybridAutomaton) -> str:
    """DOT text for ``a`` (parameters by name, as written; their values in the title)."""
    nodes = [DotNode("__init__", ("",), (("shape", "point"), ("width", "0.1")))]
    for m in a.modes:
        lines = (m.name, *m.flow_text, *([m.invariant_text] if m.invariant_text else []))
        nodes.append(DotNode(m.name, lines, (("shape", "box"), ("style", "rounded"))))
    start = ", ".join(f"{v} := {number_text(x)}"
                      for v, x in zip(a.variables, a.initial_values, strict=True))
    edges = [DotEdge("__init__", a.initial_mode, (start,) if start else ())]
    for j in a.jumps:
        label = j.guard_text or "true"
        if j.outputs:
            label += " / " + ", ".join(j.outputs)
        lines = (label, *j.reset_text)
        edges.append(DotEdge(j.source, j.target, lines))
    params = ", ".join(f"{p} = {number_text(v)}" for p, v in a.params)
    regularised = (f"regularised: every mode lasts at least {number_text(a.min_dwell)}"
                   if a.min_dwell is not None else "")
    title = tuple(t for t in (a.name, params, regularised) if t)
    return graph_dot(a.name, nodes, edges, title=title)
