"""Bisimulation by partition refinement, and minimisation as the quotient machine.

Two states are bisimilar when every reaction of one (input symbol, output symbol, next
state) is matched by a reaction of the other with the same symbols into a bisimilar
state, both ways. The coarsest such partition is computed with the Paige–Tarjan
algorithm (relational coarsest partition, "process the smaller half", with counters for
the three-way split): O(m log n) for m labelled transitions and n states. The labels
are pairs (cube of input symbols, output symbol), where the cubes partition the input
symbols so that every guard of both machines is constant on each cube.

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> m = load_text('''machine Twice {
...   input t
...   output on
...   initial a
...   a -> b when t / on
...   a -> a else
...   b -> a when t / on
...   b -> b else
... }''').machine("Twice")
>>> r = minimise(m)
>>> r.classes
(('a', 'b'),)
>>> r.machine.states
('a',)
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ..model import expr as E
from ..model.machine import Machine, Transition, resolve_else
from ..model.trace import Step, Trace, format_symbol
from ..results import CheckResult, Status
from .refinement import CubeGuard, CubeTable, Move, check_containment, require_pure
from .simulate import is_trace

# -- the partition refinement ---------------------------------------------------------------


def coarsest_bisimulation(n: int, edges: Sequence[tuple[int, int, int]]) -> list[int]:
    """The block of each state in the coarsest bisimulation of a labelled graph.

    Parameters
    ----------
    n
        The number of states, ``0 .. n-1``.
    edges
        ``(source, label, target)`` triples; labels are integers.

    Returns
    -------
    list[int]
        ``block[x]`` for every state: equal blocks exactly for bisimilar states, numbered
        in order of their first state.

    Examples
    --------
    >>> coarsest_bisimulation(4, [(0, 0, 1), (2, 0, 3), (1, 1, 1)])
    [0, 1, 2, 3]
    >>> coarsest_bisimulation(4, [(0, 0, 1), (2, 0, 3), (1, 1, 1), (3, 1, 3)])
    [0, 1, 0, 1]
    """
    preds: list[list[int]] = [[] for _ in range(n)]
    out_labels: list[set[int]] = [set() for _ in range(n)]
    for e, (x, a, y) in enumerate(edges):
        preds[y].append(e)
        out_labels[x].add(a)
    # Q starts stable with respect to the one compound block U: split by labels enabled.
    groups: dict[frozenset[int], list[int]] = {}
    for x in range(n):
        groups.setdefault(frozenset(out_labels[x]), []).append(x)
    blocks: list[set[int]] = [set(g) for g in groups.values()]
    block_of = [0] * n
    for b, members in enumerate(blocks):
        for x in members:
            block_of[x] = b
    compound: list[set[int]] = [set(range(len(blocks)))]
    comp_of = [0] * len(blocks)
    # count[rec] = number of a-edges from x into the compound block the record stands for.
    rec_val: list[int] = []
    rec_of_edge = [0] * len(edges)
    first: dict[tuple[int, int], int] = {}
    for e, (x, a, _y) in enumerate(edges):
        r = first.get((x, a))
        if r is None:
            r = first[(x, a)] = len(rec_val)
            rec_val.append(0)
        rec_val[r] += 1
        rec_of_edge[e] = r
    work = [0] if len(compound[0]) >= 2 else []

    def split(marked: Iterable[int]) -> None:
        touched: dict[int, list[int]] = {}
        for x in marked:
            touched.setdefault(block_of[x], []).append(x)
        for b, xs in touched.items():
            if len(xs) == len(blocks[b]):
                continue
            nb = len(blocks)
            moved = set(xs)
            blocks[b] -= moved
            blocks.append(moved)
            for x in xs:
                block_of[x] = nb
            c = comp_of[b]
            comp_of.append(c)
            compound[c].add(nb)
            if len(compound[c]) == 2:
                work.append(c)

    while work:
        c = work.pop()
        if len(compound[c]) < 2:
            continue
        it = iter(compound[c])
        b1, b2 = next(it), next(it)
        small = b1 if len(blocks[b1]) <= len(blocks[b2]) else b2
        compound[c].discard(small)
        comp_of[small] = len(compound)
        compound.append({small})
        if len(compound[c]) >= 2:
            work.append(c)
        # Snapshot: the splits below may split the small block itself.
        by_label: dict[int, list[int]] = {}
        for y in list(blocks[small]):
            for e in preds[y]:
                by_label.setdefault(edges[e][1], []).append(e)
        for _a, es in by_label.items():
            into_small: dict[int, int] = {}
            old_rec: dict[int, int] = {}
            for e in es:
                x = edges[e][0]
                into_small[x] = into_small.get(x, 0) + 1
                old_rec[x] = rec_of_edge[e]
            split(into_small)
            # Three-way split: those whose every a-edge into the old compound goes into
            # the small block, and those that also reach the rest of it.
            split(x for x, k in into_small.items() if k == rec_val[old_rec[x]])
            new_rec: dict[int, int] = {}
            for e in es:
                x = edges[e][0]
                r = new_rec.get(x)
                if r is None:
                    r = new_rec[x] = len(rec_val)
                    rec_val.append(0)
                rec_val[rec_of_edge[e]] -= 1
                rec_val[r] += 1
                rec_of_edge[e] = r
    # Blocks numbered in order of their first state, so that results are reproducible.
    canon: dict[int, int] = {}
    return [canon.setdefault(b, len(canon)) for b in block_of]


# -- machines as labelled graphs -------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Graph:
    """Several machines' states numbered together, edges labelled (cube, output)."""

    tables: tuple[CubeTable, ...]
    offsets: tuple[int, ...]
    n: int
    edges: tuple[tuple[int, int, int], ...]
    labels: tuple[tuple[int, frozenset[str]], ...]  # label -> (cube pos, output)
    moves: tuple[tuple[tuple[int, Move], ...], ...]  # state -> (label, move)


def _graph(tables: Sequence[CubeTable]) -> _Graph:
    """One partition of the input symbols on which every guard of every state is
    constant, and the labelled edges of all machines over it."""
    # (global state, guard, move, number of the machine's first state)
    guards: list[tuple[int, CubeGuard, Move, int]] = []
    offsets: list[int] = []
    n = 0
    for t in tables:
        offsets.append(n)
        for s in range(len(t.states)):
            for g, move in t.guarded(s):
                guards.append((n + s, g, move, n))
        n += len(t.states)
    index = tables[0].index
    leaves: list[tuple[int, list[int]]] = []

    def go(pos: int, neg: int, pending: list[int], on: list[int]) -> None:
        still: list[int] = []
        now = list(on)
        for k in pending:
            v = guards[k][1].on(pos, neg, index)
            if v is None:
                still.append(k)
            elif v:
                now.append(k)
        if not still:
            leaves.append((pos, now))
            return
        free = guards[still[0]][1].mask & ~(pos | neg)
        bit = free & -free
        go(pos | bit, neg, still, now)
        go(pos, neg | bit, still, now)

    go(0, 0, list(range(len(guards))), [])
    label_id: dict[tuple[int, frozenset[str]], int] = {}
    edges: list[tuple[int, int, int]] = []
    moves: list[list[tuple[int, Move]]] = [[] for _ in range(n)]
    for j, (_pos, on) in enumerate(leaves):
        for k in sorted(on):
            state, _g, move, base = guards[k]
            key = (j, move.output)
            lab = label_id.setdefault(key, len(label_id))
            target = base + move.target
            edges.append((state, lab, target))
            moves[state].append((lab, move))
    labels = [(0, frozenset[str]())] * len(label_id)
    for (j, out), lab in label_id.items():
        labels[lab] = (leaves[j][0], out)
    return _Graph(tuple(tables), tuple(offsets), n, tuple(edges), tuple(labels),
                  tuple(tuple(m) for m in moves))


# -- equivalence ----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class BisimulationResult:
    """The verdict of "``a`` and ``b`` are bisimilar", with a distinguishing trace.

    ``counterexample`` is a trace of the machine named ``trace_of``: a behavior the other
    lacks when their behaviors differ; otherwise one reaction that the other machine,
    in its initial state, can only match into states that are not bisimilar.
    """

    status: Status
    message: str
    classes: tuple[tuple[str, ...], ...] = ()
    counterexample: Trace | None = None
    trace_of: str | None = None

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample)


def _type_mismatches(a: Machine, b: Machine) -> list[str]:
    out = []
    for kind, xs, ys in (("input", a.inputs, b.inputs), ("output", a.outputs, b.outputs)):
        out += [f"{kind} '{s}' of {a.name} is not an {kind} of {b.name}" for s in xs
                if s not in ys]
        out += [f"{kind} '{s}' of {b.name} is not an {kind} of {a.name}" for s in ys
                if s not in xs]
    return out


def check_bisimulation(a: Machine, b: Machine) -> BisimulationResult:
    """Whether ``a`` and ``b`` are bisimilar (every initial state of each is bisimilar to
    an initial state of the other)."""
    require_pure(a, "bisimulation")
    require_pure(b, "bisimulation")
    mismatches = _type_mismatches(a, b)
    if mismatches:
        return BisimulationResult("fails", f"{a.name} and {b.name} are not bisimilar: "
                                  "their signals differ: " + "; ".join(mismatches))
    signals = a.inputs
    ta, tb = CubeTable(a, signals), CubeTable(b, signals)
    g = _graph([ta, tb])
    block = coarsest_bisimulation(g.n, g.edges)
    off = g.offsets[1]
    classes: dict[int, list[str]] = {}
    for x in range(g.n):
        name = f"{a.name}.{ta.states[x]}" if x < off else f"{b.name}.{tb.states[x - off]}"
        classes.setdefault(block[x], []).append(name)
    shown = tuple(tuple(c) for c in classes.values())
    init_a = [block[s] for s in ta.initial]
    init_b = [block[off + s] for s in tb.initial]
    if all(x in init_b for x in init_a) and all(y in init_a for y in init_b):
        return BisimulationResult("holds", f"{a.name} and {b.name} are bisimilar "
                                  f"({len(shown)} classes of states)", shown)
    # Evidence: a behavior one has and the other lacks, if there is one (shortest).
    for one, other in ((a, b), (b, a)):
        r = check_containment(one, other)
        if r.status == "fails":
            assert r.counterexample is not None
            return BisimulationResult(
                "fails", f"{a.name} and {b.name} are not bisimilar: {r.message}", shown,
                r.counterexample, one.name)
    return _branching_evidence(a, b, ta, tb, g, block, shown)


def _branching_evidence(a: Machine, b: Machine, ta: CubeTable, tb: CubeTable, g: _Graph,
                        block: list[int], shown: tuple[tuple[str, ...], ...]
                        ) -> BisimulationResult:
    # Same behaviors, different branching: an initial state of one with no bisimilar
    # initial state in the other has a reaction the other's initial state cannot match
    # into a bisimilar state (the partition is a fixpoint, so one step shows it).
    off = g.offsets[1]
    sides = ((a, ta, 0, b, tb, off), (b, tb, off, a, ta, 0))
    for m1, t1, o1, m2, t2, o2 in sides:
        others = {block[o2 + s] for s in t2.initial}
        for s1 in t1.initial:
            if block[o1 + s1] in others:
                continue
            s2 = t2.initial[0]
            # Either state of the pair may make the move the other cannot match.
            pair = ((m1, t1, o1, s1, m2, t2, o2, s2), (m2, t2, o2, s2, m1, t1, o1, s1))
            for mm, tm, om, sm, mo, to, oo, so in pair:
                for lab, move in g.moves[om + sm]:
                    reach = {block[oo + mv.target] for lb, mv in g.moves[oo + so]
                             if lb == lab}
                    if block[om + move.target] in reach:
                        continue
                    return _evidence(a, b, mm, tm, sm, mo, to, so, g.labels[lab], move,
                                     shown)
    raise AssertionError("non-bisimilar initial states without a distinguishing move")


def _evidence(a: Machine, b: Machine, mm: Machine, tm: CubeTable, sm: int, mo: Machine,
              to: CubeTable, so: int, label: tuple[int, frozenset[str]], move: Move,
              shown: tuple[tuple[str, ...], ...]) -> BisimulationResult:
    pos, out = label
    x = tm.symbol(pos)
    trace = Trace((Step(tm.states[sm], x & set(mm.inputs), move.full_output, (), move.line),),
                  tm.states[move.target])
    why = is_trace(mm, trace)
    if why is not None:
        raise AssertionError(f"bisimulation evidence does not replay: {why}")
    msg = (f"{a.name} and {b.name} have the same behaviors but are not bisimilar: "
           f"{mm.name} in {tm.states[sm]} can react to {format_symbol(x, mm.inputs)} with "
           f"{format_symbol(out, mm.outputs)} into {tm.states[move.target]}, and "
           f"{mo.name} in {to.states[so]} has no matching reaction into a state "
           "bisimilar to that one")
    return BisimulationResult("fails", msg, shown, trace, mm.name)


def check_equivalent(a: Machine, b: Machine) -> CheckResult:
    """``check equivalent OTHER`` in the block of ``a``."""
    return check_bisimulation(a, b).to_check_result()


# -- minimisation ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Minimised:
    """The quotient machine, and the states of the original each of its states stands
    for (unreachable states are dropped and listed in ``unreachable``)."""

    machine: Machine
    classes: tuple[tuple[str, ...], ...]
    unreachable: tuple[str, ...]


def minimise(machine: Machine) -> Minimised:
    """The quotient of ``machine``'s reachable part by bisimilarity.

    Each state of the quotient is named after the first state (in declaration order) of
    its class, and has that state's transitions, retargeted to classes; for a
    deterministic machine this is the minimal machine with the same behaviors.
    """
    require_pure(machine, "minimisation")
    t = CubeTable(machine, machine.inputs)
    g = _graph([t])
    seen = set(t.initial)
    queue = deque(t.initial)
    while queue:
        s = queue.popleft()
        for _lab, mv in g.moves[s]:
            if mv.target not in seen:
                seen.add(mv.target)
                queue.append(mv.target)
    reach = sorted(seen)
    local = {s: i for i, s in enumerate(reach)}
    edges = [(local[x], lab, local[y]) for x, lab, y in g.edges if x in seen]
    block = coarsest_bisimulation(len(reach), edges)
    classes: dict[int, list[str]] = {}
    for s in reach:
        classes.setdefault(block[local[s]], []).append(t.states[s])
    rep = {name: members[0] for members in classes.values() for name in members}
    out: list[Transition] = []
    for members in classes.values():
        r = members[0]
        kept: set[tuple[str, E.Expr, frozenset[str], bool]] = set()
        for tr in machine.transitions_from(r):
            if tr.target not in rep:
                continue  # never enabled: its target would be reachable otherwise
            key = (rep[tr.target], tr.guard, tr.outputs, tr.is_else)
            if key in kept and not tr.is_else:
                continue
            kept.add(key)
            out.append(Transition(r, rep[tr.target], tr.guard, tr.outputs, tr.is_else,
                                  tr.assignments, tr.line, tr.span))
    states = tuple(members[0] for members in classes.values())
    order = {s: i for i, s in enumerate(machine.states)}
    states = tuple(sorted(states, key=order.__getitem__))
    initial = tuple(dict.fromkeys(rep[s] for s in machine.initial))
    by_state = sorted(out, key=lambda tr: order[tr.source])
    quotient = Machine(machine.name, machine.inputs, machine.outputs, states, initial,
                       resolve_else(by_state), machine.stutter, (), machine.span)
    ordered = tuple(sorted((tuple(m) for m in classes.values()), key=lambda c: order[c[0]]))
    unreachable = tuple(s for s in machine.states if s not in rep)
    return Minimised(quotient, ordered, unreachable)


__all__ = [
    "BisimulationResult",
    "Minimised",
    "check_bisimulation",
    "check_equivalent",
    "coarsest_bisimulation",
    "minimise",
]
