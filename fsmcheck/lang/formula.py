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

from ..errors import Diagnostic, FsmSyntaxError, Source, Span
from ..model import expr as E
from .ast import Node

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

    # -- tokens ------------------------------------------------------------------------

    def _tokens(self) -> Iterator[_Token]:
        t, i, n = self.text, 0, len(self.text)
        while i < n:
            c = t[i]
            if c.isspace():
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
                self._fail(f"unexpected character {c!r} in a formula", i, 1)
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

    def parse(self) -> Formula:
        if self.tok.kind == "end":
            self._error_here("a formula")
        f = self._formula(self._iff())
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

    def _iff(self) -> Formula | Node:
        left = self._imp()
        while self._is("<->"):
            self._take()
            left = Iff(self._formula(left), self._formula(self._imp()))
        return left

    def _imp(self) -> Formula | Node:
        left = self._or()
        if self._is("->"):
            self._take()
            return Implies(self._formula(left), self._formula(self._imp()))
        return left

    def _or(self) -> Formula | Node:
        left = self._and()
        while self._is("||"):
            self._take()
            left = Or(self._formula(left), self._formula(self._and()))
        return left

    def _and(self) -> Formula | Node:
        left = self._binary()
        while self._is("&&"):
            self._take()
            left = And(self._formula(left), self._formula(self._binary()))
        return left

    def _binary(self) -> Formula | Node:
        left = self._unary()
        tok = self.tok
        if tok.kind == "name" and tok.text in _BINARY_LTL:
            if self.logic == "ctl" and tok.text in ("U", "W") and self.until_left:
                return left  # the U of an enclosing A[f U g] (or W of A[f W g])
            if self.logic == "ctl":
                op = "W" if tok.text == "W" else "U"
                self._fail(f"'{tok.text}' needs a path quantifier in CTL", tok.start, 1,
                           f"write A[f {op} g] or E[f {op} g]")
            self._take()
            a, b = self._formula(left), self._formula(self._binary())
            if tok.text == "U":
                return Until(a, b)
            return Release(a, b) if tok.text == "R" else WeakUntil(a, b)
        return left

    def _unary(self) -> Formula | Node:
        tok = self.tok
        if self._is("!"):
            self._take()
            return Not(self._formula(self._unary()))
        if tok.kind == "name" and tok.text in _UNARY_LTL:
            if self.logic == "ctl":
                self._fail(f"'{tok.text}' needs a path quantifier in CTL", tok.start,
                           len(tok.text), f"write A{tok.text} or E{tok.text}")
            self._take()
            return _temporal(tok.text, self._formula(self._unary()))
        if tok.kind == "name" and (tok.text in _UNARY_CTL or tok.text in ("A", "E")):
            if self.logic == "ltl":
                self._fail(f"'{tok.text}' is a CTL operator; an LTL formula is about every "
                           "run", tok.start, len(tok.text), "use 'check ctl' for CTL")
            self._take()
            if tok.text in ("A", "E"):
                path: Literal["A", "E"] = "A" if tok.text == "A" else "E"
                self._expect("[")
                left = self._formula(self._imp_no_until())
                if not (self.tok.kind == "name" and self.tok.text in ("U", "W")):
                    self._error_here("'U' or 'W'")
                weak = self._take().text == "W"
                right = self._formula(self._iff())
                self._expect("]")
                return Quantified(path, WeakUntil(left, right) if weak else Until(left, right))
            inner = _temporal(tok.text[1], self._formula(self._unary()))
            assert not isinstance(inner, Not)
            return Quantified("A" if tok.text[0] == "A" else "E", inner)
        return self._compare()

    def _imp_no_until(self) -> Formula | Node:
        # Inside A[f U g] the U (or W) belongs to the quantifier (CTL forbids a bare one).
        self.until_left += 1
        try:
            return self._iff()
        finally:
            self.until_left -= 1

    def _compare(self) -> Formula | Node:
        start = self.tok.start
        left = self._sum()
        if self.tok.kind == "op" and self.tok.text in _CMP:
            op = self._take().text
            right_start = self.tok.start
            right = self._sum()
            end = self.tokens[self.i - 1]
            span = self._span(start, end.start + len(end.text) - start)
            if isinstance(left, Node) and isinstance(right, Node):
                return Node("cmp", span, op, (left, right))
            bad_start = start if not isinstance(left, Node) else right_start
            self._fail("a comparison reads numbers or conditions without temporal "
                       "operators", bad_start, 1)
        return left

    def _sum(self) -> Formula | Node:
        start = self.tok.start
        left = self._product()
        while self._is("+", "-"):
            op = self._take().text
            lhs = self._number(left, start)
            rstart = self.tok.start
            rhs = self._number(self._product(), rstart)
            end = self.tokens[self.i - 1]
            left = Node("arith", self._span(start, end.start + len(end.text) - start), op,
                        (lhs, rhs))
        return left

    def _product(self) -> Formula | Node:
        start = self.tok.start
        left = self._negative()
        while self._is("*"):
            self._take()
            lhs = self._number(left, start)
            rstart = self.tok.start
            rhs = self._number(self._negative(), rstart)
            end = self.tokens[self.i - 1]
            left = Node("arith", self._span(start, end.start + len(end.text) - start), "*",
                        (lhs, rhs))
        return left

    def _negative(self) -> Formula | Node:
        if self._is("-"):
            start = self._take().start
            inner = self._number(self._negative(), self.tok.start)
            end = self.tokens[self.i - 1]
            return Node("neg", self._span(start, end.start + len(end.text) - start), None,
                        (inner,))
        return self._primary()

    def _primary(self) -> Formula | Node:
        tok = self.tok
        if self._is("("):
            self._take()
            inner = self._iff()
            self._expect(")")
            return inner
        if tok.kind == "int":
            self._take()
            return Node("int", self._span(tok.start, len(tok.text)), int(tok.text))
        if tok.kind == "str":
            from ..lang.parser import unquote

            self._take()
            return Node("str", self._span(tok.start, len(tok.text)), unquote(tok.text))
        if tok.kind == "name":
            if tok.text in ("true", "false"):
                self._take()
                return Node("bool", self._span(tok.start, len(tok.text)), tok.text == "true")
            if tok.text in _OPERATOR_WORDS:
                self._error_here("a formula")
            self._take()
            return Node("name", self._span(tok.start, len(tok.text)),
                        tuple(tok.text.split(".")))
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
