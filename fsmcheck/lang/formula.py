"""Temporal formulas as trees: the syntax of LTL and CTL, a parser and a printer.

One tree serves both logics: LTL uses the operators ``X G F U R W`` directly; CTL puts
each of ``X G F U W`` under a path quantifier (:class:`Quantified`: ``AG f`` is
``Quantified("A", Always(f))``, ``E[f U g]`` is ``Quantified("E", Until(f, g))``,
``A[f W g]`` is ``Quantified("A", WeakUntil(f, g))``).
Atoms are guard expressions (:mod:`fsmcheck.model.expr`): signals, states,
``Member.state``, variable comparisons. The parser leaves their meaning to a resolver,
so that a spec resolves names against its machine (:mod:`fsmcheck.lang.lower`) and the
API can use :func:`plain_atom`.

Precedence, loosest first: ``<->``, ``->`` (right), ``||``, ``&&``, ``U R W`` (right),
the unary operators ``! X G F`` (and ``AX EX AG EG AF EF``), then comparisons and
arithmetic inside atoms. ``!count == 3`` is therefore ``!(count == 3)``. The single
letters ``X G F U R W`` (and, in CTL, ``A E AX EX AG EG AF EF``) are operators inside a
formula, not names.

Examples
--------
>>> f = parse("G (sigY -> X (sigY || sigR))")
>>> to_string(f)
'G (sigY -> X (sigY || sigR))'
>>> to_string(parse("AG EF red", logic="ctl"))
'AG EF red'
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Literal

from ..errors import MAX_NESTING, Diagnostic, FsmSyntaxError, Source, Span
from ..model import expr as E
from .ast import Node
from .parser import checked_unquote

Logic = Literal["ltl", "ctl"]


@dataclass(frozen=True, slots=True)
class Atom:
    """A guard expression read at the current position (reaction)."""

    expr: E.Expr


@dataclass(frozen=True, slots=True)
class Not:
    arg: Formula


@dataclass(frozen=True, slots=True)
class And:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Or:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Implies:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Iff:
    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Next:
    """``X f``: ``f`` at the next position."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class Always:
    """``G f``."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class Eventually:
    """``F f``."""

    arg: Formula


@dataclass(frozen=True, slots=True)
class Until:
    """``f U g``: ``g`` eventually, and ``f`` at every position before."""

    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Release:
    """``f R g``: ``g`` up to and including the first position where ``f`` holds."""

    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class WeakUntil:
    """``f W g``: ``f U g``, or ``G f``."""

    left: Formula
    right: Formula


@dataclass(frozen=True, slots=True)
class Quantified:
    """A CTL path quantifier (``A`` all paths, ``E`` some path) over ``X G F``, ``U`` or
    ``W``."""

    path: Literal["A", "E"]
    arg: Next | Always | Eventually | Until | WeakUntil


Formula = (Atom | Not | And | Or | Implies | Iff | Next | Always | Eventually | Until
           | Release | WeakUntil | Quantified)

TRUE = Atom(E.TRUE)
FALSE = Atom(E.FALSE)

_UNARY_LTL = ("X", "G", "F")
_BINARY_LTL = ("U", "R", "W")
_UNARY_CTL = ("AX", "EX", "AG", "EG", "AF", "EF")


def _temporal(op: str, arg: Formula) -> Next | Always | Eventually:
    if op == "X":
        return Next(arg)
    return Always(arg) if op == "G" else Eventually(arg)

_OPERATOR_WORDS = {*_UNARY_LTL, *_BINARY_LTL, *_UNARY_CTL, "A", "E"}



def walk(f: Formula) -> Iterator[Formula]:
    """``f`` and its subformulas, parents first."""
    yield f
    for child in children(f):
        yield from walk(child)


def children(f: Formula) -> tuple[Formula, ...]:
    if isinstance(f, Atom):
        return ()
    if isinstance(f, (Not, Next, Always, Eventually, Quantified)):
        return (f.arg,)
    return (f.left, f.right)


def atoms(f: Formula) -> list[E.Expr]:
    """The atoms' expressions, each once, in order of appearance."""
    return list(dict.fromkeys(g.expr for g in walk(f) if isinstance(g, Atom)))


# -- printing --------------------------------------------------------------------------

_P_IFF, _P_IMP, _P_OR, _P_AND, _P_BIN, _P_UNARY, _P_ATOM = range(7)


def to_string(f: Formula) -> str:
    """``f`` written out so that :func:`parse` reads it back as ``f``.

    >>> to_string(Until(Atom(E.Signal("a")), Or(Atom(E.Signal("b")), Atom(E.Signal("c")))))
    'a U (b || c)'
    """
    return _show(f)[0]


def _wrap(f: Formula, need: int) -> str:
    text, prec = _show(f)
    return text if prec >= need else f"({text})"


def _show(f: Formula) -> tuple[str, int]:
    if isinstance(f, Atom):
        text = E.to_text(f.expr)
        atomic = isinstance(f.expr, (E.Const, E.Signal, E.Var, E.InState, E.Compare))
        return (text, _P_ATOM) if atomic else (f"({text})", _P_ATOM)
    if isinstance(f, Not):
        return "!" + _wrap(f.arg, _P_UNARY), _P_UNARY
    if isinstance(f, (Next, Always, Eventually)):
        op = {Next: "X", Always: "G", Eventually: "F"}[type(f)]
        return f"{op} {_wrap(f.arg, _P_UNARY)}", _P_UNARY
    if isinstance(f, Quantified):
        inner = f.arg
        if isinstance(inner, (Until, WeakUntil)):
            op = "U" if isinstance(inner, Until) else "W"
            return f"{f.path}[{to_string(inner.left)} {op} {to_string(inner.right)}]", _P_ATOM
        op = {Next: "X", Always: "G", Eventually: "F"}[type(inner)]
        return f"{f.path}{op} {_wrap(inner.arg, _P_UNARY)}", _P_UNARY
    if isinstance(f, (Until, Release, WeakUntil)):
        op = {Until: "U", Release: "R", WeakUntil: "W"}[type(f)]
        return f"{_wrap(f.left, _P_BIN + 1)} {op} {_wrap(f.right, _P_BIN)}", _P_BIN
    if isinstance(f, And):  # left-associative chains print without parentheses
        return f"{_wrap(f.left, _P_AND)} && {_wrap(f.right, _P_AND + 1)}", _P_AND
    if isinstance(f, Or):
        return f"{_wrap(f.left, _P_OR)} || {_wrap(f.right, _P_OR + 1)}", _P_OR
    if isinstance(f, Implies):
        return f"{_wrap(f.left, _P_IMP + 1)} -> {_wrap(f.right, _P_IMP)}", _P_IMP
    if isinstance(f, Iff):
        return f"{_wrap(f.left, _P_IFF)} <-> {_wrap(f.right, _P_IFF + 1)}", _P_IFF
    raise TypeError(f"not a formula: {f!r}")


# -- parsing ---------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # "name", "int", "str", "op", "end"
    text: str
    start: int


_OPS = ("<->", "->", "&&", "||", "==", "!=", "<=", ">=", "<", ">", "!", "+", "-", "*",
        "(", ")", "[", "]", "∧", "∨", "¬")
_OP_ALIASES = {"∧": "&&", "∨": "||", "¬": "!"}
_CMP = {"==", "!=", "<", "<=", ">", ">="}

# The binary operators by how tightly they bind; unary ! X G F (and AX ... EF) bind
# between the temporal binary operators and the comparisons, a sign tightest of all.
_LOOSEST, _TEMPORAL, _COMPARISON, _TIGHTEST = 1, 5, 6, 9
_BINDING = {"<->": 1, "->": 2, "||": 3, "&&": 4, **dict.fromkeys(_CMP, _COMPARISON),
            "+": 7, "-": 7, "*": 8}
_RIGHT = {"->", "U", "R", "W"}  # right-associative: a -> b -> c is a -> (b -> c)
_LOGICAL: dict[str, Callable[[Formula, Formula], Formula]] = {
    "<->": Iff, "->": Implies, "||": Or, "&&": And, "U": Until, "R": Release, "W": WeakUntil}

# A parsed piece (a formula, or an atom's expression not yet resolved) and its nesting.
_Parsed = tuple["Formula | Node", int]


def plain_atom(node: Node) -> E.Expr:
    """An atom without a machine to resolve it against: a name is a signal,
    ``Member.state`` a state of a member, names inside comparisons variables."""
    def num(n: Node) -> E.Expr:
        if n.kind == "name":
            return E.Var(".".join(n.value))  # type: ignore[arg-type]
        if n.kind == "int":
            return E.IntLit(int(n.value))  # type: ignore[call-overload]
        if n.kind == "neg":
            inner = num(n.children[0])
            return E.IntLit(-inner.value) if isinstance(inner, E.IntLit) else E.Neg(inner)
        if n.kind == "arith":
            return E.Arith(n.value, num(n.children[0]), num(n.children[1]))  # type: ignore[arg-type]
        raise ValueError(f"not a number: {n.kind}")

    if node.kind == "bool":
        return E.Const(bool(node.value))
    if node.kind == "name":
        parts: tuple[str, ...] = node.value  # type: ignore[assignment]
        if len(parts) == 1:
            return E.Signal(parts[0])
        return E.InState(parts[-1], ".".join(parts[:-1]))
    if node.kind == "cmp":
        return E.Compare(node.value, num(node.children[0]), num(node.children[1]))  # type: ignore[arg-type]
    raise ValueError(f"not a condition: {node.kind}")


def states_named(states: Iterable[str]) -> Callable[[Node], E.Expr]:
    """A resolver for :func:`parse`: these names are states, other names signals.

    >>> parse("F green", atom=states_named(["green"]))
    Eventually(arg=Atom(expr=InState(state='green', member=None)))
    """
    known = frozenset(states)

    def atom(node: Node) -> E.Expr:
        parts = node.value
        if node.kind == "name" and isinstance(parts, tuple) and len(parts) == 1 \
                and parts[0] in known:
            return E.InState(str(parts[0]))
        return plain_atom(node)

    return atom


def parse(text: str, logic: Logic = "ltl", span: Span | None = None,
          atom: Callable[[Node], E.Expr] = plain_atom) -> Formula:
    """The formula written in ``text``.

    Parameters
    ----------
    text
        The formula.
    logic
        ``ltl`` (unquantified ``X G F U R W``) or ``ctl`` (every temporal operator
        under ``A`` or ``E``).
    span
        Where ``text`` is in a file, so that errors point into it (None: the text alone).
    atom
        Resolves an atom as written (a name, ``true``/``false`` or a comparison) to an
        expression.

    Raises
    ------
    FsmSyntaxError
        With the position of the offending token.

    Examples
    --------
    >>> parse("p U q") == Until(Atom(E.Signal("p")), Atom(E.Signal("q")))
    True
    >>> try:
    ...     parse("G (")
    ... except FsmSyntaxError as err:
    ...     print(err.render())
    <formula>:1:4: error: expected a formula, found the end of the formula
        G (
           ^
    """
    return _Parser(text, logic, span, atom).parse()


class _Parser:
    def __init__(self, text: str, logic: Logic, span: Span | None,
                 atom: Callable[[Node], E.Expr]):
        self.text, self.logic, self.atom = text, logic, atom
        if span is None:
            span = Span(Source("<formula>", text), 1, 1, 1, 1 + len(text))
        self.base = span
        self.tokens = list(self._tokens())
        self.i = 0
        self.until_left = 0
        self._depth = 0  # calls of _expr open (and signs read) at the current token

    # -- tokens ------------------------------------------------------------------------

    def _tokens(self) -> Iterator[_Token]:
        t, i, n = self.text, 0, len(self.text)
        while i < n:
            c = t[i]
            if c in " \t\f\n" or (c.isspace() and c.isprintable()):
                i += 1
                continue
            if c.isalpha() or c == "_":
                j = i
                while j < n and (t[j].isalnum() or t[j] == "_" or
                                 (t[j] == "." and j + 1 < n and
                                  (t[j + 1].isalpha() or t[j + 1] == "_"))):
                    j += 1
                yield _Token("name", t[i:j], i)
                i = j
                continue
            if c.isdigit():
                j = i
                while j < n and t[j].isdigit():
                    j += 1
                yield _Token("int", t[i:j], i)
                i = j
                continue
            if c == '"':  # a value of an enumerated signal: x == "SYN(V,V,0)"
                j = i + 1
                while j < n and t[j] != '"':
                    j += 2 if t[j] == "\\" else 1
                if j >= n:
                    self._fail("a quoted value is not closed", i, n - i,
                               "end it with '\"'")
                yield _Token("str", t[i:j + 1], i)
                i = j + 1
                continue
            for op in _OPS:
                if t.startswith(op, i):
                    yield _Token("op", _OP_ALIASES.get(op, op), i)
                    i += len(op)
                    break
            else:
                shown = repr(c) if c.isprintable() else f"U+{ord(c):04X}"
                self._fail(f"unexpected character {shown} in a formula", i, 1)
        yield _Token("end", "", n)

    def _span(self, start: int, length: int) -> Span:
        b = self.base
        col = b.column + start
        return Span(b.source, b.line, col, b.line, col + max(1, length))

    def _fail(self, message: str, start: int, length: int, hint: str | None = None) -> None:
        raise FsmSyntaxError(Diagnostic(message, self._span(start, length), hint))

    def _error_here(self, expected: str) -> None:
        tok = self.tokens[self.i]
        found = "the end of the formula" if tok.kind == "end" else f"'{tok.text}'"
        self._fail(f"expected {expected}, found {found}", tok.start, len(tok.text))

    @property
    def tok(self) -> _Token:
        return self.tokens[self.i]

    def _is(self, *texts: str) -> bool:
        tok = self.tok
        return tok.kind in ("op", "name") and tok.text in texts

    def _take(self) -> _Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def _expect(self, text: str) -> _Token:
        if not self._is(text):
            self._error_here(f"'{text}'")
        return self._take()

    # -- grammar -----------------------------------------------------------------------
    #
    # Precedence climbing: one function per level of nesting (_expr), not one per
    # precedence level, so that a parenthesis or a unary operator costs two Python frames
    # and MAX_NESTING levels stay far from the interpreter's recursion limit. Each parse
    # function returns the value and its nesting (operators and parentheses around the
    # innermost operand); deeper than MAX_NESTING is an error where the limit is crossed,
    # whether the depth comes from parentheses or from a long chain such as a && b && ...

    def parse(self) -> Formula:
        if self.tok.kind == "end":
            self._error_here("a formula")
        f = self._formula(self._expr(_LOOSEST)[0])
        if self.tok.kind != "end":
            self._error_here("an operator or the end of the formula")
        return f

    def _formula(self, v: Formula | Node) -> Formula:
        """A parsed piece where a condition is needed."""
        if not isinstance(v, Node):
            return v
        if v.kind in ("int", "arith", "neg"):
            start = v.span.column - self.base.column
            self._fail("expected a condition, found a number", start,
                       v.span.end_column - v.span.column, "compare it, for example 'count == 3'")
        return Atom(self.atom(v))

    def _number(self, v: Formula | Node, start: int) -> Node:
        if isinstance(v, Node) and v.kind not in ("bool", "cmp"):
            return v
        self._fail("expected a number, found a condition", start,
                   max(1, self.tokens[self.i - 1].start + len(self.tokens[self.i - 1].text)
                       - start))
        raise AssertionError  # pragma: no cover

    def _nested(self, depth: int, at: _Token) -> int:
        if depth > MAX_NESTING:
            self._fail(f"nested too deeply (limit {MAX_NESTING})", at.start, len(at.text) or 1)
        return depth

    def _binary(self) -> tuple[str, int] | None:
        """The binary operator at the current token and its precedence, if it is one."""
        tok = self.tok
        if tok.kind == "op" and tok.text in _BINDING:
            return tok.text, _BINDING[tok.text]
        if tok.kind == "name" and tok.text in _BINARY_LTL:
            if self.logic == "ctl" and tok.text in ("U", "W") and self.until_left:
                return None  # the U of an enclosing A[f U g] (or W of A[f W g])
            return tok.text, _TEMPORAL
        return None

    def _expr(self, least: int) -> _Parsed:
        """Operands joined by binary operators that bind at least as tightly as ``least``.

        Every operand below the top (of a binary or unary operator, in parentheses) is
        read by a call of its own: the calls open are the nesting at the current token.
        """
        self._depth += 1
        try:
            if self._depth > MAX_NESTING + 1:  # at the operator or '(' that opened it
                self._nested(self._depth - 1, self.tokens[self.i - 1])
            return self._operands(least)
        finally:
            self._depth -= 1

    def _operands(self, least: int) -> _Parsed:
        start = self.tok.start
        left, depth, arithmetic = self._prefix(least)
        compared = False
        while (found := self._binary()) is not None:
            op, prec = found
            if prec < least:
                break
            if prec >= _COMPARISON and (not arithmetic or compared):
                break  # comparisons and arithmetic read atoms, and do not chain
            tok = self._take()
            if prec == _TEMPORAL and self.logic == "ctl":
                bare = "W" if op == "W" else "U"
                self._fail(f"'{op}' needs a path quantifier in CTL", tok.start, 1,
                           f"write A[f {bare} g] or E[f {bare} g]")
            if prec < _COMPARISON:
                arithmetic = False
                a = self._formula(left)
                tighter = prec if op in _RIGHT else prec + 1
                b_value, b_depth = self._expr(tighter)
                b = self._formula(b_value)
                left = _LOGICAL[op](a, b)
            elif prec == _COMPARISON:
                compared = True
                right_start = self.tok.start
                b_value, b_depth = self._expr(prec + 1)
                end = self.tokens[self.i - 1]
                span = self._span(start, end.start + len(end.text) - start)
                if not (isinstance(left, Node) and isinstance(b_value, Node)):
                    bad_start = start if not isinstance(left, Node) else right_start
                    self._fail("a comparison reads numbers or conditions without temporal "
                               "operators", bad_start, 1)
                    raise AssertionError  # pragma: no cover
                left = Node("cmp", span, op, (left, b_value))
            else:
                lhs = self._number(left, start)
                rstart = self.tok.start
                b_value, b_depth = self._expr(prec + 1)
                rhs = self._number(b_value, rstart)
                end = self.tokens[self.i - 1]
                left = Node("arith", self._span(start, end.start + len(end.text) - start), op,
                            (lhs, rhs))
            depth = self._nested(1 + max(depth, b_depth), tok)
        return left, depth

    def _prefix(self, least: int) -> tuple[Formula | Node, int, bool]:
        """A unary operator and its operand, a parenthesis, or an atom, its nesting, and
        whether comparisons and arithmetic may follow: after an atom or a parenthesis
        (``(f) == 3`` is a comparison, of a formula: an error), not after a unary
        operator (``!f == 3`` is ``!(f == 3)``, the operand took the comparison)."""
        tok = self.tok
        logical = least <= _COMPARISON  # not inside a comparison or arithmetic
        if logical and self._is("!"):
            self._take()
            arg, depth = self._operand(tok)
            return Not(self._formula(arg)), depth, False
        if logical and tok.kind == "name" and tok.text in _UNARY_LTL:
            if self.logic == "ctl":
                self._fail(f"'{tok.text}' needs a path quantifier in CTL", tok.start,
                           len(tok.text), f"write A{tok.text} or E{tok.text}")
            self._take()
            arg, depth = self._operand(tok)
            return _temporal(tok.text, self._formula(arg)), depth, False
        if logical and tok.kind == "name" and (tok.text in _UNARY_CTL or tok.text in ("A", "E")):
            if self.logic == "ltl":
                self._fail(f"'{tok.text}' is a CTL operator; an LTL formula is about every "
                           "run", tok.start, len(tok.text), "use 'check ctl' for CTL")
            self._take()
            if tok.text in ("A", "E"):
                return (*self._until(tok), False)
            arg, depth = self._operand(tok)
            inner = _temporal(tok.text[1], self._formula(arg))
            return Quantified("A" if tok.text[0] == "A" else "E", inner), depth, False
        if self._is("-"):
            start = self._take().start
            self._depth += 1  # -(-(-1)): a level for each sign
            try:
                self._nested(self._depth - 1, tok)
                arg_start = self.tok.start
                arg, depth, _ = self._prefix(_TIGHTEST)
            finally:
                self._depth -= 1
            number = self._number(arg, arg_start)
            end = self.tokens[self.i - 1]
            return Node("neg", self._span(start, end.start + len(end.text) - start), None,
                        (number,)), self._nested(depth + 1, tok), True
        return (*self._primary(), True)

    def _operand(self, op: _Token) -> _Parsed:
        """The operand of a unary temporal or logical operator: one level deeper."""
        arg, depth = self._expr(_COMPARISON)
        return arg, self._nested(depth + 1, op)

    def _until(self, quantifier: _Token) -> _Parsed:
        """``A[f U g]``, ``E[f U g]``, ``A[f W g]`` or ``E[f W g]``, the quantifier taken."""
        path: Literal["A", "E"] = "A" if quantifier.text == "A" else "E"
        self._expect("[")
        self.until_left += 1  # inside A[f U g] the U (or W) belongs to the quantifier
        try:
            left_value, left_depth = self._expr(_LOOSEST)
        finally:
            self.until_left -= 1
        left = self._formula(left_value)
        if not (self.tok.kind == "name" and self.tok.text in ("U", "W")):
            self._error_here("'U' or 'W'")
        weak = self._take().text == "W"
        right_value, right_depth = self._expr(_LOOSEST)
        right = self._formula(right_value)
        self._expect("]")
        depth = self._nested(1 + max(left_depth, right_depth), quantifier)
        return Quantified(path, WeakUntil(left, right) if weak else Until(left, right)), depth

    def _primary(self) -> _Parsed:
        tok = self.tok
        if self._is("("):
            self._take()
            inner, depth = self._expr(_LOOSEST)
            self._expect(")")
            return inner, self._nested(depth + 1, tok)
        if tok.kind == "int":
            self._take()
            return Node("int", self._span(tok.start, len(tok.text)), int(tok.text)), 0
        if tok.kind == "str":
            self._take()
            text = checked_unquote(tok.text, self.base.source, self.base.line,
                                   self.base.column + tok.start)
            return Node("str", self._span(tok.start, len(tok.text)), text), 0
        if tok.kind == "name":
            if tok.text in ("true", "false"):
                self._take()
                return Node("bool", self._span(tok.start, len(tok.text)),
                            tok.text == "true"), 0
            if tok.text in _OPERATOR_WORDS:
                self._error_here("a formula")
            self._take()
            return Node("name", self._span(tok.start, len(tok.text)),
                        tuple(tok.text.split("."))), 0
        self._error_here("a formula")
        raise AssertionError  # pragma: no cover


def parse_formula(text: str, logic: str, span: Span | None,
                  atom: Callable[[Node], E.Expr],
                  report: Callable[[str, Span | None, str | None], None]) -> Formula | None:
    """:func:`parse` for a spec's ``check ltl``/``check ctl`` line: a syntax error goes to
    ``report`` (message, span, hint) with the others of the file, and gives None."""
    try:
        return parse(text, "ctl" if logic == "ctl" else "ltl", span, atom)
    except FsmSyntaxError as err:
        for d in err.diagnostics:
            report(d.message, d.span, d.hint)
        return None
