"""The coarsest bisimulation of machines, by partition refinement.

Two states are bisimilar when every reaction of one (input symbol, output symbol, next
state) is matched by a reaction of the other with the same symbols into a bisimilar
state, both ways. The coarsest such partition is computed with the Paige–Tarjan
algorithm (relational coarsest partition, "process the smaller half", with counters for
the three-way split): O(m log n) for m labelled transitions and n states. The labels
are pairs (region of input symbols, output symbol), where the regions partition the
input symbols so that every guard of the machines is constant on each; when there would
be too many regions, rounds of canonical signatures refine the partition instead.

:mod:`.bisimulation` decides equivalence with it, :mod:`.minimise` builds the quotient.
Both refinements check a :class:`~fsmcheck.engine.limits.Budget` as they go (they
raise :class:`~fsmcheck.engine.limits.LimitReached` when a limit is reached).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from ..engine.limits import Budget, Limits, as_budget
from ..model.signals import Exclusion
from .refinement import CubeTable, Piece

# -- the partition refinement ---------------------------------------------------------------


def coarsest_bisimulation(n: int, edges: Sequence[tuple[int, int, int]],
                          limits: Limits | Budget | None = None) -> list[int]:
    """The block of each state in the coarsest bisimulation of a labelled graph.

    Parameters
    ----------
    n
        The number of states, ``0 .. n-1``.
    edges
        ``(source, label, target)`` triples; labels are integers.
    limits
        When to stop (by default the current limits): :class:`LimitReached`.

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
    budget = as_budget(limits)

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
        budget.require()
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


def _regions(guards: Sequence[Sequence[tuple[int, int]]], cap: int, ex: Exclusion,
             budget: Budget) -> list[tuple[list[tuple[int, int]], set[int]]] | None:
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
        budget.require()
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


def bisimulation_blocks(tables: Sequence[CubeTable], members: Sequence[Member],
                        limits: Limits | Budget | None = None) -> list[int]:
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
    budget = as_budget(limits)
    ex = tables[0].exclusion
    number = {m: i for i, m in enumerate(members)}
    gid_of: dict[tuple[tuple[int, int], ...], int] = {}
    guard_cubes: list[tuple[tuple[int, int], ...]] = []
    entries: list[tuple[int, int, frozenset[str], int, int]] = []  # member, guard, move
    for i, (ti, s) in enumerate(members):
        if i & 255 == 0:
            budget.require()
        for (output, target), cubes in _guards(tables[ti], s).items():
            key = tuple(sorted(cubes))
            gid = gid_of.get(key)
            if gid is None:
                gid = gid_of[key] = len(guard_cubes)
                guard_cubes.append(key)
            entries.append((i, gid, output, target, ti))
    regions = _regions(guard_cubes, MAX_REGIONS, ex, budget)
    if regions is None:
        return _signature_blocks(tables, members, number, budget)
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
    return coarsest_bisimulation(len(members), edges, budget)


def _signature_blocks(tables: Sequence[CubeTable], members: Sequence[Member],
                      number: dict[Member, int], budget: Budget) -> list[int]:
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
        sig = []
        for i, (ti, s) in enumerate(members):
            budget.require()
            sig.append((block[i], tree(ti, 0, 0, tables[ti].pieces(s), block)))
        ids: dict[object, int] = {}
        new = [ids.setdefault(x, len(ids)) for x in sig]
        if len(ids) == count:
            return new
        block, count = new, len(ids)


__all__ = ["MAX_REGIONS", "Member", "bisimulation_blocks", "coarsest_bisimulation"]
