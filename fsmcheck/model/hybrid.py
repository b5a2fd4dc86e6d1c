"""Hybrid automata: modes whose continuous variables follow flows between discrete jumps.

The model of the seed's Exercise 7 (Figure 1.12, the two water tanks). A state is a
mode and a valuation of the continuous variables. In a mode the variables follow the
mode's flow ``x' = A x + b``; a transition whose guard becomes true is taken at once
(urgent semantics, as HyVisual's modal models), its resets give the variables their new
values, and the outputs it lists are present at that instant. The mode's invariant must
hold while the automaton stays in it.

Numbers are exact rationals (:class:`fractions.Fraction`): parameters are substituted
when the text is lowered, so every flow, guard and reset is an affine form over the
continuous variables with rational coefficients.

Examples
--------
>>> x = Affine.variable("x")
>>> str(x.scale(Fraction(1, 2)).plus(Affine.constant(Fraction(3))))
'0.5*x + 3'
>>> holds(Compare(x.plus(Affine.constant(Fraction(-1))), "<="), {"x": Fraction(1)})
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Literal

from ..errors import Diagnostic, ModelError

CmpOp = Literal["<=", "<", ">=", ">", "==", "!="]


@dataclass(frozen=True, slots=True)
class Affine:
    """``const + Σ coeff·x`` over continuous variables; no zero coefficient is kept."""

    coeffs: tuple[tuple[str, Fraction], ...] = ()
    const: Fraction = Fraction(0)

    @staticmethod
    def constant(value: Fraction) -> Affine:
        return Affine((), Fraction(value))

    @staticmethod
    def variable(name: str) -> Affine:
        return Affine(((name, Fraction(1)),))

    @property
    def is_constant(self) -> bool:
        return not self.coeffs

    def coeff(self, name: str) -> Fraction:
        return dict(self.coeffs).get(name, Fraction(0))

    def plus(self, other: Affine) -> Affine:
        total = dict(self.coeffs)
        for name, c in other.coeffs:
            total[name] = total.get(name, Fraction(0)) + c
        return Affine(tuple((n, c) for n, c in total.items() if c != 0),
                      self.const + other.const)

    def scale(self, k: Fraction) -> Affine:
        if k == 0:
            return Affine()
        return Affine(tuple((n, c * k) for n, c in self.coeffs), self.const * k)

    def minus(self, other: Affine) -> Affine:
        return self.plus(other.scale(Fraction(-1)))

    def value(self, env: Mapping[str, Fraction]) -> Fraction:
        """The exact value at the valuation ``env``."""
        return self.const + sum((c * env[n] for n, c in self.coeffs), Fraction(0))

    def fvalue(self, env: Mapping[str, float]) -> float:
        """The value in floating point (for the ODE solver)."""
        return float(self.const) + sum(float(c) * env[n] for n, c in self.coeffs)

    def substitute(self, env: Mapping[str, Affine]) -> Affine:
        """Each variable of ``env`` replaced by its affine form (a reset, a flow's step)."""
        out = Affine.constant(self.const)
        for name, c in self.coeffs:
            out = out.plus((env[name] if name in env else Affine.variable(name)).scale(c))
        return out

    def __str__(self) -> str:
        parts: list[str] = []
        for name, c in self.coeffs:
            mag = abs(c)
            term = name if mag == 1 else f"{number_text(mag)}*{name}"
            parts.append(("- " if c < 0 else "+ ") + term)
        if self.const != 0 or not parts:
            parts.append(("- " if self.const < 0 else "+ ") + number_text(abs(self.const)))
        text = " ".join(parts)
        return text[2:] if text.startswith("+ ") else "-" + text[2:]


def number_text(q: Fraction) -> str:
    """A rational as a person writes it: ``0.75``, ``3``, or ``1/3`` (not a decimal).

    >>> number_text(Fraction(3, 4)), number_text(Fraction(-2)), number_text(Fraction(1, 3))
    ('0.75', '-2', '1/3')
    """
    if q.denominator == 1:
        return str(q.numerator)
    d = q.denominator
    for p in (2, 5):
        while d % p == 0:
            d //= p
    if d == 1 and q.denominator <= 10**12:
        digits = 0
        while (q * 10**digits).denominator != 1:
            digits += 1
        return _decimal(q, digits) if digits <= 24 else str(q)
    return str(q)


def _decimal(q: Fraction, digits: int) -> str:
    """``q`` (a decimal fraction of ``digits`` places) written out exactly."""
    scaled = abs(q.numerator * 10**digits // q.denominator)
    whole, frac = divmod(scaled, 10**digits)
    return ("-" if q < 0 else "") + f"{whole}.{frac:0{digits}d}"


# -- guards and invariants: boolean formulas over comparisons and input signals ----------


@dataclass(frozen=True, slots=True)
class Compare:
    """``lhs OP 0``: every comparison is moved to one side when lowered."""

    lhs: Affine
    op: CmpOp


@dataclass(frozen=True, slots=True)
class Present:
    """A discrete input signal, present at this instant."""

    name: str


@dataclass(frozen=True, slots=True)
class Truth:
    value: bool


@dataclass(frozen=True, slots=True)
class Not:
    arg: Condition


@dataclass(frozen=True, slots=True)
class AllOf:
    args: tuple[Condition, ...]


@dataclass(frozen=True, slots=True)
class AnyOf:
    args: tuple[Condition, ...]


Condition = Compare | Present | Truth | Not | AllOf | AnyOf
TRUE = Truth(True)


def compare(value: Fraction | float, op: CmpOp) -> bool:
    """``value OP 0``."""
    if op == "<=":
        return value <= 0
    if op == "<":
        return value < 0
    if op == ">=":
        return value >= 0
    if op == ">":
        return value > 0
    if op == "==":
        return value == 0
    return value != 0


def holds(c: Condition, env: Mapping[str, Fraction], present: frozenset[str] = frozenset()
          ) -> bool:
    """Whether ``c`` holds at the valuation ``env`` with the input signals ``present``."""
    if isinstance(c, Compare):
        return compare(c.lhs.value(env), c.op)
    if isinstance(c, Present):
        return c.name in present
    if isinstance(c, Truth):
        return c.value
    if isinstance(c, Not):
        return not holds(c.arg, env, present)
    if isinstance(c, AllOf):
        return all(holds(a, env, present) for a in c.args)
    return any(holds(a, env, present) for a in c.args)


def comparisons(c: Condition) -> list[Compare]:
    """The comparisons in ``c``, in the order written."""
    if isinstance(c, Compare):
        return [c]
    if isinstance(c, Not):
        return comparisons(c.arg)
    if isinstance(c, AllOf | AnyOf):
        return [x for a in c.args for x in comparisons(a)]
    return []


# -- the automaton ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Mode:
    """A mode: each variable's derivative (an affine form; 0 if not written) and the
    invariant that must hold while the automaton stays in it. ``flow_text`` and
    ``invariant_text`` are as written, for diagrams (parameters by name)."""

    name: str
    flow: tuple[tuple[str, Affine], ...]
    invariant: Condition = TRUE
    flow_text: tuple[str, ...] = ()
    invariant_text: str = ""
    line: int = 0

    def rate(self, variable: str) -> Affine:
        return dict(self.flow).get(variable, Affine())


@dataclass(frozen=True, slots=True)
class Jump:
    """A discrete transition ``source -> target when guard / outputs do resets``.
    A variable without a reset keeps its value."""

    source: str
    target: str
    guard: Condition = TRUE
    outputs: tuple[str, ...] = ()
    resets: tuple[tuple[str, Affine], ...] = ()
    line: int = 0
    text: str = ""  # the transition's line as written
    guard_text: str = ""  # the guard and the resets as written, for diagrams
    reset_text: tuple[str, ...] = ()

    def reset(self, env: Mapping[str, Fraction]) -> dict[str, Fraction]:
        """The valuation after the jump (right-hand sides read the old values)."""
        out = dict(env)
        for name, rhs in self.resets:
            out[name] = rhs.value(env)
        return out


@dataclass(frozen=True, slots=True)
class HybridAutomaton:
    """A hybrid automaton with one initial state ``(initial_mode, initial values)``.

    ``min_dwell`` (``regularize EPS``) is the temporal regularisation: a transition may
    be taken only once the automaton has been at least that long in its mode.
    ``params`` are the parameters as declared (their values are already substituted)."""

    name: str
    variables: tuple[str, ...]
    initial_values: tuple[Fraction, ...]
    initial_mode: str
    modes: tuple[Mode, ...]
    jumps: tuple[Jump, ...]
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    params: tuple[tuple[str, Fraction], ...] = ()
    min_dwell: Fraction | None = None
    line: int = 0
    _modes: dict[str, Mode] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        names = [m.name for m in self.modes]
        problems = [f"mode {n!r} is declared twice" for n in set(names) if names.count(n) > 1]
        if self.initial_mode not in names:
            problems.append(f"the initial mode {self.initial_mode!r} is not a mode")
        problems += [f"line {j.line}: {j.source} -> {j.target} names an unknown mode"
                     for j in self.jumps if j.source not in names or j.target not in names]
        if len(self.initial_values) != len(self.variables):
            problems.append("one initial value per continuous variable is needed")
        if problems:
            raise ModelError([Diagnostic(f"hybrid automaton {self.name!r}: {p}")
                              for p in problems])
        self._modes.update({m.name: m for m in self.modes})

    def mode(self, name: str) -> Mode:
        return self._modes[name]

    def leaving(self, mode: str) -> tuple[Jump, ...]:
        """The transitions out of ``mode``, in the order written."""
        return tuple(j for j in self.jumps if j.source == mode)

    @property
    def initial(self) -> dict[str, Fraction]:
        return dict(zip(self.variables, self.initial_values, strict=True))

    @property
    def constant_rate(self) -> bool:
        """Whether every flow is a constant (``x' = w - v1``): then runs are in closed
        form, exactly."""
        return all(rate.is_constant for m in self.modes for _, rate in m.flow)

    def regularized(self, epsilon: Fraction | None) -> HybridAutomaton:
        """The same automaton with every mode lasting at least ``epsilon`` (None: the
        automaton without regularisation)."""
        return HybridAutomaton(self.name, self.variables, self.initial_values,
                               self.initial_mode, self.modes, self.jumps, self.inputs,
                               self.outputs, self.params, epsilon, self.line)
