"""The syntax tree of a ``hybrid NAME { ... }`` block (the grammar's hybrid rules).

Numbers become exact rationals here: ``0.75`` is ``Fraction(3, 4)``, never a float.
"""

from __future__ import annotations

from fractions import Fraction
from typing import TYPE_CHECKING, Any

from ..errors import Span
from .ast import CheckAst, Decl, HybridAst, HybridCheckAst, JumpAst, ModeAst, Name, Node
from .lark_import import Token, Tree

if TYPE_CHECKING:
    from .parser import _Builder


def build_hybrid(b: _Builder, tree: Any) -> HybridAst:
    name_tok, *members = tree.children
    decls: list[Decl] = []
    params: list[tuple[Name, Node]] = []
    variables: list[tuple[Name, Node]] = []
    modes: list[ModeAst] = []
    jumps: list[JumpAst] = []
    regularize: list[Node] = []
    checks: list[HybridCheckAst] = []
    for m in members:
        if not isinstance(m, Tree):
            continue
        kind = m.data
        if kind in ("input_decl", "output_decl"):
            sigs = [c for c in m.children if isinstance(c, Tree)]
            names = tuple(b.name(c.children[0]) for c in sigs)
            values = tuple(tuple(b.value(v) for v in c.children[1:]) or None for c in sigs)
            decls.append(Decl(str(kind).removesuffix("_decl"), names, b.span(m), values))
        elif kind == "initial_decl":
            decls.append(Decl("initial", tuple(b.name(t) for t in m.children
                                               if isinstance(t, Token)), b.span(m)))
        elif kind == "param_decl":
            params.extend((b.name(d.children[0]), real_expr(b, d.children[1]))
                          for d in m.children)
        elif kind == "cont_decl":
            variables.append((b.name(m.children[0]), real_expr(b, m.children[1])))
        elif kind == "regularize_decl":
            regularize.append(real_expr(b, m.children[0]))
        elif kind == "mode_decl":
            modes.append(_mode(b, m))
        elif kind == "hybrid_transition":
            jumps.append(_jump(b, m))
        elif kind == "hybrid_check":
            checks.append(_check(b, m))
    return HybridAst(b.name(name_tok), tuple(decls), tuple(params), tuple(variables),
                     tuple(modes), tuple(jumps), tuple(regularize), tuple(checks),
                     b.span(tree))


def _mode(b: _Builder, tree: Any) -> ModeAst:
    name_tok, *members = tree.children
    flows: list[tuple[Name, Node]] = []
    invariants: list[Node] = []
    for m in members:
        if not isinstance(m, Tree):
            continue
        if m.data == "flow_decl":
            for d in m.children:
                var, _prime, rhs = d.children
                flows.append((b.name(var), real_expr(b, rhs)))
        elif m.data == "invariant_decl":
            invariants.append(real_expr(b, m.children[0]))
    return ModeAst(b.name(name_tok), tuple(flows), tuple(invariants), b.span(tree))


def _jump(b: _Builder, tree: Any) -> JumpAst:
    src, dst, *parts = tree.children
    guard: Node | None = None
    outputs: tuple[Name, ...] = ()
    resets: list[tuple[Name, Node]] = []
    for p in parts:
        if p.data == "output_part":
            outputs = tuple(b.name(e.children[0]) for e in p.children)
        elif p.data == "reset_part":
            resets.extend((b.name(r.children[0]), real_expr(b, r.children[1]))
                          for r in p.children)
        else:
            guard = real_expr(b, p)
    return JumpAst(b.name(src), b.name(dst), guard, outputs, tuple(resets), b.span(tree))


def _check(b: _Builder, tree: Any) -> HybridCheckAst:
    children = list(tree.children)
    negated = isinstance(children[0], Token) and children[0].type == "NOT"
    body = children[-1]
    kind = str(body.data).removeprefix("hybrid_check_")
    arg: Node | None = None
    jumps: int | None = None
    for c in body.children:
        if isinstance(c, Tree) and c.data == "jump_bound":
            jumps = int(str(c.children[0]))
        else:
            arg = real_expr(b, c)
    text = " ".join(b.text(tree).split()[1:])
    check = CheckAst(kind, negated, arg, arg.span if arg else None, text, b.span(tree))
    return HybridCheckAst(check, jumps)


def real_expr(b: _Builder, item: Any, depth: int = 1) -> Node:
    """A real-valued expression or a condition, as a :class:`Node` (numbers exact)."""
    span = b.span(item)
    kind = item.data
    ch = item.children
    if kind == "real_name":
        return Node("name", span, (str(ch[0]),))
    if kind == "real_number":
        return Node("real", span, Fraction(str(ch[0])))
    if kind in ("real_true", "real_false"):
        return Node("bool", span, kind == "real_true")
    b.nested(depth, span)
    if kind == "real_not":
        return Node("not", span, None, (real_expr(b, ch[-1], depth + 1),))
    if kind == "real_neg":
        return Node("neg", span, None, (real_expr(b, ch[-1], depth + 1),))
    if kind in ("real_or", "real_and"):
        args = tuple(real_expr(b, c, depth + 1) for c in ch if isinstance(c, Tree))
        return Node("or" if kind == "real_or" else "and", span, None, args)
    if kind == "real_cmp":
        left, op, right = ch
        return Node("cmp", span, str(op), (real_expr(b, left, depth + 1),
                                           real_expr(b, right, depth + 1)))
    if kind in ("real_sum", "real_product"):
        ops = len(ch) // 2
        b.nested(depth + ops - 1, span)
        node = real_expr(b, ch[0], depth + ops)
        for i in range(1, len(ch), 2):
            right = real_expr(b, ch[i + 1], depth + ops - i // 2)
            whole = Span(b.source, node.span.line, node.span.column, right.span.end_line,
                         right.span.end_column)
            node = Node("arith", whole, str(ch[i]), (node, right))
        return node
    raise AssertionError(f"unexpected tree {kind}")  # pragma: no cover
