"""Type refinement and language containment: does IMPL refine SPEC?

An implementation refines a specification when its input/output types are compatible
(type refinement, by name) and every behavior (input sequence, output sequence) of the
implementation is a behavior of the specification (language containment). Behaviors are
finite and compared on the specification's signals; they are prefix-closed, so a
machine that blocks has fewer behaviors, never more.

Containment is decided exactly, on the fly: breadth-first over pairs (implementation
state, set of specification states that can have produced the same behavior), with the
specification's subsets built only as they are reached, pairs subsumed by a pair with a
smaller set skipped (antichains), and the input symbols grouped
into *cubes* (partial assignments of the signals) on which every guard involved has one
value. A pair is expanded by intersecting the cube partitions of its states, so the work
per step depends on the guards, not on the 2^n input symbols. The first pair whose
specification set becomes empty gives the shortest behavior the implementation has and
the specification lacks; it is replayed through the plain simulator before it is
reported.

Both machines are explored through the engine (:mod:`fsmcheck.engine`): a state is the
engine's packed integer (mode and valuation), and a state's cubes are its row of the
engine's successor table, so machines with variables, and systems flattened to machines,
are refined like pure ones (a reaction that leaves a variable's range blocks, as in the
simulator). Cubes keep one value per enumerated signal (:class:`~fsmcheck.model.signals.
Exclusion`).

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> spec = load_text('''
... machine Spec {
...   input go
...   output a, b
...   initial s
...   s -> s / a
...   s -> s / b
... }
... machine Impl {
...   input go
...   output a, b
...   initial s
...   s -> s when go / a
...   s -> t else / b
...   t -> t / a, b
... }''')
>>> r = check_containment(spec.machine("Impl"), spec.machine("Spec"))
>>> r.holds
False
>>> r.counterexample.seed_notation()
'(absent, s, {b}), (absent, t, {a, b})'
>>> r.failing_step, r.states_before
(1, ('s',))
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..engine.component import VIOLATION, LocalReaction
from ..engine.core import Hit, Walk, search
from ..engine.limits import Budget, Limits, as_budget
from ..engine.model import StateSpace
from ..errors import Diagnostic, FsmUsageError
from ..model.machine import Machine, Symbol
from ..model.signals import Exclusion, groups, is_valid_symbol, signal_of, symbol_text
from ..model.trace import Step, Trace, Valuation, format_symbol
from ..results import CheckResult, Status
from .configurations import Configuration, Configurations
from .simulate import is_trace

# A cube: bit i of ``pos`` set means signal i present, of ``neg`` absent; neither: free.
Cube = tuple[int, int]


class UnsupportedMachine(FsmUsageError):
    """A machine this analysis cannot take yet (variables): an error, never a verdict."""


def require_pure(machine: Machine, analysis: str) -> None:
    """Refuse machines with variables: the subset construction here is over modes only."""
    if machine.variables:
        names = ", ".join(v.name for v in machine.variables)
        raise UnsupportedMachine(Diagnostic(
            f"{analysis} of machines with variables is not supported yet: {machine.name} "
            f"has {names}", machine.span,
            f"{analysis} takes pure-signal machines for now; nothing is reported as "
            "holding"))


# -- type refinement -------------------------------------------------------------------------


def in_environment_of(impl: Machine, spec: Machine) -> Machine:
    """``impl`` without the input values (of enumerated inputs ``spec`` has) that the
    specification's environment never provides: they are read as absent, as they are."""
    spec_groups = groups(spec.inputs)
    extra = frozenset(i for i in impl.inputs if i not in spec.inputs
                      and signal_of(i) in spec_groups)
    if not extra:
        return impl
    from ..model.system import without_inputs

    return without_inputs(impl, extra)


def compared_outputs(impl: Machine, spec: Machine) -> tuple[str, ...]:
    """The outputs on which the behaviors of ``impl`` are compared with ``spec``'s: the
    specification's, and every value the implementation has of an enumerated output
    the specification has (a value the specification never emits is a difference)."""
    spec_groups = groups(spec.outputs)
    extra = [o for o in impl.outputs if o not in spec.outputs and signal_of(o) in spec_groups]
    return (*spec.outputs, *extra)


def find_type_mismatches(impl: Machine, spec: Machine) -> list[str]:
    """Why ``impl`` cannot refine ``spec`` by its signals alone (empty: the types fit).

    The implementation may ignore inputs the specification has; it must not require an
    input the specification's environment does not provide, and it must produce every
    output of the specification (it may produce more: they are not compared).

    >>> from fsmcheck.model.machine import Machine
    >>> a = Machine.build("A", inputs=["x", "z"], outputs=["o"], initial=["s"],
    ...                   transitions=[("s", "s", None, [])])
    >>> b = Machine.build("B", inputs=["x"], outputs=["o", "p"], initial=["s"],
    ...                   transitions=[("s", "s", None, [])])
    >>> for why in find_type_mismatches(a, b):
    ...     print(why)
    A requires input 'z', which B's environment does not provide
    A does not produce output 'p' of B
    """
    out: list[str] = []
    spec_in, spec_out = set(spec.inputs), set(spec.outputs)
    # An enumerated signal is one port: its values are its type. The implementation may
    # know more values of an input (the environment never gives them) and emit fewer
    # values of an output; an output value the specification lacks is behaviour, found
    # with a trace (the outputs are compared with the implementation's values, see
    # compared_outputs), and an input value the implementation lacks is a type error.
    spec_in_groups = groups(spec.inputs)
    impl_in_groups, impl_out_groups = groups(impl.inputs), groups(impl.outputs)
    for name in impl.inputs:
        if name in spec_out:
            out.append(f"'{name}' is an input of {impl.name} but an output of {spec.name}")
        elif name not in spec_in and signal_of(name) not in spec_in_groups:
            out.append(f"{impl.name} requires input '{name}', which {spec.name}'s "
                       "environment does not provide")
    for name in spec.inputs:
        if name not in impl.inputs and signal_of(name) in impl_in_groups:
            out.append(f"{impl.name} has no reaction to {symbol_text(name)}, a value of "
                       f"the input '{signal_of(name)}' that {spec.name}'s environment "
                       "may provide")
    for name in spec.outputs:
        if name in impl.inputs:
            continue  # reported above
        if name not in impl.outputs and signal_of(name) not in impl_out_groups:
            out.append(f"{impl.name} does not produce output '{name}' of {spec.name}")
    for name in impl.outputs:
        if name in spec_in:
            out.append(f"'{name}' is an output of {impl.name} but an input of {spec.name}")
    return out


# -- machines as cube partitions, through the engine ------------------------------------------


@dataclass(frozen=True, slots=True)
class Move:
    """One reaction: the output (projected on the compared signals), the target (a packed
    engine state), the full output, and the transition's line (None for stuttering)."""

    output: frozenset[str]
    target: int
    full_output: frozenset[str]
    line: int | None


@dataclass(frozen=True, slots=True)
class Piece:
    """A cube of input symbols on which a state's reactions are the same."""

    pos: int
    neg: int
    moves: tuple[Move, ...]


class CubeTable:
    """A machine explored through the engine, for the relations between machines.

    The machine (pure, with variables, or a system flattened to a machine) is an
    :class:`~fsmcheck.engine.model.StateSpace`: its states are the engine's packed
    integers (mode and valuation; for a pure machine, the index of the mode), and each
    state's partition of the input symbols into cubes is the engine's successor table
    (:meth:`~fsmcheck.engine.component.Component.cubes`, built once per state),
    renumbered into a universe of ``signals`` shared by the machines being related. Each
    cube is closed under the exclusive groups of enumerated signals (:attr:`exclusion`:
    a present ``x=a`` makes ``x=b`` absent), so no cube holds a symbol with two values
    of one signal; cubes where nothing is enabled are kept (the state blocks there).

    Outputs are projected on ``compared`` (all of the machine's by default). A reaction
    whose assignments leave a variable's range is not a reaction here: as in the
    simulator, the behavior blocks there (``check never``/``always`` report it).
    """

    def __init__(self, machine: Machine, signals: Sequence[str],
                 compared: Iterable[str] | None = None):
        self.machine = machine
        self.signals = tuple(signals)
        self.index = {s: i for i, s in enumerate(self.signals)}
        self.exclusion = Exclusion(self.index)
        missing = [s for s in machine.inputs if s not in self.index]
        if missing:
            raise ValueError(f"signals {missing} of {machine.name} are not in the universe")
        self.space = StateSpace(machine)
        self.component = self.space.components[0]
        self.size = self.component.size  # every (mode, valuation): codes 0 .. size - 1
        self.initial = tuple(dict.fromkeys(self.component.initial_codes()))
        bits = self.space.bits
        self._to_universe = tuple((1 << bits[s], 1 << self.index[s]) for s in machine.inputs)
        self._keep = frozenset(machine.outputs if compared is None else compared)
        self._names = tuple((1 << bits[o], o) for o in machine.outputs)
        self._outputs: dict[int, tuple[frozenset[str], frozenset[str]]] = {}
        self._pieces: dict[int, tuple[Piece, ...]] = {}

    @property
    def states(self) -> tuple[str, ...]:
        """The modes (for a pure machine, the name of each state code)."""
        return self.machine.states

    def show(self, code: int) -> tuple[str, Valuation]:
        """The mode and valuation of a state code."""
        return self.component.decode(code)

    def name(self, code: int) -> str:
        """A state code as text: the mode, with its valuation when there are variables."""
        mode, vals = self.component.decode(code)
        if not vals:
            return mode
        return f"{mode}[{', '.join(f'{k}={str(v).lower()}' for k, v in vals)}]"

    def _universe(self, mask: int) -> int:
        out = 0
        for mine, theirs in self._to_universe:
            if mask & mine:
                out |= theirs
        return out

    def _move(self, r: LocalReaction) -> Move:
        outs = self._outputs.get(r.outputs)
        if outs is None:
            full = frozenset(o for b, o in self._names if r.outputs & b)
            outs = self._outputs[r.outputs] = (full & self._keep, full)
        return Move(outs[0], r.target, outs[1], r.transition.line or None)

    def pieces(self, state: int) -> tuple[Piece, ...]:
        """The partition of the input symbols by the reactions of ``state``, each
        piece's moves in transition order (the engine's table, computed once)."""
        cached = self._pieces.get(state)
        if cached is not None:
            return cached
        out: list[Piece] = []
        close = self.exclusion.close
        for care, value, rs in self.component.cubes(state):
            pos, neg = close(self._universe(value & care), self._universe(care & ~value))
            if pos & neg:
                continue  # only symbols with two values of one signal (never, but cheap)
            out.append(Piece(pos, neg, tuple(self._move(r) for r in rs
                                             if r.target != VIOLATION)))
        result = self._pieces[state] = tuple(out)
        return result

    def reachable(self, limits: Limits | Budget | None = None) -> list[int]:
        """The state codes reachable from the initial ones, breadth first.

        Raises
        ------
        LimitReached
            When a limit (by default the current ones) stops the search first.
        """
        walk = search(_Moves(self), limits)
        if not walk.complete:
            raise walk.limit_reached()
        return walk.states

    def symbol(self, pos: int) -> Symbol:
        """The input symbol with exactly the signals of ``pos`` present."""
        return frozenset(s for i, s in enumerate(self.signals) if pos >> i & 1)


class _Moves:
    """A machine's states and moves, for the search core: the reachable part."""

    def __init__(self, table: CubeTable):
        self.table = table

    def initial(self) -> tuple[int, ...]:
        return self.table.initial

    def successors(self, state: int) -> Iterator[tuple[Move, int]]:
        for pc in self.table.pieces(state):
            for mv in pc.moves:
                yield mv, mv.target


# -- containment -----------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ContainmentResult:
    """The verdict of ``impl`` refines ``spec``, with the evidence.

    On failure, ``counterexample`` is a trace of the implementation (its own states and
    signals), ``behavior`` the same behavior on the specification's signals,
    ``failing_step`` the index of the reaction no specification state can match, and
    ``states_before`` the specification's possible states just before it.
    """

    status: Status
    message: str
    impl: str
    spec: str
    pairs: int = 0
    type_errors: tuple[str, ...] = ()
    counterexample: Trace | None = None
    behavior: tuple[tuple[Symbol, Symbol], ...] = ()
    failing_step: int | None = None
    states_before: tuple[str, ...] = field(default=())
    statistics: Mapping[str, Any] | None = None  # what was explored, when a limit stopped it

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample,
                           self.statistics)


def configurations_along(spec: Machine, behavior: Sequence[tuple[Symbol, Symbol]]
                         ) -> list[frozenset[Configuration]]:
    """The specification's possible (state, valuation) pairs before each reaction of
    ``behavior`` and after the last (:class:`.configurations.Configurations`). A
    reaction that leaves a variable's range is not one (it blocks).

    ``behavior`` is on the specification's signals: inputs outside its inputs are
    ignored (the specification does not read them).
    """
    return Configurations(spec).along(behavior)


def spec_states_along(spec: Machine, behavior: Sequence[tuple[Symbol, Symbol]]) -> list[
        frozenset[str]]:
    """The specification's possible states before each reaction of ``behavior`` and after
    the last (:func:`configurations_along` without the valuations)."""
    return [frozenset(s for s, _v in c) for c in configurations_along(spec, behavior)]


def _names(states: Iterable[str]) -> str:
    return "{" + ", ".join(states) + "}"


Pair = tuple[int, frozenset[int]]  # an implementation state, a set of specification states
Label = tuple[int, Move]  # an input cube (its present signals) and the implementation's move


class Containment:
    """The containment product, a provider of the search core (:mod:`fsmcheck.engine.
    core`): pairs (implementation state, set of specification states that can have
    produced the same behavior). A step is an implementation move on a cube of the
    joint partition of the pair's states, into the pair of its target and the
    specification states that can match it; a pair whose set is empty is the goal (a
    behavior the specification lacks). :meth:`covered` keeps, per implementation state,
    the minimal sets reached (antichains): a pair whose set contains one of them is
    skipped, since a larger set of specification states matches whatever a smaller one
    can (and breadth-first order keeps the shortest counterexample).
    """

    def __init__(self, it: CubeTable, st: CubeTable, budget: Budget):
        self.it, self.st, self.budget = it, st, budget
        self.minimal: dict[int, list[frozenset[int]]] = {}

    def initial(self) -> list[Pair]:
        start = frozenset(self.st.initial)
        return [(p0, start) for p0 in self.it.initial]

    def successors(self, pair: Pair) -> Iterator[tuple[Label, Pair]]:
        p, spec_set = pair
        st = self.st
        # Joint partition: the implementation's cubes refined by each spec state's cubes.
        joint: list[tuple[int, int, tuple[Move, ...], tuple[Piece, ...]]] = [
            (pc.pos, pc.neg, pc.moves, ()) for pc in self.it.pieces(p) if pc.moves]
        for s in sorted(spec_set):
            self.budget.require()  # the partition multiplies: check within it
            nxt = []
            for pos, neg, moves, acc in joint:
                for pc in st.pieces(s):
                    ppos, nneg = pos | pc.pos, neg | pc.neg
                    if ppos & nneg == 0:
                        nxt.append((ppos, nneg, moves, (*acc, pc)))
            joint = nxt
        # Fewest present signals first: the counterexample then reads like the seed's.
        joint.sort(key=lambda j: (j[0].bit_count(), j[0]))
        for pos, _neg, moves, acc in joint:
            by_out: dict[frozenset[str], set[int]] = {}
            for pc in acc:
                for m in pc.moves:
                    by_out.setdefault(m.output, set()).add(m.target)
            for m in moves:
                yield (pos, m), (m.target, frozenset(by_out.get(m.output, ())))

    def covered(self, pair: Pair) -> bool:
        """Whether a pair already reached has the same implementation state and a subset
        of this pair's set (else the pair joins the antichain)."""
        target, fs = pair
        chain = self.minimal.setdefault(target, [])
        if any(t <= fs for t in chain):
            return True
        chain[:] = [t for t in chain if not fs <= t]
        chain.append(fs)
        return False


def check_containment(impl: Machine, spec: Machine, limits: Limits | Budget | None = None
                      ) -> ContainmentResult:
    """Whether every behavior of ``impl`` is a behavior of ``spec`` (after type refinement).

    Parameters
    ----------
    impl, spec
        Machines, with variables or not (systems flattened to machines work alike),
        explored through the engine (:class:`CubeTable`): the implementation's states
        and the specification's subsets are sets of packed engine states.
    limits
        When to stop (by default the current limits; ``max_states`` counts the (state,
        subset) pairs): the verdict is then ``unknown``, with what was explored.
    """
    mismatches = find_type_mismatches(impl, spec)
    if mismatches:
        return ContainmentResult(
            "fails", f"{impl.name} does not refine {spec.name} by type: "
            + "; ".join(mismatches), impl.name, spec.name, 0, tuple(mismatches))
    impl = in_environment_of(impl, spec)
    universe = spec.inputs
    it = CubeTable(impl, universe, compared_outputs(impl, spec))
    st = CubeTable(spec, universe)
    budget = as_budget(limits)
    product = Containment(it, st, budget)
    walk = search(product, budget, goal=lambda pair: not pair[1], prune=product.covered)
    if walk.found is not None:
        return _failure(impl, spec, it, st, walk, walk.found)
    if not walk.complete:
        return ContainmentResult(
            "unknown", f"{impl.name} refines {spec.name} on every behavior explored so "
            f"far; {walk.stopped('(state, subset) pairs')}", impl.name, spec.name,
            walk.count, statistics=walk.statistics())
    return ContainmentResult(
        "holds", f"every behavior of {impl.name} is a behavior of {spec.name} "
        f"({walk.count} (state, subset) pairs explored)", impl.name, spec.name, walk.count)


def _failure(impl: Machine, spec: Machine, it: CubeTable, st: CubeTable,
             walk: Walk[Pair, Label], hit: Hit[Pair, Label]) -> ContainmentResult:
    # The pairs from an initial one to the last before the failure, then the failing move.
    nodes = walk.path(hit.source)
    labels = walk.labels_to(hit)
    steps: list[Step] = []
    behavior: list[tuple[Symbol, Symbol]] = []
    impl_inputs = set(impl.inputs)
    for node, (cube_pos, m) in zip(nodes, labels, strict=True):
        x = it.symbol(cube_pos)
        state, vals = it.show(walk.states[node][0])
        steps.append(Step(state, x & impl_inputs, m.full_output, vals, m.line))
        behavior.append((x, m.output))
    move = labels[-1][1]
    final, final_vals = it.show(move.target)
    trace = Trace(tuple(steps), final, final_vals)
    before_codes = sorted(walk.states[hit.source][1])
    before = tuple(st.name(c) for c in before_codes)
    # Replay: the implementation can do it, the specification cannot.
    reason = is_trace(impl, trace) or invalid_symbol([x for x, _y in behavior])
    if reason is not None:
        raise AssertionError(f"refinement counterexample does not replay on {impl.name}: "
                             f"{reason}")
    along = configurations_along(spec, behavior)
    if along[-1] or along[-2] != {st.show(c) for c in before_codes}:
        raise AssertionError(f"refinement counterexample does not replay on {spec.name}: "
                             f"states {[sorted(a) for a in along]}")
    i = len(steps) - 1
    x, y = behavior[-1]
    line = f" (line {move.line})" if move.line else ""
    shown_x = format_symbol(x, spec.inputs)
    message = (
        f"{impl.name} does not refine {spec.name}: at step {i}, {impl.name} in "
        f"{steps[-1].state} reacts to {shown_x} with {format_symbol(y, spec.outputs)}"
        f"{line}; after {i} reaction{'s' if i != 1 else ''} {spec.name} can be in "
        f"{_names(before)}, and no state of that set can react so: {spec.name}'s set of "
        "matching states becomes empty")
    return ContainmentResult("fails", message, impl.name, spec.name, walk.count, (), trace,
                             tuple(behavior), i, before)


def invalid_symbol(inputs: Sequence[Symbol]) -> str | None:
    """Why a sequence of input symbols (of a counterexample found on cubes) is not one
    at all: a symbol with two values of one enumerated signal."""
    for i, x in enumerate(inputs):
        if not is_valid_symbol(x):
            return f"step {i}: {sorted(x)} gives one enumerated signal two values"
    return None


def check_refines(impl: Machine, spec: Machine, limits: Limits | Budget | None = None
                  ) -> CheckResult:
    """``check refines SPEC`` in the block of ``impl``: type refinement, then containment."""
    return check_containment(impl, spec, limits).to_check_result()


__all__ = [
    "Containment",
    "ContainmentResult",
    "CubeTable",
    "Move",
    "Piece",
    "UnsupportedMachine",
    "check_containment",
    "check_refines",
    "configurations_along",
    "find_type_mismatches",
    "invalid_symbol",
    "require_pure",
    "spec_states_along",
]
