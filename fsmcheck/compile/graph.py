"""Graphs of fsmcheck's model: the only module of fsmcheck that imports networkx.

networkx is imported by the functions that use it (its import takes longer than a small
check): loading a spec imports this module, and a file without a system never calls it.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence


def find_cycles(nodes: Sequence[Hashable],
                edges: Iterable[tuple[Hashable, Hashable]]) -> list[list[Hashable]]:
    """One simple cycle through each strongly connected component that has one.

    A node with an edge to itself is a cycle of length one.

    >>> find_cycles("abc", [("a", "b"), ("b", "a"), ("b", "c")])
    [['a', 'b']]
    """
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    out: list[list[Hashable]] = []
    for comp in nx.strongly_connected_components(g):
        if len(comp) == 1:
            (n,) = comp
            if g.has_edge(n, n):
                out.append([n])
            continue
        start = min(comp, key=list(nodes).index)
        cycle = next(nx.simple_cycles(g.subgraph(comp)))
        i = cycle.index(start) if start in cycle else 0
        out.append(cycle[i:] + cycle[:i])
    out.sort(key=lambda c: list(nodes).index(c[0]))
    return out


def topological_order(nodes: Sequence[Hashable],
                      edges: Iterable[tuple[Hashable, Hashable]]) -> list[Hashable]:
    """The nodes in an order where every edge goes forward, ties in the order given.

    Strongly connected components are collapsed (their nodes stay in the given order).

    >>> topological_order("abc", [("c", "a")])
    ['b', 'c', 'a']
    """
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    rank = {n: i for i, n in enumerate(nodes)}
    cond = nx.condensation(g)
    members = cond.graph["mapping"]
    comp_rank = {c: min(rank[n] for n in cond.nodes[c]["members"]) for c in cond.nodes}
    order = nx.lexicographical_topological_sort(cond, key=lambda c: comp_rank[c])
    out: list[Hashable] = []
    for c in order:
        out.extend(sorted(cond.nodes[c]["members"], key=rank.__getitem__))
    assert len(out) == len(members)
    return out

