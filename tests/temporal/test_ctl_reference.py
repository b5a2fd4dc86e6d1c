"""CTL against a reference written here, on random machines.

The reference builds the Kripke structure the README documents by brute force, without
the engine: every reachable state, every input symbol (all subsets of the inputs), every
transition of the machine's own list whose guard holds on it (or the stuttering reaction
of a ``stutter`` machine on ``absent``). Those reactions are the positions; a position's
successors are the reactions of its target. Path quantifiers range over fair paths.

The operators are the textbook fixpoints (Clarke, Grumberg and Peled, *Model Checking*,
ch. 4 and 6), each defined directly rather than as the dual of another: ``EG`` under
fairness by Emerson and Lei's nested fixpoint (the checker uses strongly connected
components), ``AX``, ``AG`` and ``A[f W g]`` as greatest fixpoints over the fair
successors, ``A[f U g]`` as ``A[f W g]`` without a fair path that avoids ``g``. So the
dualities (``EF f == !AG !f``, ``EX f == !AX !f``, ``E[f U g] == !A[!g W (!f && !g)]``,
...) are facts the test checks, of the reference and of the checker, at the top of a
formula and nested in it, and never assumptions of either.

A verdict holds when the formula holds at every initial position: every reaction of an
initial state that starts a fair path. Every counterexample or witness is replayed with
``is_trace`` and read back as a path of the reference structure that shows the formula
(or its dual) the way the checker says it does.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from hypothesis import event, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.simulate import is_trace
from fsmcheck.checks import run_checks
from fsmcheck.errors import FsmError
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, Symbol
from fsmcheck.model.trace import Trace
from fsmcheck.results import CheckResult
from fsmcheck.temporal.ctl import check_ctl, satisfaction
from fsmcheck.temporal.fairness import Fairness

from ..random_machines import all_symbols, machines
from .formulas import atoms, ctl_formulas

Nodes = frozenset[int]
Key = tuple[str, Symbol, Symbol, str]  # (state, input symbol, output, target)


@dataclass
class Kripke:
    """The reachable reactions of a machine, enumerated by brute force."""

    machine: Machine
    key: list[Key] = field(default_factory=list)
    succ: list[list[int]] = field(default_factory=list)
    starts: list[int] = field(default_factory=list)  # reactions of the initial states

    @property
    def all(self) -> Nodes:
        return frozenset(range(len(self.key)))

    def label(self, n: int, e: E.Expr) -> bool:
        state, x, y, _target = self.key[n]
        return E.holds(e, x | y, {}, {None: state})

    def nodes_of(self, key: Key) -> list[int]:
        return [n for n, k in enumerate(self.key) if k == key]


def kripke(m: Machine) -> Kripke:
    def reactions(state: str) -> list[tuple[Symbol, Symbol, str]]:
        out = []
        for x in all_symbols(m.inputs):
            if m.stutter and not x:
                out.append((x, frozenset(), state))
                continue
            out += [(x, t.outputs, t.target) for t in m.transitions
                    if t.source == state and E.holds(t.guard, x, {}, {None: state})]
        return out

    k = Kripke(m)
    seen = list(dict.fromkeys(m.initial))
    first: dict[str, list[int]] = {}
    i = 0
    while i < len(seen):
        s = seen[i]
        i += 1
        first[s] = []
        for x, y, t in reactions(s):
            first[s].append(len(k.key))
            k.key.append((s, x, y, t))
            if t not in seen:
                seen.append(t)
    k.succ = [first[t] for _s, _x, _y, t in k.key]
    k.starts = [n for s in dict.fromkeys(m.initial) for n in first[s]]
    return k


class Reference:
    """Satisfaction sets of CTL formulas on a :class:`Kripke` structure with fairness."""

    def __init__(self, k: Kripke, fairness: tuple[E.Expr, ...]):
        self.k = k
        self.fair_sets = [frozenset(n for n in k.all if k.label(n, g)) for g in fairness]
        self.fair = self.eg(k.all)  # positions that start a fair path

    # plain (fairness-blind) steps, the building blocks of the fixpoints
    def pre_some(self, z: Nodes) -> Nodes:
        return frozenset(n for n in self.k.all if any(m in z for m in self.k.succ[n]))

    def pre_all_fair(self, z: Nodes) -> Nodes:
        return frozenset(n for n in self.k.all
                         if all(m in z for m in self.k.succ[n] if m in self.fair))

    def until_plain(self, a: Nodes, b: Nodes) -> Nodes:
        z: Nodes = frozenset()
        while True:
            nz = b | (a & self.pre_some(z))
            if nz == z:
                return z
            z = nz

    # the operators
    def eg(self, g: Nodes) -> Nodes:
        """Emerson-Lei: nu Z. g && AND_k EX E[g U (Z && F_k)] (one constraint 'true'
        when there is no fairness: the path must be infinite)."""
        constraints = self.fair_sets or [self.k.all]
        z = self.k.all
        while True:
            nz = g
            for f in constraints:
                nz = nz & self.pre_some(self.until_plain(g, z & f))
            if nz == z:
                return z
            z = nz

    def ex(self, g: Nodes) -> Nodes:
        return self.pre_some(g & self.fair)

    def eu(self, a: Nodes, b: Nodes) -> Nodes:
        return self.until_plain(a, b & self.fair)

    def ax(self, g: Nodes) -> Nodes:
        return self.pre_all_fair(g)

    def aw(self, a: Nodes, b: Nodes) -> Nodes:
        """nu Z. !fair || b || (a && AX Z): every fair path keeps a until b, or forever."""
        unfair = self.k.all - self.fair
        z = self.k.all
        while True:
            nz = unfair | b | (a & self.pre_all_fair(z))
            if nz == z:
                return z
            z = nz

    def sat(self, f: T.Formula) -> Nodes:
        k, every = self.k, self.k.all
        if isinstance(f, T.Atom):
            return frozenset(n for n in every if k.label(n, f.expr))
        if isinstance(f, T.Not):
            return every - self.sat(f.arg)
        if isinstance(f, (T.And, T.Or, T.Implies, T.Iff)):
            a, b = self.sat(f.left), self.sat(f.right)
            return {T.And: a & b, T.Or: a | b, T.Implies: (every - a) | b,
                    T.Iff: every - (a ^ b)}[type(f)]
        assert isinstance(f, T.Quantified)
        inner = f.arg
        if isinstance(inner, (T.Next, T.Always, T.Eventually)):
            g = self.sat(inner.arg)
            if f.path == "E":
                return {T.Next: self.ex, T.Always: self.eg,
                        T.Eventually: lambda x: self.eu(every, x)}[type(inner)](g)
            if isinstance(inner, T.Next):
                return self.ax(g)
            if isinstance(inner, T.Always):
                return self.aw(g, frozenset())
            return self.au(every, g)
        a, b = self.sat(inner.left), self.sat(inner.right)
        if f.path == "E":
            return self.eu(a, b) | (self.eg(a) if isinstance(inner, T.WeakUntil) else
                                    frozenset())
        return self.aw(a, b) if isinstance(inner, T.WeakUntil) else self.au(a, b)

    def au(self, a: Nodes, b: Nodes) -> Nodes:
        return self.aw(a, b) - self.eg(self.k.all - b)

    def initial(self) -> list[int]:
        return [n for n in self.k.starts if n in self.fair]

    def verdict(self, f: T.Formula) -> str:
        s = self.sat(f)
        return "holds" if all(n in s for n in self.initial()) else "fails"


def dual(f: T.Formula) -> T.Formula:
    """``f`` with every path operator written as the negation of its dual."""
    if isinstance(f, T.Atom):
        return f
    if isinstance(f, T.Not):
        return T.Not(dual(f.arg))
    if isinstance(f, (T.And, T.Or, T.Implies, T.Iff)):
        return type(f)(dual(f.left), dual(f.right))
    assert isinstance(f, T.Quantified)
    other: Literal["A", "E"] = "E" if f.path == "A" else "A"
    inner = f.arg
    if isinstance(inner, (T.Next, T.Always, T.Eventually)):
        g = T.Not(dual(inner.arg))
        flip = {T.Next: T.Next, T.Always: T.Eventually, T.Eventually: T.Always}[type(inner)]
        return T.Not(T.Quantified(other, flip(g)))
    a, b = dual(inner.left), dual(inner.right)
    # !(a U b) == !b W (!a && !b) and !(a W b) == !b U (!a && !b), on every path
    weak = T.Until if isinstance(inner, T.WeakUntil) else T.WeakUntil
    return T.Not(T.Quantified(other, weak(T.Not(b), T.And(T.Not(a), T.Not(b)))))


# -- evidence --------------------------------------------------------------------------


def path_of(k: Kripke, t: Trace) -> list[int]:
    """The positions of the trace's reactions (one node per reaction; equal keys are the
    same position up to bisimilarity: same atoms, same successors)."""
    targets = [*(s.state for s in t.steps[1:]), t.final]
    out = []
    for step, target in zip(t.steps, targets, strict=True):
        nodes = k.nodes_of((step.state, step.input, step.output, target))
        assert nodes, f"{step} is not a reaction of the reference structure"
        out.append(nodes[0])
    return out


def check_evidence(ref: Reference, f: T.Formula, r: CheckResult) -> None:
    """The checker's trace replays, starts at an initial position where ``f`` has the
    verdict's value, and shows the existential formula it stands for."""
    t = r.counterexample
    if t is None:
        return
    assert is_trace(ref.k.machine, t) is None
    nodes = path_of(ref.k, t)
    holds = r.status == "holds"
    assert nodes[0] in ref.initial()
    assert (nodes[0] in ref.sat(f)) == holds
    g, shown = f, holds  # the run shows E-formula g holding (shown) or A-formula g failing
    while isinstance(g, T.Not):
        g, shown = g.arg, not shown
    assert isinstance(g, T.Quantified) and (g.path == "E") == shown
    inner = g.arg
    every = ref.k.all

    def pos(x: T.Formula) -> Nodes:
        return ref.sat(x) if shown else every - ref.sat(x)

    def lasso_in(z: Nodes) -> bool:
        if t.loop_start is None:
            return False
        loop = nodes[t.loop_start:]
        return all(n in z for n in nodes) and ref.k.key[nodes[-1]][3] == t.steps[
            t.loop_start].state and all(any(n in s for n in loop) for s in ref.fair_sets)

    def until_path(a: Nodes, b: Nodes) -> bool:
        return any(n in b and n in ref.fair and all(m in a for m in nodes[:i])
                   for i, n in enumerate(nodes))

    if isinstance(inner, T.Next):
        assert len(nodes) >= 2 and nodes[1] in pos(inner.arg) and nodes[1] in ref.fair
    elif isinstance(inner, (T.Always, T.Eventually)):
        target = pos(inner.arg)
        if isinstance(inner, T.Eventually) == shown:  # EF g, or AG g failing
            assert any(n in target and n in ref.fair for n in nodes)
        else:  # EG g, or AF g failing
            assert lasso_in(target)
    else:
        a, b = ref.sat(inner.left), ref.sat(inner.right)
        if shown:  # E[a U b], E[a W b]
            assert until_path(a, b) or (isinstance(inner, T.WeakUntil) and lasso_in(a))
        else:  # A[a U b], A[a W b] failing
            nb = every - b
            assert until_path(nb, nb - a) or (isinstance(inner, T.Until) and lasso_in(nb))


# -- the tests -------------------------------------------------------------------------

ATOMS = atoms(signals=("a", "b", "x", "y"), states=("s0", "s1"))
FAIR = st.lists(ATOMS.map(lambda f: f.expr), max_size=2).map(tuple)


def _events(m: Machine, fair: tuple[E.Expr, ...]) -> None:
    ref = Reference(kripke(m), fair)
    k = ref.k
    event(f"dead end: {any(not k.succ[n] for n in k.all)}")
    event(f"fairness: {bool(ref.fair_sets)}")
    event(f"initial positions: {min(len(ref.initial()), 2)}")


def check_positions(ref: Reference, f: T.Formula, fair: tuple[E.Expr, ...]) -> None:
    """At every position the checker labels, ``f`` has the reference's value there, and
    the checker's positions cover the reference's."""
    labelled = satisfaction(ref.k.machine, f, Fairness(fair))
    assert isinstance(labelled, list)
    sat, covered = ref.sat(f), set()
    for p, holds in labelled:
        same = [n for n, (s, x, y, t) in enumerate(ref.k.key)
                if (s, x & p.reads, y, t) == (p.step.state, p.step.input, p.step.output,
                                              p.target)]
        assert same, p
        for n in same:
            assert (n in sat, n in ref.fair) == (holds, p.fair), (T.to_string(f), p)
        covered.update(same)
    assert covered == set(ref.k.all)


def _compare(m: Machine, fair: tuple[E.Expr, ...], formulas: Iterable[T.Formula]) -> None:
    ref = Reference(kripke(m), fair)
    for f in formulas:
        r = check_ctl(m, f, Fairness(fair))
        expected = ref.verdict(f)
        assert r.status == expected, (T.to_string(f), r.message)
        assert ref.sat(dual(f)) == ref.sat(f), T.to_string(f)  # the reference's dualities
        check_positions(ref, f, fair)
        check_evidence(ref, f, r)


@settings(max_examples=200, deadline=None)
@given(machines(max_inputs=2, max_states=4), ctl_formulas(max_leaves=5), FAIR)
def test_the_checker_agrees_with_the_reference(m: Machine, f: T.Formula,
                                               fair: tuple[E.Expr, ...]) -> None:
    _events(m, fair)
    _compare(m, fair, [f, dual(f)])


def _top(path: str, op: Callable[..., T.Formula], *args: T.Formula) -> T.Formula:
    return T.Quantified(path, op(*args))  # type: ignore[arg-type]


# Existential formulas at the top, their duals, and conjunctions of them: the shapes a
# special rule for the top of a formula used to get wrong.
TOP = st.one_of(
    st.builds(lambda p, q: [_top("E", T.Eventually, p), T.Not(_top("A", T.Always, T.Not(p))),
                            T.And(_top("E", T.Eventually, p), _top("E", T.Eventually, q))],
              ATOMS, ATOMS),
    st.builds(lambda p: [_top("E", T.Next, p), T.Not(_top("A", T.Next, T.Not(p)))], ATOMS),
    st.builds(lambda p, q: [_top("E", T.Until, p, q),
                            T.Not(_top("A", T.WeakUntil, T.Not(q), T.And(T.Not(p), T.Not(q))))],
              ATOMS, ATOMS),
    st.builds(lambda p: [_top("E", T.Always, p), T.Not(_top("A", T.Eventually, T.Not(p)))],
              ATOMS),
)


@settings(max_examples=150, deadline=None)
@given(machines(max_inputs=2, max_states=4), TOP, FAIR)
def test_dualities_at_the_top(m: Machine, forms: list[T.Formula],
                              fair: tuple[E.Expr, ...]) -> None:
    _events(m, fair)
    _compare(m, fair, forms)
    verdicts = {check_ctl(m, f, Fairness(fair)).status for f in forms[:2]}
    assert len(verdicts) == 1, [T.to_string(f) for f in forms]


# -- the machine of issue 14 -----------------------------------------------------------

FORK = """\
machine Fork {
    input a
    output x, y
    initial s0
    s0 -> lx when a / x
    s0 -> ly else / y
    lx -> lx / x
    ly -> ly / y

    check ctl EF x
    check ctl !(AG !x)
    check ctl EX x
    check ctl !(AX !x)
    check ctl E[true U x]
    check ctl !A[!x W (!true && !x)]
    check ctl EF x && EF y
    check not ctl AG !x
    check not ctl AG !y
}
"""


def test_the_fork(tmp_path: Path) -> None:
    """One initial state, one reaction into a loop emitting x and one into a loop
    emitting y: each formula has the verdict of its dual, and "x is possible from the
    start" is ``check not ctl AG !x``, with the path to x as its evidence."""
    spec = tmp_path / "fork.fsm"
    spec.write_text(FORK)
    loaded = load_file(str(spec))
    outcomes = [o for o in run_checks(loaded) if not isinstance(o, FsmError)]
    assert len(outcomes) == 9
    m = loaded.machine("Fork")
    ref = Reference(kripke(m), ())
    for o in outcomes[:7]:
        assert o.check.formula is not None and not o.check.negated
        assert o.status == "fails" == ref.verdict(o.check.formula), o.check.text
    for o in outcomes[7:]:  # x (y) is possible from the start: the dual fails, with a path
        assert o.check.negated and o.result.status == "fails" and o.status == "holds"
        t = o.result.counterexample
        assert t is not None and is_trace(m, t) is None
        assert t.steps[-1].output == frozenset({o.check.text[-1]})


def test_dead_ends() -> None:
    """A reaction into a state without reactions starts no path: it satisfies every A
    formula and no E formula, is no initial position, and no evidence ends in it (the
    first x that a breadth-first search from s0 -> s1 meets is the one into the dead end
    d; the witness must go on to s2's loop instead)."""
    m = Machine.build("Ends", inputs=[], outputs=["x"], initial=["s0"], transitions=[
        ("s0", "d", None, ["x"]), ("s0", "s1", None, []), ("s1", "s0", None, []),
        ("s1", "s2", None, []), ("s2", "s2", None, ["x"])])
    x = T.Atom(E.Signal("x"))
    forms = [T.Quantified("E", T.Eventually(x)), T.Quantified("A", T.Always(T.Not(x))),
             T.Quantified("A", T.Next(T.FALSE)), T.Quantified("E", T.Next(x)),
             T.Quantified("A", T.Eventually(x)), T.Quantified("E", T.Always(T.Not(x)))]
    _compare(m, (), forms)
    assert [check_ctl(m, f).status for f in forms] == ["holds", "fails", "fails", "fails",
                                                       "fails", "holds"]
    labelled = satisfaction(m, T.Quantified("A", T.Next(T.FALSE)))
    assert isinstance(labelled, list)
    assert [(p.target, p.fair, holds) for p, holds in labelled if not p.fair] == [
        ("d", False, True)]
    witness = check_ctl(m, forms[0]).counterexample
    assert witness is not None and witness.final == "s2"
