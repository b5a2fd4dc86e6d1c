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

from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.machine import Machine, Symbol, Transition
from ..model.signals import Exclusion, is_valid_symbol
from ..model.trace import Step, Trace, format_symbol
from ..results import CheckResult, Status
from .simulate import is_trace, reactions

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
    for name in impl.inputs:
        if name in spec_out:
            out.append(f"'{name}' is an input of {impl.name} but an output of {spec.name}")
        elif name not in spec_in:
            out.append(f"{impl.name} requires input '{name}', which {spec.name}'s "
                       "environment does not provide")
    for name in spec.outputs:
        if name in impl.inputs:
            continue  # reported above
        if name not in impl.outputs:
            out.append(f"{impl.name} does not produce output '{name}' of {spec.name}")
    for name in impl.outputs:
        if name in spec_in:
            out.append(f"'{name}' is an output of {impl.name} but an input of {spec.name}")
    return out


# -- machines compiled to cube partitions -----------------------------------------------------


@dataclass(frozen=True, slots=True)
class Move:
    """One enabled transition: the output (projected on the compared signals) and target."""

    output: frozenset[str]
    target: int
    full_output: frozenset[str]
    line: int | None


@dataclass(frozen=True, slots=True)
class Piece:
    """A cube of input symbols on which a state's enabled moves are the same."""

    pos: int
    neg: int
    moves: tuple[Move, ...]


def eval_on_cube(e: E.Expr, pos: int, neg: int, index: dict[str, int]) -> bool | None:
    """Three-valued value of a pure guard on a cube: None when the cube does not fix it."""
    if isinstance(e, E.Const):
        return e.value
    if isinstance(e, E.Signal):
        bit = 1 << index[e.name]
        return True if pos & bit else False if neg & bit else None
    if isinstance(e, E.Not):
        v = eval_on_cube(e.arg, pos, neg, index)
        return None if v is None else not v
    if isinstance(e, E.And):
        unknown = False
        for a in e.args:
            v = eval_on_cube(a, pos, neg, index)
            if v is False:
                return False
            unknown |= v is None
        return None if unknown else True
    if isinstance(e, E.Or):
        unknown = False
        for a in e.args:
            v = eval_on_cube(a, pos, neg, index)
            if v is True:
                return True
            unknown |= v is None
        return None if unknown else False
    raise TypeError(f"not a pure-signal guard: {e!r}")


@dataclass(frozen=True, slots=True)
class CubeGuard:
    """A guard ready for cubes: the signals it reads (``mask``) and, when it is a
    conjunction of literals (most guards are), those literals as two masks, so that its
    value on a cube is two bit operations instead of a walk over the tree."""

    expr: E.Expr
    mask: int
    lits: tuple[int, int] | None

    @classmethod
    def compile(cls, e: E.Expr, index: dict[str, int]) -> CubeGuard:
        lits = _literals(e, index)
        if lits is not None:
            return cls(e, lits[0] | lits[1], lits)
        mask = 0
        for name in E.signals_of(e):
            mask |= 1 << index[name]
        return cls(e, mask, None)

    def on(self, pos: int, neg: int, index: dict[str, int]) -> bool | None:
        """The guard's value on the cube, None when the cube does not decide it."""
        if self.lits is None:
            return eval_on_cube(self.expr, pos, neg, index)
        p, n = self.lits
        if p & neg or n & pos:
            return False
        return True if (p & ~pos) == 0 and (n & ~neg) == 0 else None


def _literals(e: E.Expr, index: dict[str, int]) -> tuple[int, int] | None:
    if e == E.TRUE:
        return 0, 0
    if isinstance(e, E.Signal):
        return 1 << index[e.name], 0
    if isinstance(e, E.Not) and isinstance(e.arg, E.Signal):
        return 0, 1 << index[e.arg.name]
    if isinstance(e, E.And):
        p = n = 0
        for a in e.args:
            sub = _literals(a, index)
            if sub is None:
                return None
            p, n = p | sub[0], n | sub[1]
        return None if p & n else (p, n)  # a contradiction is left to the tree walk
    return None


class CubeTable:
    """A pure-signal machine over a universe of signals, its states as integers, and each
    state's partition of the input symbols into cubes, computed on first use.

    Outputs are projected on ``compared`` (the specification's outputs). With
    ``stutter``, the absent input (no signal of the machine present) gets its own cube
    with the stuttering move, and the transitions are restricted to the other symbols.
    """

    def __init__(self, machine: Machine, signals: Sequence[str],
                 compared: Iterable[str] | None = None):
        require_pure(machine, "refinement")
        self.machine = machine
        self.signals = tuple(signals)
        self.index = {s: i for i, s in enumerate(self.signals)}
        # Enumerated signals: every cube made here is closed (a present valued name
        # makes its mates absent), so that no cube holds a symbol with two values.
        self.exclusion = Exclusion(self.index)
        missing = [s for s in machine.inputs if s not in self.index]
        if missing:
            raise ValueError(f"signals {missing} of {machine.name} are not in the universe")
        self.states = machine.states
        self.state_index = {s: i for i, s in enumerate(self.states)}
        self.initial = tuple(dict.fromkeys(self.state_index[s] for s in machine.initial))
        self._keep = frozenset(machine.outputs if compared is None else compared)
        self._some_input = E.disj(*(E.Signal(s) for s in machine.inputs))
        # Transitions by source, in order; turned into guarded moves on first use.
        self._by_source: list[list[Transition]] = [[] for _ in self.states]
        for t in machine.transitions:
            self._by_source[self.state_index[t.source]].append(t)
        self._guarded: list[list[tuple[CubeGuard, Move]] | None] = [None] * len(self.states)
        self._pieces: list[tuple[Piece, ...] | None] = [None] * len(self.states)

    def guarded(self, state: int) -> list[tuple[CubeGuard, Move]]:
        """The moves of ``state`` with their compiled guards, in transition order (the
        stuttering move last)."""
        cached = self._guarded[state]
        if cached is not None:
            return cached
        out: list[tuple[CubeGuard, Move]] = []
        stutter = self.machine.stutter
        for t in self._by_source[state]:
            g = E.conj(t.guard, self._some_input) if stutter else t.guard
            move = Move(t.outputs & self._keep, self.state_index[t.target], t.outputs, t.line)
            out.append((CubeGuard.compile(g, self.index), move))
        if stutter:
            g = E.negate(self._some_input)
            out.append((CubeGuard.compile(g, self.index),
                        Move(frozenset(), state, frozenset(), None)))
        self._guarded[state] = out
        return out

    def pieces(self, state: int) -> tuple[Piece, ...]:
        """The partition of the input symbols by the moves enabled in ``state``.

        Found by splitting on one undecided signal at a time, only while some guard of
        the state is undecided, so a state whose guards read k signals gets at most 2^k
        cubes and usually far fewer; cubes where nothing is enabled are kept (they are
        where the state blocks).
        """
        cached = self._pieces[state]
        if cached is not None:
            return cached
        out: list[Piece] = []
        index = self.index
        guarded = self.guarded(state)
        add_present = self.exclusion.add_present

        def split(pos: int, neg: int, pending: list[int], enabled: list[int]) -> None:
            still: list[int] = []
            on = list(enabled)
            for k in pending:
                v = guarded[k][0].on(pos, neg, index)
                if v is None:
                    still.append(k)
                elif v:
                    on.append(k)
            if not still:
                # Moves in transition order, whatever order the splitting found them in.
                out.append(Piece(pos, neg, tuple(guarded[k][1] for k in sorted(on))))
                return
            free = guarded[still[0]][0].mask & ~(pos | neg)
            bit = free & -free
            split(pos | bit, add_present(bit, neg), still, on)
            split(pos, neg | bit, still, on)

        split(0, 0, list(range(len(guarded))), [])
        result = tuple(out)
        self._pieces[state] = result
        return result

    def symbol(self, pos: int) -> Symbol:
        """The input symbol with exactly the signals of ``pos`` present."""
        return frozenset(s for i, s in enumerate(self.signals) if pos >> i & 1)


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

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_check_result(self) -> CheckResult:
        return CheckResult(self.status, self.message, (), self.counterexample)


def spec_states_along(spec: Machine, behavior: Sequence[tuple[Symbol, Symbol]]) -> list[
        frozenset[str]]:
    """The specification's possible states before each reaction of ``behavior`` and after
    the last, by the plain simulator (an independent check of the cube engine).

    ``behavior`` is on the specification's signals: inputs outside its inputs are
    ignored (the specification does not read them).
    """
    current = frozenset(spec.initial)
    out = [current]
    keep = set(spec.inputs)
    for x, y in behavior:
        x = x & keep
        current = frozenset(r.target for s in current for r in reactions(spec, s, x)
                            if r.output == y)
        out.append(current)
    return out


def _names(states: Iterable[str]) -> str:
    return "{" + ", ".join(states) + "}"


def check_containment(impl: Machine, spec: Machine, max_pairs: int | None = None
                      ) -> ContainmentResult:
    """Whether every behavior of ``impl`` is a behavior of ``spec`` (after type refinement).

    Parameters
    ----------
    impl, spec
        Pure-signal machines (systems flattened to machines work alike).
    max_pairs
        Stop after exploring this many (state, subset) pairs: the verdict is ``unknown``.

    Raises
    ------
    UnsupportedMachine
        When either machine has variables.
    """
    require_pure(impl, "refinement")
    require_pure(spec, "refinement")
    mismatches = find_type_mismatches(impl, spec)
    if mismatches:
        return ContainmentResult(
            "fails", f"{impl.name} does not refine {spec.name} by type: "
            + "; ".join(mismatches), impl.name, spec.name, 0, tuple(mismatches))
    universe = spec.inputs
    it = CubeTable(impl, universe, spec.outputs)
    st = CubeTable(spec, universe)
    subset_id: dict[frozenset[int], int] = {}
    subsets: list[frozenset[int]] = []

    def intern(s: frozenset[int]) -> int:
        k = subset_id.get(s)
        if k is None:
            k = subset_id[s] = len(subsets)
            subsets.append(s)
        return k

    # node -> (parent node or -1, input cube pos, impl move); BFS order gives shortest.
    node_id: dict[tuple[int, int], int] = {}
    nodes: list[tuple[int, int]] = []
    parent: list[tuple[int, int, Move | None]] = []
    start = intern(frozenset(st.initial))
    # Per implementation state, the minimal specification sets reached so far.
    minimal: dict[int, list[frozenset[int]]] = {p0: [frozenset(st.initial)]
                                                for p0 in it.initial}
    queue: deque[int] = deque()
    for p0 in it.initial:
        key = (p0, start)
        if key not in node_id:
            node_id[key] = len(nodes)
            nodes.append(key)
            parent.append((-1, 0, None))
            queue.append(node_id[key])

    while queue:
        n = queue.popleft()
        p, sid = nodes[n]
        spec_set = subsets[sid]
        # Joint partition: the implementation's cubes refined by each spec state's cubes.
        joint: list[tuple[int, int, tuple[Move, ...], tuple[Piece, ...]]] = [
            (pc.pos, pc.neg, pc.moves, ()) for pc in it.pieces(p) if pc.moves]
        for s in sorted(spec_set):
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
                targets = by_out.get(m.output)
                if not targets:
                    return _failure(impl, spec, it, nodes, subsets, parent, n, pos, m,
                                    len(nodes))
                fs = frozenset(targets)
                # Subsumption (antichains): a larger set of specification states can
                # match whatever a smaller one can, so a pair whose set contains the set
                # of a pair already reached (no later in breadth-first order) adds no
                # behavior to check, and the shortest counterexample is kept. (Equal
                # sets are the pairs already reached.)
                chain = minimal.setdefault(m.target, [])
                if any(t <= fs for t in chain):
                    continue
                chain[:] = [t for t in chain if not fs <= t]
                chain.append(fs)
                key = (m.target, intern(fs))
                if max_pairs is not None and len(nodes) >= max_pairs:
                    return ContainmentResult(
                        "unknown", f"stopped after {len(nodes)} (state, subset) pairs "
                        f"(--max-states {max_pairs}) before an answer", impl.name, spec.name,
                        len(nodes))
                node_id[key] = len(nodes)
                nodes.append(key)
                parent.append((n, pos, m))
                queue.append(node_id[key])
    return ContainmentResult(
        "holds", f"every behavior of {impl.name} is a behavior of {spec.name} "
        f"({len(nodes)} (state, subset) pairs explored)", impl.name, spec.name, len(nodes))


def _failure(impl: Machine, spec: Machine, it: CubeTable, nodes: list[tuple[int, int]],
             subsets: list[frozenset[int]], parent: list[tuple[int, int, Move | None]],
             n: int, pos: int, move: Move, explored: int) -> ContainmentResult:
    # Walk the parent pointers back to an initial pair, then add the failing reaction.
    chain: list[tuple[int, int, Move]] = [(n, pos, move)]
    k = n
    while parent[k][0] >= 0:
        par, ppos, pmove = parent[k]
        assert pmove is not None
        chain.append((par, ppos, pmove))
        k = par
    chain.reverse()
    steps: list[Step] = []
    behavior: list[tuple[Symbol, Symbol]] = []
    impl_inputs = set(impl.inputs)
    for node, cube_pos, m in chain:
        x = it.symbol(cube_pos)
        state = it.states[nodes[node][0]]
        steps.append(Step(state, x & impl_inputs, m.full_output, (), m.line))
        behavior.append((x, m.output))
    trace = Trace(tuple(steps), it.states[move.target])
    before = tuple(spec.states[i] for i in sorted(subsets[nodes[n][1]]))
    # Replay: the implementation can do it, the specification cannot.
    reason = is_trace(impl, trace) or _invalid_symbol(behavior)
    if reason is not None:
        raise AssertionError(f"refinement counterexample does not replay on {impl.name}: "
                             f"{reason}")
    along = spec_states_along(spec, behavior)
    if along[-1] or not along[-2] or set(along[-2]) != set(before):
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
    return ContainmentResult("fails", message, impl.name, spec.name, explored, (), trace,
                             tuple(behavior), i, before)


def _invalid_symbol(behavior: Sequence[tuple[Symbol, Symbol]]) -> str | None:
    """Why a behavior is not one at all: an input symbol with two values of a signal."""
    for i, (x, _y) in enumerate(behavior):
        if not is_valid_symbol(x):
            return f"step {i}: {sorted(x)} gives one enumerated signal two values"
    return None


def check_refines(impl: Machine, spec: Machine, max_pairs: int | None = None) -> CheckResult:
    """``check refines SPEC`` in the block of ``impl``: type refinement, then containment."""
    return check_containment(impl, spec, max_pairs).to_check_result()


__all__ = [
    "ContainmentResult",
    "CubeGuard",
    "CubeTable",
    "Move",
    "Piece",
    "UnsupportedMachine",
    "check_containment",
    "check_refines",
    "eval_on_cube",
    "find_type_mismatches",
    "require_pure",
    "spec_states_along",
]
