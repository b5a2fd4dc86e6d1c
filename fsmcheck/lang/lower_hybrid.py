"""A ``hybrid`` block's syntax tree to a :class:`~fsmcheck.model.hybrid.HybridAutomaton`.

Parameters are substituted as they are read (a parameter may use the ones declared
before it), so the model holds only affine forms over the continuous variables with
exact rational coefficients. Every mistake is collected with its position: an unknown
name (with "did you mean"), a product of two variables (flows and resets must be linear),
a signal where a number is needed, a reset of something that is not a variable, ...
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction

from ..errors import Diagnostic, ModelError, Span, did_you_mean
from ..model import hybrid as H
from .ast import HybridAst, HybridCheckAst, JumpAst, ModeAst, Name, Node
from .lower import CheckSpec

# How many jumps `check always/never ...` explores when the line says no `up to K jumps`.
DEFAULT_JUMPS = 10


@dataclass(frozen=True, slots=True)
class HybridCheckSpec(CheckSpec):
    """A check line of a hybrid automaton: ``zeno``, or a bounded invariant
    (``jumps_always``/``jumps_never``) with its condition and its bound of jumps."""

    condition: H.Condition | None = None
    jumps: int = DEFAULT_JUMPS


@dataclass(frozen=True, slots=True)
class _Scope:
    automaton: str
    params: Mapping[str, Fraction]
    variables: tuple[str, ...]  # empty where only constants may appear
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    modes: tuple[str, ...] = ()
    declared: tuple[str, ...] = ()  # every continuous variable, for the hints


class _Lowering:
    def __init__(self, errors: list[Diagnostic]) -> None:
        self.errors = errors

    def add(self, message: str, span: Span, hint: str | None = None) -> None:
        self.errors.append(Diagnostic(message, span, hint))

    def number(self, node: Node, scope: _Scope) -> H.Affine:
        """``node`` as an affine form (a constant where ``scope`` has no variables)."""
        kind = node.kind
        if kind == "real":
            assert isinstance(node.value, Fraction)
            return H.Affine.constant(node.value)
        if kind == "name":
            return self.name(node, scope)
        if kind == "neg":
            return self.number(node.children[0], scope).scale(Fraction(-1))
        if kind == "arith":
            left = self.number(node.children[0], scope)
            right = self.number(node.children[1], scope)
            if node.value == "+":
                return left.plus(right)
            if node.value == "-":
                return left.minus(right)
            if not left.is_constant and not right.is_constant:
                self.add("a product of two variables: flows, resets and conditions must be "
                         "linear in the continuous variables", node.span,
                         "multiply a variable by a number or a parameter only")
                return H.Affine()
            return right.scale(left.const) if left.is_constant else left.scale(right.const)
        self.add("expected a number, found a condition", node.span)
        return H.Affine()

    def name(self, node: Node, scope: _Scope) -> H.Affine:
        name = str(node.value[0])  # type: ignore[index]
        if name in scope.params:
            return H.Affine.constant(scope.params[name])
        if name in scope.variables:
            return H.Affine.variable(name)
        if name in scope.inputs or name in scope.outputs:
            self.add(f"'{name}' is a signal, not a number", node.span)
            return H.Affine()
        pool = [*scope.params, *scope.variables]
        if not scope.variables:
            hint = (f"'{name}' is a continuous variable; only numbers and parameters may be "
                    "used here" if name in scope.declared else
                    did_you_mean(name, pool) or "declare it with 'param NAME = VALUE'")
        else:
            hint = did_you_mean(name, pool) or "declare it with 'param' or 'cont'"
        self.add(f"unknown name '{name}' in {scope.automaton}", node.span, hint)
        return H.Affine()

    def condition(self, node: Node, scope: _Scope, signals: bool) -> H.Condition:
        """``node`` as a condition; input signals are read only where ``signals``."""
        kind = node.kind
        if kind == "bool":
            return H.Truth(bool(node.value))
        if kind == "not":
            return H.Not(self.condition(node.children[0], scope, signals))
        if kind in ("and", "or"):
            args = tuple(self.condition(c, scope, signals) for c in node.children)
            return H.AllOf(args) if kind == "and" else H.AnyOf(args)
        if kind == "cmp":
            left = self.number(node.children[0], scope)
            right = self.number(node.children[1], scope)
            return H.Compare(left.minus(right), node.value)  # type: ignore[arg-type]
        if kind == "name":
            name = str(node.value[0])  # type: ignore[index]
            if name in scope.inputs and signals:
                return H.Present(name)
            if name in scope.inputs:
                self.add(f"'{name}' is an input signal; only a transition's guard reads "
                         "input signals", node.span)
            elif name in scope.outputs:
                self.add(f"'{name}' is an output of {scope.automaton}; a guard reads inputs "
                         "only", node.span)
            elif name in scope.variables or name in scope.params:
                self.add(f"'{name}' is a number; expected a condition", node.span,
                         f"compare it, for example '{name} <= 0'")
            else:
                self.add(f"unknown name '{name}' in {scope.automaton}", node.span,
                         did_you_mean(name, [*scope.inputs, *scope.variables, *scope.params]))
            return H.Truth(False)
        self.add("expected a condition, found a number", node.span,
                 "compare it, for example 'x1 <= r1'")
        return H.Truth(False)

    def constant(self, node: Node, scope: _Scope) -> Fraction:
        return self.number(node, scope).const


def _unique(names: Iterable[Name], what: str, low: _Lowering) -> None:
    seen: dict[str, Name] = {}
    for n in names:
        if n.text in seen:
            low.add(f"{what} '{n.text}' is declared twice", n.span,
                    f"first declared at line {seen[n.text].span.line}")
        seen.setdefault(n.text, n)


def lower_hybrid(ast: HybridAst, errors: list[Diagnostic]
                 ) -> tuple[H.HybridAutomaton | None, list[CheckSpec]]:
    """The automaton of ``ast`` and its check lines; ``None`` if ``errors`` grew."""
    low = _Lowering(errors)
    before = len(errors)
    name = ast.name.text
    var_names = tuple(n.text for n, _ in ast.variables)
    # Constants: parameters in order; a variable's name there is said to be one.
    params: dict[str, Fraction] = {}
    for pname, expr in ast.params:
        consts = _Scope(name, dict(params), (), declared=var_names)
        value = low.constant(expr, consts)
        if pname.text in params:
            low.add(f"parameter '{pname.text}' is declared twice", pname.span)
        params[pname.text] = value
    consts = _Scope(name, params, (), declared=var_names)
    _unique([*(n for n, _ in ast.params), *(n for n, _ in ast.variables)], "name", low)
    initial_values = tuple(low.constant(e, consts) for _, e in ast.variables)

    inputs = [n for d in ast.decls if d.kind == "input" for n in d.names]
    outputs = [n for d in ast.decls if d.kind == "output" for n in d.names]
    for d in ast.decls:
        if d.kind in ("input", "output") and any(v is not None for v in d.values):
            low.add("a hybrid automaton's signals are pure (present or absent)", d.span)
    _unique([*inputs, *outputs], "signal", low)
    _unique([m.name for m in ast.modes], "mode", low)
    mode_names = tuple(dict.fromkeys(m.name.text for m in ast.modes))
    scope = _Scope(name, params, var_names, tuple(n.text for n in inputs),
                   tuple(n.text for n in outputs), mode_names, var_names)

    modes = [_mode(low, m, scope) for m in ast.modes]
    initial = [n for d in ast.decls if d.kind == "initial" for n in d.names]
    initial_mode = _initial(low, ast, initial, mode_names)
    jumps = [_jump(low, j, scope) for j in ast.jumps]

    min_dwell: Fraction | None = None
    for node in ast.regularize:
        eps = low.constant(node, consts)
        if eps <= 0:
            low.add("the regularisation's minimum dwell time must be positive", node.span)
        if min_dwell is not None:
            low.add("'regularize' is declared twice", node.span)
        min_dwell = eps
    checks = [_check(low, c, scope) for c in ast.checks]
    if len(errors) > before or initial_mode is None:
        return None, []
    try:
        automaton = H.HybridAutomaton(
            name, var_names, initial_values, initial_mode, tuple(modes), tuple(jumps),
            scope.inputs, scope.outputs, tuple(params.items()), min_dwell, ast.span.line)
    except ModelError as err:  # pragma: no cover - every cause is reported above
        errors.extend(Diagnostic(d.message, ast.name.span) for d in err.diagnostics)
        return None, []
    return automaton, checks


def _source_text(node: Node) -> str:
    """The expression as written (parameters by name), for diagrams."""
    span = node.span
    return " ".join(span.source.line_text(span.line)[span.column - 1:
                                                      span.end_column - 1].split())


def _mode(low: _Lowering, m: ModeAst, scope: _Scope) -> H.Mode:
    flow: dict[str, H.Affine] = {}
    texts: list[str] = []
    for var, rhs in m.flows:
        rate = low.number(rhs, scope)
        if var.text not in scope.variables:
            low.add(f"'{var.text}' is not a continuous variable of {scope.automaton}",
                    var.span, did_you_mean(var.text, scope.variables) or
                    f"declare it with 'cont {var.text} : real = 0'")
            continue
        if var.text in flow:
            low.add(f"the flow of '{var.text}' in mode {m.name.text} is given twice", var.span)
        flow[var.text] = rate
        texts.append(f"{var.text}' = {_source_text(rhs)}")
    invariants = tuple(low.condition(n, scope, signals=False) for n in m.invariants)
    invariant: H.Condition = (H.TRUE if not invariants else invariants[0]
                              if len(invariants) == 1 else H.AllOf(invariants))
    return H.Mode(m.name.text, tuple((v, flow[v]) for v in scope.variables if v in flow),
                  invariant, tuple(texts), " ∧ ".join(_source_text(n) for n in m.invariants),
                  m.span.line)


def _initial(low: _Lowering, ast: HybridAst, initial: list[Name],
             modes: tuple[str, ...]) -> str | None:
    if not initial:
        low.add(f"hybrid automaton {ast.name.text} has no initial mode", ast.name.span,
                "add a line 'initial MODE'")
        return None
    if len(initial) > 1:
        low.add("a hybrid automaton has one initial mode", initial[1].span)
    first = initial[0]
    if first.text not in modes:
        low.add(f"unknown mode '{first.text}'", first.span,
                did_you_mean(first.text, modes) or "declare it with 'mode NAME { ... }'")
        return None
    return first.text


def _mode_name(low: _Lowering, n: Name, scope: _Scope) -> None:
    if n.text not in scope.modes:
        low.add(f"unknown mode '{n.text}'", n.span,
                did_you_mean(n.text, scope.modes) or "declare it with 'mode NAME { ... }'")


def _jump(low: _Lowering, j: JumpAst, scope: _Scope) -> H.Jump:
    _mode_name(low, j.source, scope)
    _mode_name(low, j.target, scope)
    guard = H.TRUE if j.guard is None else low.condition(j.guard, scope, signals=True)
    for o in j.outputs:
        if o.text not in scope.outputs:
            low.add(f"'{o.text}' is not an output of {scope.automaton}", o.span,
                    did_you_mean(o.text, scope.outputs) or f"declare it with 'output {o.text}'")
    resets: dict[str, H.Affine] = {}
    for var, rhs in j.resets:
        value = low.number(rhs, scope)
        if var.text not in scope.variables:
            low.add(f"'{var.text}' is not a continuous variable of {scope.automaton}",
                    var.span, did_you_mean(var.text, scope.variables))
            continue
        if var.text in resets:
            low.add(f"'{var.text}' is reset twice", var.span)
        resets[var.text] = value
    text = " ".join(j.span.source.line_text(j.span.line).split("#", 1)[0].split())
    return H.Jump(j.source.text, j.target.text, guard, tuple(o.text for o in j.outputs),
                  tuple(resets.items()), j.span.line, text,
                  _source_text(j.guard) if j.guard is not None else "",
                  tuple(f"{v.text} := {_source_text(e)}" for v, e in j.resets))


def _check(low: _Lowering, c: HybridCheckAst, scope: _Scope) -> CheckSpec:
    ast = c.check
    condition: H.Condition | None = None
    kind = ast.kind
    if kind in ("always", "never"):
        assert isinstance(ast.arg, Node)
        condition = low.condition(ast.arg, scope, signals=False)
        kind = "jumps_" + kind
        if c.jumps is not None and c.jumps < 1:
            low.add("the bound must be at least one jump", ast.span)
    return HybridCheckSpec(scope.automaton, kind, ast.negated, None, ast.text, ast.span,
                           condition=condition,
                           jumps=c.jumps if c.jumps is not None else DEFAULT_JUMPS)
