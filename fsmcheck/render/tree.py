"""Computation trees drawn: an indented text tree, and DOT (laid out by :mod:`.diagram`).

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.analyses.tree import computation_tree
>>> m = load_file("specs/light_order.fsm").machine("LightOrder")
>>> print(tree_text(computation_tree(m, [frozenset({"timeR"})])))
red
├── {timeR} / {sigR} → red
└── {timeR} / {sigG} → green
"""

from __future__ import annotations

from ..analyses.tree import ComputationTree, TreeNode
from .diagram import DotEdge, DotNode, graph_dot, state_lines


def _option(tree: ComputationTree) -> str:
    """The option whose limit cut ``tree``."""
    return {"timeout": "--timeout", "max-memory": "--max-memory"}.get(tree.limit or "",
                                                                     "--max-nodes")


def tree_text(tree: ComputationTree) -> str:
    """The tree as indented text, one line per node, edges ``input / output → state``."""
    lines: list[str] = []
    for root in tree.roots:
        # Iterative depth first (a tree is as deep as its input sequence is long); each
        # entry carries its own line and the prefix that draws the branches below it.
        stack: list[tuple[TreeNode, str, str]] = [(root, "", _node_text(root))]
        while stack:
            node, prefix, text = stack.pop()
            lines.append(text)
            if node.cut:
                lines.append(f"{prefix}└── … (not unfolded: {_option(tree)} reached)")
            last = len(node.children) - 1
            for k in range(last, -1, -1):
                edge = node.children[k]
                branch, indent = ("└── ", "    ") if k == last else ("├── ", "│   ")
                stack.append((edge.node, prefix + indent,
                              f"{prefix}{branch}{tree.edge_label(edge)} → "
                              f"{_node_text(edge.node)}"))
    if tree.truncated:
        lines.append(f"(truncated: {tree.size} nodes; raise {_option(tree)} to unfold more)")
    return "\n".join(lines)


def _node_text(node: TreeNode) -> str:
    text = node.state
    if node.vars:
        text += " [" + ", ".join(f"{k}={str(v).lower()}" for k, v in node.vars) + "]"
    if node.blocked:
        text += f"  (blocked: {node.blocked})"
    return text


def tree_dot(tree: ComputationTree) -> str:
    """The tree as DOT: nodes are states, edges ``input / output`` (Figure 1.8)."""
    nodes: list[DotNode] = []
    edges: list[DotEdge] = []
    ids: dict[int, str] = {}
    if len(tree.roots) > 1:
        # dot lays unconnected trees out in no particular order: an invisible common
        # parent keeps the roots top to bottom in the order of the initial states.
        nodes.append(DotNode("_roots", ("",), (("style", "invis"), ("shape", "point"),
                                               ("width", "0"))))
    for k, root in enumerate(tree.roots):
        # The roots are the initial states: an arrow from a point, as in the diagrams.
        point = f"_init{k}"
        nodes.append(DotNode(point, ("",), (("shape", "point"), ("width", "0.1"))))
        if len(tree.roots) > 1:
            edges.append(DotEdge("_roots", point, (), (("style", "invis"),)))
        edges.append(DotEdge(point, f"n{len(ids)}"))
        for node in root.walk():
            nid = ids[id(node)] = f"n{len(ids)}"
            lines = list(state_lines(node.state))
            if node.vars:
                lines.append(", ".join(f"{k}={str(v).lower()}" for k, v in node.vars))
            attrs: list[tuple[str, str]] = []
            if node.blocked:
                lines.append("blocked")
                attrs += [("style", "dashed"), ("tooltip", node.blocked)]
            nodes.append(DotNode(nid, tuple(lines), tuple(attrs)))
            if node.cut:
                more = f"{nid}_more"
                nodes.append(DotNode(more, ("…",), (("shape", "plaintext"),
                                                    ("tooltip",
                                                     f"not unfolded: {_option(tree)}"))))
                edges.append(DotEdge(nid, more, (), (("style", "dashed"),)))
    for root in tree.roots:
        for node in root.walk():
            for edge in node.children:
                edges.append(DotEdge(ids[id(node)], ids[id(edge.node)],
                                     (tree.edge_label(edge),)))
    steps = len(tree.inputs)
    title = [f"computation tree of {tree.machine}",
             f"{steps} input{'' if steps == 1 else 's'}, {tree.size} nodes"
             + (" (truncated)" if tree.truncated else "")]
    return graph_dot(f"{tree.machine}_tree", nodes, edges, title=title,
                     # ordering=out keeps children in transition order, top to bottom
                     graph_attrs=[("nodesep", "0.15"), ("ranksep", "0.4"),
                                  ("ordering", "out")],
                     node_attrs=[("shape", "ellipse"), ("margin", "0.05,0.02"),
                                 ("fontsize", "12")])
