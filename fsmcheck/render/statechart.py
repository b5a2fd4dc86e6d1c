"""A hierarchical machine drawn as statecharts are drawn (docs/statecharts.md).

A refined state is a cluster (a rounded box labelled with its name) holding its
refinement; the regions of an AND-state are clusters with dashed borders side by side
inside it; every region has its own initial mark (a dot and an arrow to its initial
state); a state entered by a history transition holds an ``H`` circle, where history
transitions end; a preemptive transition starts with a small circle (Lee & Seshia draw
it so); a final state has a double border. Edges to and from a refined state end at its
border (Graphviz's ``lhead``/``ltail``).
"""

from __future__ import annotations

from ..lang.hierarchy import HierarchicalMachine, HTransition, Region
from ..model.expr import to_text
from ..model.signals import symbol_text
from .diagram import _escape


def _q(text: str) -> str:
    return '"' + _escape(text).replace('"', '\\"') + '"'


def _label(t: HTransition) -> str:
    guard = "else" if t.is_else else to_text(t.guard, style="seed")
    outs = ", ".join(symbol_text(o) for o in sorted(t.outputs))
    text = f"{guard} / {outs}" if outs else guard
    if t.assignments:
        text += " do " + ", ".join(f"{a.name} := {to_text(a.expr, style='seed')}"
                                   for a in t.assignments)
    return text


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.edges: list[str] = []

    def node(self, region: Region, state: str) -> str:
        return f"{region.key}/{state}"

    def anchor(self, region: Region, state: str) -> str:
        return f"{region.key}/{state}/anchor"

    def history(self, region: Region, state: str) -> str:
        return f"{region.key}/{state}/H"

    def region(self, r: Region, indent: str) -> None:
        init = f"{r.key}/initial"
        self.lines.append(f'{indent}{_q(init)} [shape=point, width=0.1, label=""];')
        history_targets = {t.target for t in r.transitions if t.history}
        for s in r.states:
            ref = r.refinement(s)
            if ref is None:
                extra = ", peripheries=2" if s in r.finals else ""
                self.lines.append(f"{indent}{_q(self.node(r, s))} [label={_q(s)}{extra}];")
                continue
            self.lines.append(f"{indent}subgraph {_q('cluster ' + self.node(r, s))} {{")
            inner = indent + "    "
            self.lines.append(f"{inner}label={_q(s)}; style=rounded; labeljust=l;")
            self.lines.append(f'{inner}{_q(self.anchor(r, s))} [shape=point, width=0.01, '
                              'style=invis, label=""];')
            if s in history_targets:
                self.lines.append(f'{inner}{_q(self.history(r, s))} [shape=circle, '
                                  'label="H", width=0.3, fixedsize=true];')
            if ref.parallel:
                for sub in ref.regions:
                    self.lines.append(f"{inner}subgraph {_q('cluster ' + sub.key)} {{")
                    self.lines.append(f"{inner}    label={_q(sub.key)}; style=dashed;")
                    self.region(sub, inner + "    ")
                    self.lines.append(f"{inner}}}")
            else:
                self.region(ref.regions[0], inner)
            self.lines.append(f"{indent}}}")
        for s in r.initial:
            self.edge(init, r, s, None, ())
        for t in r.transitions:
            attrs: list[str] = [f"label={_q(_label(t))}"]
            if t.preemptive:
                attrs += ["dir=both", "arrowtail=odot"]
            src = self.anchor(r, t.source) if r.refinement(t.source) else self.node(r, t.source)
            if r.refinement(t.source):
                attrs.append(f"ltail={_q('cluster ' + self.node(r, t.source))}")
            self.edge(src, r, t.target, t, attrs)

    def edge(self, src: str, r: Region, target: str, t: HTransition | None,
             attrs: list[str] | tuple[str, ...]) -> None:
        out = list(attrs)
        if r.refinement(target) is None:
            dst = self.node(r, target)
        elif t is not None and t.history:
            dst = self.history(r, target)
        else:
            dst = self.anchor(r, target)
            out.append(f"lhead={_q('cluster ' + self.node(r, target))}")
        tail = f" [{', '.join(out)}]" if out else ""
        self.edges.append(f"    {_q(src)} -> {_q(dst)}{tail};")


def statechart_dot(h: HierarchicalMachine) -> str:
    """DOT text for ``h`` as a statechart (see the module text)."""
    w = _Writer()
    w.region(h.top, "    ")
    head = [f"digraph {_q(h.name)} {{",
            f"    compound=true; rankdir=LR; label={_q(h.name)}; labelloc=t;",
            '    node [shape=box, style=rounded, fontname="Helvetica"];',
            '    edge [fontname="Helvetica", fontsize=10];']
    return "\n".join([*head, *w.lines, *w.edges, "}"]) + "\n"
