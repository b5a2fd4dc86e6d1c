"""Systems as block diagrams: one box per member, the signals between them as wires.

The seed draws a composition as actors and their wiring: each member is a box (here
holding its own state diagram, with its initial marks), and an output of one member
that feeds the same-named input of another is an arrow between the two boxes,
labelled with the signal. The system's inputs enter from the left, its outputs leave to
the right; a feedback loop is an arrow going back. A member that is itself a system is
a box of boxes, wired inside as it is wired on its own; a wire that reaches it goes to
the member inside that emits or reads the signal.

All signals between the same two members share one arrow (``sigR, sigG, sigY``); an
enumerated signal is named once (``light``, not its values); a hidden signal's wire is
dashed. The boxes are stacked in the reaction order and the wires run between them, so
the picture is as wide as the widest member, not as the sum of them.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> system = load_file("specs/intersection.fsm").systems["Intersection"]
>>> dot = system_dot(system)
>>> [w.label for w in wires(system)][:2]
['timeR, timeG, timeY, isCar', 'sigR, sigG, sigY']
>>> "subgraph cluster_TrafficLight" in dot
True
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import pairwise

from ..model.machine import Machine
from ..model.signals import signal_of
from ..model.system import Member, System
from .diagram import DotCluster, DotEdge, DotNode, StateDiagram, graph_dot, state_diagram

Path = tuple[str, ...]  # a member's path: ("Lights", "l1") inside a nested system
# add(tail, head, signal, hidden): one signal on the wire from tail to head
_Add = Callable[[Path, Path, str, bool], None]
_WIRE = "#1f4e9a"
_PORT_ATTRS = (("shape", "plaintext"), ("fontcolor", _WIRE), ("fontsize", "12"))


@dataclass(frozen=True, slots=True)
class Wire:
    """An arrow of the block diagram: from the member ``tail`` to the member ``head``
    (paths of member names, ``("Lights", "l1")`` inside a nested system; ``()`` for the
    system's own inputs on the left and outputs on the right), carrying ``signals``.
    ``hidden`` when the system hides them."""

    tail: Path
    head: Path
    signals: tuple[str, ...]
    hidden: bool = False

    @property
    def names(self) -> tuple[str, ...]:
        """The signals, an enumerated one by its name only (once)."""
        return tuple(dict.fromkeys(map(signal_of, self.signals)))

    @property
    def label(self) -> str:
        """The signals' names as one line."""
        return ", ".join(self.names)


def wires(system: System) -> list[Wire]:
    """Every arrow of ``system``'s block diagram, nested systems' inner wires included.

    The system's inputs come first (from ``()``), then the wires between members in the
    order of the emitters, then the outputs (to ``()``).

    >>> from fsmcheck.lang.loader import load_file
    >>> head = load_file("specs/signal_head.fsm").systems["SignalHead"]
    >>> [(w.tail, w.head, w.label, w.hidden) for w in wires(head)]  # doctest: +NORMALIZE_WHITESPACE
    [((), ('Controller',), 'timeR, timeG, timeY, isCar', False),
     (('Controller',), ('LampDriver',), 'light', True),
     (('LampDriver',), (), 'sigR, sigG, sigY', False)]
    """
    grouped: dict[tuple[Path, Path, bool], list[str]] = {}

    def add(tail: Path, head: Path, signal: str, hidden: bool) -> None:
        grouped.setdefault((tail, head, hidden), []).append(signal)

    for s in system.inputs:
        for m in system.members:
            if s in m.machine.inputs:
                for leaf in _readers((m.name,), m, s):
                    add((), leaf, s, False)
    _inner_wires(system, (), add)
    for k, m in enumerate(system.members):
        for o in m.machine.outputs:
            if o in system.outputs and system.driver.get(o) == k:
                add(_emitter((m.name,), m, o), (), o, False)
    inputs = [w for w in grouped if w[0] == ()]
    outputs = [w for w in grouped if w[1] == ()]
    between = [w for w in grouped if w[0] != () and w[1] != ()]
    return [Wire(t, h, tuple(grouped[(t, h, x)]), x) for t, h, x in [*inputs, *between,
                                                                       *outputs]]


def _inner_wires(system: System, path: Path, add: _Add) -> None:
    """The wires between the members of ``system`` (at ``path``), and inside them."""
    if not system.asynchronous:
        driver = system.driver
        for k in system.order or range(len(system.members)):
            m = system.members[k]
            for o in m.machine.outputs:
                for j, r in enumerate(system.members):
                    if j != k and o in r.machine.inputs and driver.get(o) == k:
                        for leaf in _readers((*path, r.name), r, o):
                            add(_emitter((*path, m.name), m, o), leaf, o,
                                o in system.hidden)
    for m in system.members:
        if m.system is not None:
            _inner_wires(m.system, (*path, m.name), add)


def _emitter(path: Path, member: Member, signal: str) -> Path:
    """The member (a leaf: a machine) that emits ``signal`` of ``member``'s outputs."""
    if member.system is None:
        return path
    inner = next(m for m in member.system.members if signal in m.machine.outputs)
    return _emitter((*path, inner.name), inner, signal)


def _readers(path: Path, member: Member, signal: str) -> Iterator[Path]:
    """The members (leaves) that read ``signal``, an input of ``member``."""
    if member.system is None:
        yield path
        return
    for m in member.system.members:
        if signal in m.machine.inputs:
            yield from _readers((*path, m.name), m, signal)


def _leaves(system: System, path: Path = ()) -> Iterator[tuple[Path, Member]]:
    """The members that are machines, at their paths, in the reaction order."""
    for m in _in_order(system):
        if m.system is None:
            yield (*path, m.name), m
        else:
            yield from _leaves(m.system, (*path, m.name))


def _id(path: Path) -> str:
    """The id of the box at ``path`` (``Lights.l1``); its nodes' ids are ``Lights.l1/red``
    (member names are identifiers: no '.' or '/')."""
    return ".".join(path)


def _cluster(member: Member, path: Path, diagrams: dict[Path, StateDiagram],
             pins: dict[Path, list[str]]) -> DotCluster:
    """The box of one member: its state diagram (``pins`` are the names of the wires
    coming in, written beside its initial point), or the boxes of its members."""
    attrs = (("style", "rounded"), ("color", "gray40"), ("fontsize", "13"),
             ("labeljust", "l"))
    if member.system is not None:
        inner = tuple(_cluster(m, (*path, m.name), diagrams, pins)
                      for m in _in_order(member.system))
        return DotCluster(_id(path), (f"{member.name} (system)",), clusters=inner,
                          attrs=(*attrs, ("style", "rounded,dashed"), ("margin", "12")))
    d = diagrams[path]
    prefix = _id(path) + "/"
    point = _point(path, d)
    names = (("xlabel", "\n".join(pins[path])), ("fontcolor", _WIRE), ("fontsize", "12")
             ) if path in pins else ()
    nodes = tuple(DotNode(prefix + n.id, n.lines,
                          (*n.attrs, *names) if prefix + n.id == point else n.attrs)
                  for n in d.nodes)
    edges = tuple(DotEdge(prefix + e.tail, prefix + e.head, e.lines,
                          (*e.attrs, ("weight", "10")) if prefix + e.tail == point
                          else e.attrs)
                  for e in d.edges)
    return DotCluster(_id(path), _room_for_loops((member.name, *d.title[1:]), d.edges),
                      nodes, edges, attrs=attrs, node_attrs=d.node_attrs)


def _room_for_loops(title: tuple[str, ...], edges: tuple[DotEdge, ...]
                    ) -> tuple[str, ...]:
    """A box's title with room for its self-loops' labels.

    Graphviz sizes a box by its nodes and title, not by its self-loops' labels, so a
    label of several lines (a counter's ``count == 1 / timeR do count := count + 1``
    ...) would stick out of its top and sides. The title gets blank lines for the
    label's height and its last line spaces for its width.
    """
    loops = [e.lines for e in edges if e.tail == e.head]
    lines = max(map(len, loops), default=1)
    widest = max((len(line) for ls in loops for line in ls), default=0)
    # A space is about half as wide as an average character, and the title's 13-point
    # font is larger than the edges' 11 points.
    padded = [*title, *[""] * (lines // 2)]
    padded[-1] = padded[-1].ljust(int(widest * 1.7))
    return tuple(padded)


def _in_order(system: System) -> list[Member]:
    return [system.members[k] for k in system.order or range(len(system.members))]


def _farthest(machine: Machine) -> str:
    """The state farthest from the initial ones (by transitions, breadth first): in the
    right-most column of a left-to-right diagram, where outputs leave."""
    depth = dict.fromkeys(machine.initial, 0)
    queue = deque(depth)
    while queue:
        s = queue.popleft()
        for t in machine.transitions_from(s):
            if t.target not in depth:
                depth[t.target] = depth[s] + 1
                queue.append(t.target)
    return max(reversed(machine.states), key=lambda s: depth.get(s, 0))


def system_dot(system: System) -> str:
    """The block diagram of ``system`` as DOT text (see the module's docstring)."""
    machines = dict(_leaves(system))
    diagrams = {p: state_diagram(m.machine) for p, m in machines.items()}
    nodes: list[DotNode] = []
    edges: list[DotEdge] = []
    ports: dict[str, list[DotNode]] = {"min": [], "max": []}
    pins: dict[Path, list[str]] = {}  # member -> names of wires into it
    for k, w in enumerate(wires(system)):
        attrs: list[tuple[str, str]] = [("color", _WIRE), ("fontcolor", _WIRE),
                                        ("penwidth", "1.6"), ("fontsize", "12")]
        if w.hidden:
            attrs.append(("style", "dashed"))
        if w.tail == ():  # an input of the system, from the first column
            ports["min"].append(DotNode(f"_in{k}", w.names, _PORT_ATTRS))
            edges.append(DotEdge(f"_in{k}", _point(w.head, diagrams[w.head]), (),
                                 (*attrs, ("lhead", _cluster_id(w.head)))))
        elif w.head == ():  # an output, to the last column
            machine = machines[w.tail].machine
            ports["max"].append(DotNode(f"_out{k}", w.names, _PORT_ATTRS))
            edges.append(DotEdge(_state(w.tail, _farthest(machine)), f"_out{k}", (),
                                 (*attrs, ("ltail", _cluster_id(w.tail)))))
        else:  # between two boxes, to the reader's initial point, its names beside it
            pins.setdefault(w.head, []).append(w.label)
            edges.append(DotEdge(_state(w.tail, machines[w.tail].machine.states[0]),
                                 _point(w.head, diagrams[w.head]), (),
                                 (*attrs, ("ltail", _cluster_id(w.tail)),
                                  ("constraint", "false"))))
    # The boxes stacked in the reaction order: their first initial points (all in the
    # first column) tied in that order by invisible edges of no length.
    points = [_point(p, d) for p, d in diagrams.items()]
    edges += [DotEdge(a, b, (), (("style", "invis"), ("minlen", "0")))
              for a, b in pairwise(points)]
    clusters = [_cluster(m, (m.name,), diagrams, pins) for m in _in_order(system)]
    clusters += [DotCluster(f"_{rank}", (), tuple(group), attrs=(("rank", rank),), box=False)
                 for rank, group in ports.items() if group]
    title = [f"{system.name}: {'interleaving' if system.asynchronous else 'synchronous'} "
             f"composition of {', '.join(m.name for m in system.members)}"]
    if system.hidden:
        title.append("dashed: hidden signals")
    return graph_dot(system.name, nodes, edges, title=title, clusters=clusters,
                     graph_attrs=[("compound", "true"), ("nodesep", "0.3"),
                                  ("ranksep", "0.3")])


def _cluster_id(path: Path) -> str:
    return "cluster_" + _id(path)


def _state(path: Path, state: str) -> str:
    return _id(path) + "/" + state


def _point(path: Path, diagram: StateDiagram) -> str:
    """The first initial point of the box at ``path``: arrows into the box aim at it."""
    first = next(n.id for n in diagram.nodes if ("shape", "point") in n.attrs)
    return _state(path, first)
