"""Computation trees: every trace of a machine on one input sequence, as a tree.

The seed (Figure 1.8): the root is an initial state; a node at depth ``i`` has one child
per possible update of its state on the ``i``-th input, the edge labelled by that input
and the output of the reaction. Unfolding is breadth first (the search core over the
tree's nodes), so a tree cut by ``max_nodes`` is complete up to some depth and partial at
the next one.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> m = load_file("specs/light_order.fsm").machine("LightOrder")
>>> tree = computation_tree(m, [frozenset({"timeR"}), frozenset({"timeR", "isCar"}),
...                             frozenset()])
>>> tree.size, tree.truncated
(15, False)
>>> [child.node.state for child in tree.roots[0].children]
['red', 'green']
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace
from typing import Any

from ..engine.core import search
from ..engine.limits import Budget, Limits, current_limits
from ..model.machine import Machine, Symbol
from ..model.trace import Valuation, format_symbol
from .simulate import check_symbol, reactions

DEFAULT_MAX_NODES = 10_000


@dataclass(frozen=True, slots=True)
class TreeEdge:
    """A reaction: on ``input`` the parent emitted ``output`` and moved to ``node``."""

    input: Symbol
    output: Symbol
    node: TreeNode
    line: int | None = None  # source line of the transition; None when stuttering


@dataclass(frozen=True, slots=True)
class TreeNode:
    """A state reached after the inputs above it.

    ``blocked`` says why a node before the end of the inputs has no children (no enabled
    transition, or only ones that leave a variable's range). ``cut`` marks a node whose
    children were not unfolded because the node limit was reached.
    """

    state: str
    vars: Valuation = ()
    children: tuple[TreeEdge, ...] = ()
    blocked: str | None = None
    cut: bool = False

    def walk(self) -> Iterator[TreeNode]:
        """This node and every node below it, depth first, in transition order."""
        stack = [self]  # iterative: a tree is as deep as its input sequence is long
        while stack:
            node = stack.pop()
            yield node
            stack.extend(e.node for e in reversed(node.children))

    def to_json(self) -> dict[str, Any]:
        """``{"state": S, "children": [{"input": [...], "output": [...], "node": ...}]}``."""
        made: dict[int, dict[str, Any]] = {}
        for node in reversed(list(self.walk())):  # children before parents
            out: dict[str, Any] = {"state": node.state}
            if node.vars:
                out["vars"] = dict(node.vars)
            out["children"] = [{"input": sorted(e.input), "output": sorted(e.output),
                                "node": made.pop(id(e.node))} for e in node.children]
            if node.blocked is not None:
                out["blocked"] = node.blocked
            if node.cut:
                out["truncated"] = True
            made[id(node)] = out
        return made[id(self)]


@dataclass(frozen=True, slots=True)
class ComputationTree:
    """The computation tree of ``machine`` for ``inputs``: one root per initial state.

    ``input_order`` and ``output_order`` are the machine's declaration orders, kept so
    that labels read as the spec does (``{timeR, isCar}``); ``limit`` says what cut a
    ``truncated`` tree.
    """

    machine: str
    inputs: tuple[Symbol, ...]
    roots: tuple[TreeNode, ...]
    truncated: bool
    input_order: tuple[str, ...] = ()
    output_order: tuple[str, ...] = ()
    limit: str | None = None  # what cut it: "max-nodes", "timeout" or "max-memory"

    @property
    def size(self) -> int:
        """The number of nodes."""
        return sum(1 for r in self.roots for _ in r.walk())

    def edge_label(self, edge: TreeEdge) -> str:
        """``{timeR} / {sigR}``: the input and the output of the reaction."""
        return (f"{format_symbol(edge.input, self.input_order)} / "
                f"{format_symbol(edge.output, self.output_order)}")

    def to_json(self) -> dict[str, Any]:
        """``{"root": NODE}`` (``{"roots": [...]}`` for several initial states), docs/cli.md."""
        out: dict[str, Any] = (
            {"root": self.roots[0].to_json()} if len(self.roots) == 1
            else {"roots": [r.to_json() for r in self.roots]})
        out["truncated"] = self.truncated
        return out


@dataclass(slots=True, eq=False)
class _Draft:
    # Mutable while unfolding breadth first; frozen into TreeNode at the end. Compared
    # by identity: two nodes with the same state are two nodes of the tree.
    state: str
    vars: Valuation
    depth: int
    children: list[tuple[Symbol, Symbol, int | None, _Draft]]
    blocked: str | None = None
    cut: bool = False


class _Unfolding:
    """The tree as the search core (:func:`~fsmcheck.engine.core.search`) explores it,
    breadth first: the successors of a node are its children, one per legal reaction
    of its state to the next input (recorded in the node). Once ``max_nodes`` nodes
    would be exceeded, no node is unfolded any more (each is marked ``cut``)."""

    def __init__(self, machine: Machine, inputs: Sequence[Symbol], max_nodes: int):
        self.machine, self.inputs, self.max_nodes = machine, inputs, max_nodes
        start = tuple((v.name, v.initial) for v in machine.variables)
        self.roots = [_Draft(s, start, 0, []) for s in machine.initial[:max_nodes]]
        self.truncated = len(self.roots) < len(machine.initial)
        self.count = len(self.roots)

    def initial(self) -> list[_Draft]:
        return self.roots

    def successors(self, node: _Draft) -> list[tuple[Symbol, _Draft]]:
        if node.depth == len(self.inputs):
            return []
        if self.truncated:
            node.cut = True
            return []
        x = self.inputs[node.depth]
        legal = []
        reason = None
        for r in reactions(self.machine, node.state, x, node.vars):
            if r.violation:
                reason = r.violation
            else:
                legal.append(r)
        if not legal:
            node.blocked = reason or (f"no transition is enabled in {node.state} on "
                                      f"{format_symbol(x, self.machine.inputs)}")
            return []
        if self.count + len(legal) > self.max_nodes:
            self.truncated = node.cut = True
            return []
        for r in legal:
            child = _Draft(r.target, r.valuation, node.depth + 1, [])
            line = r.transition.line if r.transition is not None else None
            node.children.append((x, r.output, line, child))
        self.count += len(legal)
        return [(x, child) for _x, _y, _line, child in node.children]


def computation_tree(machine: Machine, inputs: Sequence[Symbol],
                     max_nodes: int = DEFAULT_MAX_NODES,
                     limits: Limits | None = None) -> ComputationTree:
    """Unfold every trace of ``machine`` on ``inputs``, at most ``max_nodes`` nodes.

    A node is either unfolded completely (all its children) or marked ``cut``; once the
    limit is reached no further node is unfolded and ``truncated`` is set. The time and
    memory limits of ``limits`` (the current ones by default) cut the tree the same way:
    the nodes not unfolded when one is reached are marked ``cut``.

    Raises
    ------
    ValueError
        When ``max_nodes`` is smaller than 1.
    FsmUsageError
        When an input names a signal that is not an input of ``machine``.
    """
    if max_nodes < 1:
        raise ValueError(f"max_nodes must be at least 1, got {max_nodes}")
    for x in inputs:
        check_symbol(machine, x)
    unfolding = _Unfolding(machine, inputs, max_nodes)
    # max_nodes is the tree's own bound (whole nodes only); the walk stores no more.
    budget = Budget(replace(limits or current_limits(), max_states=None))
    walk = search(unfolding, budget)
    limit = "max-nodes" if unfolding.truncated else None
    for node in walk.states[walk.expanded:]:  # a limit ended the walk: not unfolded
        if node.depth < len(inputs):
            node.cut = True
            limit = walk.limit
    return ComputationTree(machine.name, tuple(inputs),
                           tuple(_freeze(r) for r in unfolding.roots), limit is not None,
                           machine.inputs, machine.outputs, limit)


def _freeze(draft: _Draft) -> TreeNode:
    # Iterative post-order: trees may be deeper than Python's recursion limit.
    done: dict[int, TreeNode] = {}
    stack: list[tuple[_Draft, bool]] = [(draft, False)]
    while stack:
        d, expanded = stack.pop()
        if not expanded:
            stack.append((d, True))
            stack.extend((c, False) for _x, _y, _line, c in d.children)
            continue
        done[id(d)] = TreeNode(
            d.state, d.vars,
            tuple(TreeEdge(x, y, done[id(c)], line) for x, y, line, c in d.children),
            d.blocked, d.cut)
    return done[id(draft)]
