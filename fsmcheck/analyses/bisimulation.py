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
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..model import expr as E
from ..model.machine import Machine, Transition, resolve_else
from ..model.signals import Exclusion, groups, signal_of
from ..model.trace import Step, Trace, format_symbol
from ..results import CheckResult, Status
from .refinement import (
    CubeTable,
    Move,
    Piece,
    check_containment,
    invalid_symbol,
    require_pure,
)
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


def _minus(c: tuple[int, int], d: tuple[int, int], ex: Exclusion) -> list[tuple[int, int]]:
    """The closed cube ``c`` without the cube ``d``, as disjoint closed cubes: for each
    literal of ``d`` that ``c`` leaves open, the part of ``c`` with the earlier literals
    and this one negated (closing a cube drops only symbols that are not symbols)."""
    p, n = c
    dp, dn = d
    if p & dn or n & dp:
        return [c]
    out = []
    for bit in _bits(dp & ~p):
        if not p & (n | bit):
            out.append((p, n | bit))
        p, n = p | bit, ex.add_present(bit, n)
    for bit in _bits(dn & ~n):
        q = p | bit
        m = ex.add_present(bit, n)
        if not q & m:
            out.append((q, m))
        n |= bit
    return [(q, m) for q, m in out if not q & m]


def _bits(m: int) -> list[int]:
    out = []
    while m:
        b = m & -m
        out.append(b)
        m ^= b
    return out


def _regions(guards: Sequence[Sequence[tuple[int, int]]], cap: int, ex: Exclusion
             ) -> list[tuple[list[tuple[int, int]], set[int]]] | None:
    """The coarsest partition of the input symbols on which every guard is constant:
    each region as disjoint cubes, with the guards that hold on it.

    A guard is a list of disjoint closed cubes (where a move of a state is enabled).
    Regions are split one guard at a time, so there are exactly as many as there are
    distinct combinations of guard values that some symbol has (a decision tree over
    the signals would fragment them, up to 2^n for guards of different states).
    None when there would be more than ``cap``: guards of different states that read
    different signals multiply their regions, and labels are then not worth having.
    """
    regions: list[tuple[list[tuple[int, int]], set[int]]] = [([(0, 0)], set())]
    for gid, g in enumerate(guards):
        nxt: list[tuple[list[tuple[int, int]], set[int]]] = []
        for cubes, holds in regions:
            inside = [(p | gp, n | gn) for p, n in cubes for gp, gn in g
                      if not (p | gp) & (n | gn)]
            if not inside:
                nxt.append((cubes, holds))
                continue
            outside = list(cubes)
            for d in g:
                outside = [q for c in outside for q in _minus(c, d, ex)]
            nxt.append((inside, {*holds, gid}))
            if outside:
                nxt.append((outside, holds))
        if len(nxt) > cap:
            return None
        regions = nxt
    return regions


# Above this many regions of input symbols, the labelled graph would be too large, and
# the partition is refined by canonical signatures instead.
MAX_REGIONS = 1024

Member = tuple[int, int]  # (machine, state code): the states of several machines together


def _guards(table: CubeTable, state: int) -> dict[tuple[frozenset[str], int], list[
        tuple[int, int]]]:
    """Where each move of ``state`` (output, target) is enabled: the engine's cubes."""
    out: dict[tuple[frozenset[str], int], list[tuple[int, int]]] = {}
    for pc in table.pieces(state):
        for m in dict.fromkeys((m.output, m.target) for m in pc.moves):
            out.setdefault(m, []).append((pc.pos, pc.neg))
    return out


def bisimulation_blocks(tables: Sequence[CubeTable], members: Sequence[Member]) -> list[int]:
    """The block of each member in the coarsest bisimulation; ``members`` must be closed
    under successors (every state, or the reachable ones).

    The labels of the transitions are (region of input symbols, output), the regions
    being the coarsest partition of the input symbols on which every state's moves are
    constant, and Paige–Tarjan refines the partition in O(m log n). When the guards of
    different states read different signals, the regions multiply (a machine whose
    states each test their own few of 19 signals has hundreds of thousands); then each
    round compares canonical signatures instead (per state, a reduced ordered decision
    diagram over the signals it reads, its leaves the outputs and blocks of the targets).
    """
    ex = tables[0].exclusion
    number = {m: i for i, m in enumerate(members)}
    gid_of: dict[tuple[tuple[int, int], ...], int] = {}
    guard_cubes: list[tuple[tuple[int, int], ...]] = []
    entries: list[tuple[int, int, frozenset[str], int, int]] = []  # member, guard, move
    for i, (ti, s) in enumerate(members):
        for (output, target), cubes in _guards(tables[ti], s).items():
            key = tuple(sorted(cubes))
            gid = gid_of.get(key)
            if gid is None:
                gid = gid_of[key] = len(guard_cubes)
                guard_cubes.append(key)
            entries.append((i, gid, output, target, ti))
    regions = _regions(guard_cubes, MAX_REGIONS, ex)
    if regions is None:
        return _signature_blocks(tables, members, number)
    in_regions: list[list[int]] = [[] for _ in guard_cubes]
    for j, (_cubes, holds) in enumerate(regions):
        for gid in holds:
            in_regions[gid].append(j)
    label_id: dict[tuple[int, frozenset[str]], int] = {}
    edges: list[tuple[int, int, int]] = []
    for i, gid, output, target, ti in entries:
        for j in in_regions[gid]:
            edges.append((i, label_id.setdefault((j, output), len(label_id)),
                          number[(ti, target)]))
    return coarsest_bisimulation(len(members), edges)


def _signature_blocks(tables: Sequence[CubeTable], members: Sequence[Member],
                      number: dict[Member, int]) -> list[int]:
    ex = tables[0].exclusion

    def variable(bit: int) -> int:
        """The signal a bit belongs to, as a mask: an enumerated signal's whole group."""
        return bit | ex.mates.get(bit, 0)

    def tree(ti: int, pos: int, neg: int, pending: Sequence[Piece],
             block: list[int]) -> object:
        here = [pc for pc in pending if not (pos | pc.pos) & (neg | pc.neg)]
        leaves = {frozenset((m.output, block[number[(ti, m.target)]]) for m in pc.moves)
                  for pc in here}
        if len(leaves) == 1:
            return next(iter(leaves))
        free = 0
        for pc in here:
            free |= pc.pos | pc.neg
        free &= ~(pos | neg)
        # The first signal (in the universe's order) that the pieces read: an
        # enumerated signal is one many-valued test (absent, or one of its free values),
        # so that the reduced diagram is canonical on the valid symbols.
        var = min((variable(b) for b in _bits(free)), key=lambda v: v & -v)
        options = var & free
        children = [tree(ti, pos, neg | options, here, block)]
        children += [tree(ti, pos | b, ex.add_present(b, neg), here, block)
                     for b in _bits(options)]
        if all(c == children[0] for c in children):
            return children[0]
        return (options, tuple(children))

    block = [0] * len(members)
    count = 1
    while True:
        sig = [(block[i], tree(ti, 0, 0, tables[ti].pieces(s), block))
               for i, (ti, s) in enumerate(members)]
        ids: dict[object, int] = {}
        new = [ids.setdefault(x, len(ids)) for x in sig]
        if len(ids) == count:
            return new
        block, count = new, len(ids)


def _distinguish(tp: CubeTable, p: int, tq: CubeTable, q: int, block_p: Mapping[int, int],
                 block_q: Mapping[int, int]) -> tuple[int, Move] | None:
    """A symbol (cube) and a move of ``p`` that ``q`` cannot match into the same block."""
    joint = [(cp.pos | cq.pos, cp, cq) for cp in tp.pieces(p) for cq in tq.pieces(q)
             if not (cp.pos | cq.pos) & (cp.neg | cq.neg)]
    joint.sort(key=lambda j: (j[0].bit_count(), j[0]))
    for pos, cp, cq in joint:
        theirs = {(m.output, block_q[m.target]) for m in cq.moves}
        for m in cp.moves:
            if (m.output, block_p[m.target]) not in theirs:
                return pos, m
    return None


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
    """The signals on which ``a`` and ``b`` differ. The values of an enumerated output
    may differ (which a machine emits is behaviour, compared reaction by reaction); its
    inputs must be the same, values included."""
    out = []
    def same_port(kind: str, s: str, others: tuple[str, ...]) -> bool:
        return kind == "output" and signal_of(s) in groups(others)

    for kind, xs, ys in (("input", a.inputs, b.inputs), ("output", a.outputs, b.outputs)):
        out += [f"{kind} '{s}' of {a.name} is not an {kind} of {b.name}" for s in xs
                if s not in ys and not same_port(kind, s, ys)]
        out += [f"{kind} '{s}' of {b.name} is not an {kind} of {a.name}" for s in ys
                if s not in xs and not same_port(kind, s, xs)]
    return out


def check_bisimulation(a: Machine, b: Machine) -> BisimulationResult:
    """Whether ``a`` and ``b`` are bisimilar (every initial state of each is bisimilar to
    an initial state of the other).

    Both machines are explored through the engine (:class:`.refinement.CubeTable`), so
    machines with variables (and systems flattened to machines) are compared on their
    reachable (state, valuation) pairs; a pure machine's classes list every state.
    """
    mismatches = _type_mismatches(a, b)
    if mismatches:
        return BisimulationResult("fails", f"{a.name} and {b.name} are not bisimilar: "
                                  "their signals differ: " + "; ".join(mismatches))
    signals = a.inputs
    ta, tb = CubeTable(a, signals), CubeTable(b, signals)
    codes = [list(range(t.size)) if not m.variables else t.reachable()
             for m, t in ((a, ta), (b, tb))]
    members = [(ti, s) for ti, cs in enumerate(codes) for s in cs]
    block = bisimulation_blocks([ta, tb], members)
    block_a = {s: block[i] for i, (ti, s) in enumerate(members) if ti == 0}
    block_b = {s: block[i] for i, (ti, s) in enumerate(members) if ti == 1}
    classes: dict[int, list[str]] = {}
    for x, (ti, s) in enumerate(members):
        name = f"{a.name}.{ta.name(s)}" if ti == 0 else f"{b.name}.{tb.name(s)}"
        classes.setdefault(block[x], []).append(name)
    shown = tuple(tuple(c) for c in classes.values())
    init_a = [block_a[s] for s in ta.initial]
    init_b = [block_b[s] for s in tb.initial]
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
    # Same behaviors, different branching: an initial state of one with no bisimilar
    # initial state in the other has a reaction that the other's initial state cannot
    # match into a bisimilar state, or the other way round (the partition is a
    # fixpoint, so one step shows it).
    sides = ((a, ta, block_a, b, tb, block_b), (b, tb, block_b, a, ta, block_a))
    for m1, t1, b1, m2, t2, b2 in sides:
        for s1 in t1.initial:
            if b1[s1] in {b2[s] for s in t2.initial}:
                continue
            s2 = t2.initial[0]
            for mm, tm, bm, sm, mo, to, bo, so in ((m1, t1, b1, s1, m2, t2, b2, s2),
                                                    (m2, t2, b2, s2, m1, t1, b1, s1)):
                found = _distinguish(tm, sm, to, so, bm, bo)
                if found is not None:
                    return _evidence(a, b, mm, tm, sm, mo, to, so, found[0], found[1],
                                     shown)
    raise AssertionError("non-bisimilar initial states without a distinguishing move")


def _evidence(a: Machine, b: Machine, mm: Machine, tm: CubeTable, sm: int, mo: Machine,
              to: CubeTable, so: int, pos: int, move: Move,
              shown: tuple[tuple[str, ...], ...]) -> BisimulationResult:
    x = tm.symbol(pos)
    state, vals = tm.show(sm)
    final, final_vals = tm.show(move.target)
    trace = Trace((Step(state, x & set(mm.inputs), move.full_output, vals, move.line),),
                  final, final_vals)
    why = is_trace(mm, trace) or invalid_symbol([x])
    if why is not None:
        raise AssertionError(f"bisimulation evidence does not replay: {why}")
    msg = (f"{a.name} and {b.name} have the same behaviors but are not bisimilar: "
           f"{mm.name} in {tm.name(sm)} can react to {format_symbol(x, mm.inputs)} with "
           f"{format_symbol(move.output, mm.outputs)} into {tm.name(move.target)}, and "
           f"{mo.name} in {to.name(so)} has no matching reaction into a state "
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
    seen = set(t.initial)
    queue = deque(t.initial)
    while queue:
        s = queue.popleft()
        for pc in t.pieces(s):
            for mv in pc.moves:
                if mv.target not in seen:
                    seen.add(mv.target)
                    queue.append(mv.target)
    reach = sorted(seen)
    local = {s: i for i, s in enumerate(reach)}
    block = bisimulation_blocks([t], [(0, s) for s in reach])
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
