"""PDR/IC3 over z3, with localization abstraction: unbounded proofs of invariants.

Aaron Bradley's IC3 (as in Eén, Mishchenko and Brayton's PDR) written here on the
transition relation of :class:`fsmcheck.compile.z3system.Encoding`, with z3 as the oracle
for the relative-induction queries:

- A cube is a conjunction of bound literals over the state's finite-domain constants:
  ``x >= v`` and ``x <= v`` for an integer (a mode is the integer index of a state),
  ``b`` or ``!b`` for a boolean.
- A blocked cube is shrunk by the unsat core of its relative-induction query at the
  highest frame that blocks it, then generalised by dropping literals one at a time
  (MIC); predecessors are lifted (every state of the lifted cube takes the same
  reaction into the obligation).
- Frames are per-level lemma lists (a lemma at level ``i`` holds in ``F_1 .. F_i``);
  when a level empties after propagation, the lemmas above it are an invariant.

IC3 runs on an *abstraction*: only some state constants are kept (at first those the
property reads); the others are treated as inputs, free at every step. When the
abstract system reaches a bad state in ``d`` reactions, the concrete system is unrolled
``d`` reactions (BMC) with one activation literal per constant: a concrete path is a
real violation, else the unsat core names the constants to keep next (proof-based
abstraction, McMillan and Amla), shrunk greedily twice (dropping the constants with the
most values first, then those with the fewest first) and the two results united: when
either of two constants refutes the path, the one the proof needs is kept. Variables the
property does not depend on (timers, counters) then never enter the proof.

Nothing here is trusted: the final invariant is checked on the *concrete* system with a
fresh solver (``init => Inv``, ``Inv & T => Inv'``, ``Inv => !bad``, :func:`verify`)
before :func:`prove` says ``unreachable``; a reachable bad state only gives a depth,
and the caller builds the trace by BMC and replays it through the simulator.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.model.expr import InState
>>> from fsmcheck.compile.z3system import Encoding
>>> enc = Encoding(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
>>> bad = lambda s, x, t: enc.prop(InState("nowhere"), s, None)
>>> prove(enc, bad, None)[0]
'unreachable'
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import z3

from .z3system import Encoding, Frame, Reaction

Literal = tuple[int, str, int]  # (state constant, "ge" | "le" | "b", bound or 0/1)
Cube = tuple[Literal, ...]
Bad = Callable[[Frame, Reaction, Frame], Any]


class _Timeout(Exception):
    """A limit ended the proof: ``limit`` is ``timeout`` or what ``stop`` returned."""

    def __init__(self, limit: str = "timeout"):
        super().__init__(limit)
        self.limit = limit


class _Found(Exception):
    def __init__(self, depth: int):
        super().__init__(depth)
        self.depth = depth


class _Clock:
    def __init__(self, deadline: float | None, stop: Callable[[], str | None] | None = None):
        self.deadline = deadline
        self.stop = stop
        self.queries = 0

    def check(self, sol: Any, *assumptions: Any) -> Any:
        limit = self.stop() if self.stop is not None else None
        if limit is not None:
            raise _Timeout(limit)
        if self.deadline is not None:
            left = self.deadline - time.monotonic()
            if left <= 0:
                raise _Timeout
            sol.set(timeout=max(1, int(left * 1000)))
        self.queries += 1
        r = sol.check(*assumptions)
        if r == z3.unknown:
            raise _Timeout
        return r


def _lit(lit: Literal, vs: Sequence[Any]) -> Any:
    i, kind, v = lit
    if kind == "ge":
        return vs[i] >= v
    if kind == "le":
        return vs[i] <= v
    return vs[i] if v else z3.Not(vs[i])


def _cube(cube: Iterable[Literal], vs: Sequence[Any]) -> Any:
    return z3.And([_lit(c, vs) for c in cube])


def _in_range(dom: tuple[int, int] | None, term: Any) -> Any:
    return z3.BoolVal(True) if dom is None else z3.And(term >= dom[0], term <= dom[1])


def invariant_formula(lemmas: Iterable[Cube], vs: Sequence[Any]) -> Any:
    """The conjunction of the lemmas' clauses (each lemma is a blocked cube)."""
    return z3.And([z3.Not(_cube(c, vs)) for c in lemmas])


def verify(enc: Encoding, bad: Bad, lemmas: Sequence[Cube], clock: _Clock) -> bool:
    """Whether the lemmas form an inductive invariant of the concrete system that
    excludes ``bad``: ``init => Inv``, ``Inv & T => Inv'`` and ``Inv => !bad``, each
    decided by a fresh solver."""
    s, x, t = enc.frame("v!s"), enc.reaction("v!x"), enc.frame("v!t")
    inv_s = invariant_formula(lemmas, s.flat())
    inv_t = invariant_formula(lemmas, t.flat())
    obligations = [
        z3.And(enc.init(s), enc.valid(s), z3.Not(inv_s)),
        z3.And(enc.valid(s), inv_s, enc.step(s, x, t), z3.Not(inv_t)),
        z3.And(enc.valid(s), inv_s, bad(s, x, t)),
    ]
    for formula in obligations:
        sol = z3.Solver()
        sol.add(formula)
        if clock.check(sol) != z3.unsat:
            return False
    return True


def _constants(formula: Any) -> set[str]:
    """The names of the uninterpreted constants in ``formula``."""
    out: set[str] = set()
    seen: set[int] = set()
    todo = [formula]
    while todo:
        e = todo.pop()
        if e.get_id() in seen:
            continue
        seen.add(e.get_id())
        if z3.is_const(e) and e.decl().kind() == z3.Z3_OP_UNINTERPRETED:
            out.add(e.decl().name())
        todo.extend(e.children())
    return out


def _value_lits(i: int, u: int, dom: tuple[int, int] | None) -> list[Literal]:
    """``x_i == u`` as bound literals."""
    if dom is None:
        return [(i, "b", u)]
    return ([(i, "ge", u)] if u > dom[0] else []) + ([(i, "le", u)] if u < dom[1] else [])


SHORT_DEPTH = 8  # abstract paths this short are looked for by BMC before IC3 runs
MAX_CANDIDATES = 40_000  # Houdini: pairs of values considered at most
MAX_VALUES = 64  # Houdini: constants with more values are left out of the candidates


def _value(model: Any, term: Any) -> int:
    v = model.eval(term, model_completion=True)
    return (1 if z3.is_true(v) else 0) if z3.is_bool(v) else int(v.as_long())


def _abstract_step(enc: Encoding, s: Frame, x: Reaction, t: Frame,
                   visible: Iterable[int]) -> Any:
    """A reaction of the abstraction: the constants not ``visible`` are free in ``t``."""
    domains = enc.domains()
    tv, nv = t.flat(), enc.successor(s, x).flat()
    return z3.And(enc.valid(s), enc.react(s, x), enc.valid(t),
                  *(z3.And(tv[i] == nv[i], _in_range(domains[i], nv[i]))
                    for i in sorted(visible)))


def _short_violation(enc: Encoding, bad: Bad, clock: _Clock, visible: frozenset[int],
                     depth: int) -> int | None:
    """The length of a shortest path of the abstraction to ``bad``, if at most
    ``depth`` (BMC on the abstraction)."""
    parts = enc.init_parts(frame := enc.frame("a!s0"))
    sol = z3.Solver()
    sol.add(enc.valid(frame), *(parts[i] for i in sorted(visible)))
    for d in range(depth + 1):
        sol.push()
        sol.add(bad(frame, enc.reaction(f"a!bx{d}"), enc.frame(f"a!bt{d}")))
        r = clock.check(sol)
        sol.pop()
        if r == z3.sat:
            return d
        t = enc.frame(f"a!s{d + 1}")
        sol.add(_abstract_step(enc, frame, enc.reaction(f"a!x{d}"), t, visible))
        frame = t
    return None


def houdini(enc: Encoding, clock: _Clock, visible: Iterable[int],
            samples: Sequence[Sequence[int]]) -> list[Cube]:
    """The largest inductive set (on the abstraction keeping ``visible``) of clauses
    ``!(x == u && y == w)`` over pairs of kept constants with few values: candidates
    that hold initially and in every sampled reachable state, then Houdini (drop the
    candidates some successor of a state satisfying all of them violates, until none
    does). Every clause returned is an invariant of the abstraction, hence of the
    system."""
    domains = enc.domains()
    initial = enc.initial_values()

    def values(i: int) -> range:
        dom = domains[i]
        return range(2) if dom is None else range(dom[0], dom[1] + 1)

    consts = [i for i in sorted(visible) if len(values(i)) <= MAX_VALUES]
    cands = {(a, u, b, w) for a, b in itertools.combinations(consts, 2)
             for u in values(a) for w in values(b)
             if not (u in initial[a] and w in initial[b])}
    if not cands or len(cands) > MAX_CANDIDATES:
        return []
    for state in samples:
        cands -= {(a, state[a], b, state[b]) for a, b in itertools.combinations(consts, 2)}
    s, x, t = enc.frame("h!s"), enc.reaction("h!x"), enc.frame("h!t")
    sv, tv, nv = s.flat(), t.flat(), enc.successor(s, x).flat()
    sol = z3.Solver()
    sol.add(enc.valid(s), enc.react(s, x), enc.valid(t),
            *(tv[i] == nv[i] for i in sorted(visible)))
    sel, hit = {}, {}
    for k, c in enumerate(sorted(cands)):
        a, u, b, w = c
        sel[c], hit[c] = z3.Bool(f"h!sel{k}"), z3.Bool(f"h!hit{k}")
        sol.add(z3.Implies(sel[c], z3.Or(sv[a] != u, sv[b] != w)),
                hit[c] == z3.And(tv[a] == u, tv[b] == w))
    while cands:
        sol.push()
        sol.add(z3.Or([hit[c] for c in cands]))
        r = clock.check(sol, *(sel[c] for c in cands))
        if r == z3.unsat:
            sol.pop()
            break
        model = sol.model()
        sol.pop()
        after = {i: _value(model, tv[i]) for i in consts}
        cands = {c for c in cands if not (after[c[0]] == c[1] and after[c[2]] == c[3])}
    return [(*_value_lits(a, u, domains[a]), *_value_lits(b, w, domains[b]))
            for a, u, b, w in sorted(cands)]


class _Ic3:
    """IC3 on the abstraction that keeps the state constants ``visible``, with the
    invariants ``known`` (of the abstraction) in every frame."""

    def __init__(self, enc: Encoding, bad: Bad, clock: _Clock, visible: frozenset[int],
                 known: Sequence[Cube] = ()):
        self.enc = enc
        self.clock = clock
        self.visible = sorted(visible)
        self.s, self.x, self.t = enc.frame("p!s"), enc.reaction("p!x"), enc.frame("p!t")
        self.sv, self.tv = self.s.flat(), self.t.flat()
        self.domains = enc.domains()
        self.nv = enc.successor(self.s, self.x).flat()
        self.next = self._frame_of(self.nv)
        self.react = enc.react(self.s, self.x)
        # the abstraction: hidden constants are inputs, free at every step
        self.free = [v for i, v in enumerate(self.sv) if i not in visible]
        self.trans = z3.And(enc.valid(self.s), self.react, enc.valid(self.t),
                            *(z3.And(self.tv[i] == self.nv[i],
                                     _in_range(self.domains[i], self.nv[i]))
                              for i in self.visible))
        self.bad = z3.And(enc.valid(self.s), bad(self.s, self.x, self.t))
        self.bad_next = z3.And(enc.valid(self.s), bad(self.s, self.x, self.next))
        parts = enc.init_parts(self.s)
        self.init = z3.And(enc.valid(self.s), *(parts[i] for i in self.visible))
        self.use_trans = z3.Bool("p!T")
        self.known = list(known)
        self.background = invariant_formula(self.known, self.sv)
        self.levels: list[list[Cube]] = [[]]  # levels[i]: lemmas of F_1 .. F_i
        self.solvers: list[Any] = [self._frame_solver(self.init)]
        self.defined: list[set[tuple[Literal, bool]]] = [set()]
        self.init_solver = z3.Solver()
        self.init_solver.add(self.init)
        self.lift_solver = z3.Solver()
        self.lift_solver.add(self.enc.valid(self.s))
        self.lift_defined: set[tuple[Literal, bool]] = set()
        self.proxies: dict[tuple[Literal, bool], Any] = {}

    def _frame_of(self, flat: list[Any]) -> Frame:
        n = len(self.s.modes)
        it = iter(flat[n:])
        return Frame(tuple(flat[:n]), tuple({k: next(it) for k in vs} for vs in self.s.vars))

    # -- solvers -----------------------------------------------------------------------

    def _frame_solver(self, base: Any) -> Any:
        sol = z3.Solver()
        sol.add(base, self.background, z3.Implies(self.use_trans, self.trans))
        return sol

    def _proxy(self, lit: Literal, primed: bool) -> Any:
        key = (lit, primed)
        if key not in self.proxies:
            tag = "t" if primed else "s"
            self.proxies[key] = z3.Bool(f"p!{tag}!{lit[0]}!{lit[1]}!{lit[2]}")
        return self.proxies[key]

    def _define(self, sol: Any, defined: set[tuple[Literal, bool]], lits: Iterable[Literal],
                primed: bool) -> list[Any]:
        out = []
        for lit in lits:
            p = self._proxy(lit, primed)
            if (lit, primed) not in defined:
                sol.add(p == _lit(lit, self.tv if primed else self.sv))
                defined.add((lit, primed))
            out.append(p)
        return out

    # -- cubes -------------------------------------------------------------------------

    def _state_cube(self, model: Any) -> Cube:
        out: list[Literal] = []
        for i in self.visible:
            value = model.eval(self.sv[i], model_completion=True)
            dom = self.domains[i]
            if dom is None:
                out.append((i, "b", 1 if z3.is_true(value) else 0))
                continue
            n = value.as_long()
            if n > dom[0]:
                out.append((i, "ge", n))
            if n < dom[1]:
                out.append((i, "le", n))
        return tuple(out)

    def _meets_init(self, cube: Cube) -> bool:
        return bool(self.clock.check(self.init_solver, _cube(cube, self.sv)) == z3.sat)

    def _lift(self, cube: Cube, model: Any, target: Any) -> Cube:
        """A sub-cube of ``cube`` (a predecessor from ``model``) all of whose states,
        with the model's reaction and hidden constants, satisfy ``target``."""
        fixed = [v == model.eval(v, model_completion=True)
                 for v in [*self.x.signals.values(), *self.x.choices, *self.free]]
        proxies = self._define(self.lift_solver, self.lift_defined, cube, False)
        self.lift_solver.push()
        self.lift_solver.add(*fixed, z3.Not(target))
        r = self.clock.check(self.lift_solver, *proxies)
        core = set(map(str, self.lift_solver.unsat_core())) if r == z3.unsat else None
        self.lift_solver.pop()
        if core is None:
            return cube
        return tuple(lit for lit, p in zip(cube, proxies, strict=True) if str(p) in core)

    def _succ_in(self, cube: Cube) -> Any:
        """The reaction is taken and lands (on the kept constants) in ``cube``."""
        return z3.And(self.react, _cube(cube, self.nv),
                      *(_in_range(self.domains[i], self.nv[i]) for i in self.visible))

    # -- relative induction --------------------------------------------------------------

    def _blocked(self, cube: Cube, i: int) -> tuple[bool, Any]:
        """Whether ``F_{i-1} & !cube & T & cube'`` is unsatisfiable: (True, the smaller
        cube of the core) or (False, the model)."""
        sol, defined = self.solvers[i - 1], self.defined[i - 1]
        proxies = self._define(sol, defined, cube, True)
        sol.push()
        sol.add(z3.Not(_cube(cube, self.sv)))
        r = self.clock.check(sol, self.use_trans, *proxies)
        if r == z3.sat:
            model = sol.model()
            sol.pop()
            return False, model
        core = set(map(str, sol.unsat_core()))
        sol.pop()
        return True, tuple(lit for lit, p in zip(cube, proxies, strict=True)
                           if str(p) in core)

    def _keep_out_of_init(self, small: Cube, whole: Cube) -> Cube:
        """``small`` (a sub-cube of ``whole``) with literals of ``whole`` added back until
        it excludes the initial states (``whole`` does)."""
        out = list(small)
        for lit in whole:
            if not self._meets_init(tuple(out)):
                break
            if lit not in out:
                out.append(lit)
        return tuple(sorted(out))

    def _generalise(self, cube: Cube, core: Cube, i: int) -> Cube:
        c = self._keep_out_of_init(core, cube)
        for lit in list(c):
            if lit not in c:
                continue
            cand = tuple(x for x in c if x != lit)
            if not cand or self._meets_init(cand):
                continue
            ok, smaller = self._blocked(cand, i)
            if ok:
                c = self._keep_out_of_init(smaller, cand)
        return c

    def _subsumed(self, cube: Cube, i: int) -> bool:
        have = set(cube)
        return any(set(lemma) <= have for level in self.levels[i:] for lemma in level)

    def _add(self, cube: Cube, level: int) -> None:
        self.levels[level].append(cube)
        clause = z3.Not(_cube(cube, self.sv))
        for j in range(1, level + 1):
            self.solvers[j].add(clause)

    def _new_frame(self) -> None:
        self.levels.append([])
        self.solvers.append(self._frame_solver(z3.BoolVal(True)))
        self.defined.append(set())

    # -- the algorithm -----------------------------------------------------------------

    def _block(self, cube: Cube, k: int) -> None:
        """Block the bad cube at level ``k`` (raises :class:`_Found` with the depth of
        an abstract path when it is reachable)."""
        counter = itertools.count()
        queue: list[tuple[int, int, int, Cube]] = [(k, 0, next(counter), cube)]
        while queue:
            i, depth, _, c = heapq.heappop(queue)
            if self._subsumed(c, i):
                continue
            if self._meets_init(c):
                raise _Found(depth)
            ok, result = self._blocked(c, i)
            if ok:
                j = i  # generalise at the highest level that blocks c: less over-fitting
                while j < k:
                    higher, core = self._blocked(c, j + 1)
                    if not higher:
                        break
                    j, result = j + 1, core
                self._add(self._generalise(c, result, j), j)
                if j < k:
                    heapq.heappush(queue, (j + 1, depth, next(counter), c))
            else:
                pred = self._lift(self._state_cube(result), result, self._succ_in(c))
                heapq.heappush(queue, (i - 1, depth + 1, next(counter), pred))
                heapq.heappush(queue, (i, depth, next(counter), c))

    def _bad_cube(self, k: int) -> Cube | None:
        sol = self.solvers[k]
        sol.push()
        sol.add(self.bad)
        r = self.clock.check(sol)
        model = sol.model() if r == z3.sat else None
        sol.pop()
        if model is None:
            return None
        return self._lift(self._state_cube(model), model, self.bad_next)

    def _propagate(self, k: int) -> list[Cube] | None:
        """Push lemmas forward up to level ``k``; the invariant when a level empties."""
        for i in range(1, k):
            for cube in list(self.levels[i]):
                if self._blocked(cube, i + 1)[0]:
                    self.levels[i].remove(cube)
                    self.levels[i + 1].append(cube)
                    self.solvers[i + 1].add(z3.Not(_cube(cube, self.sv)))
            if not self.levels[i]:
                return [*self.known, *(c for level in self.levels[i + 1:] for c in level)]
        return None

    def run(self) -> tuple[list[Cube] | None, int]:
        """(the invariant, the frame) or (None, the depth of an abstract violation)."""
        init_bad = z3.Solver()
        init_bad.add(self.init, self.bad)
        if self.clock.check(init_bad) == z3.sat:
            return None, 0
        self._new_frame()
        k = 1
        while True:
            while (cube := self._bad_cube(k)) is not None:
                try:
                    self._block(cube, k)
                except _Found as found:
                    return None, found.depth
            self._new_frame()
            k += 1
            inv = self._propagate(k)
            if inv is not None:
                return inv, k


def _concretise(enc: Encoding, bad: Bad, depth: int, clock: _Clock,
                visible: frozenset[int]) -> set[int] | None:
    """None when the concrete system reaches ``bad`` in ``depth`` reactions, else the
    constants (indices in :meth:`Frame.flat`) whose constraints refute that: a small
    superset of ``visible``."""
    n = len(enc.domains())
    acts = [z3.Bool(f"c!act{i}") for i in range(n)]
    frames = [enc.frame(f"c!s{d}") for d in range(depth + 1)]
    sol = z3.Solver()
    sol.add(enc.valid(frames[0]))
    sol.add(*(z3.Implies(a, part) for a, part in zip(acts, enc.init_parts(frames[0]),
                                                      strict=True)))
    for d in range(depth):
        x = enc.reaction(f"c!x{d}")
        t = frames[d + 1]
        sol.add(enc.react(frames[d], x), enc.valid(t))
        nxt = enc.successor(frames[d], x).flat()
        sol.add(*(z3.Implies(a, v == e) for a, v, e in zip(acts, t.flat(), nxt, strict=True)))
    sol.add(bad(frames[depth], enc.reaction("c!bx"), enc.frame("c!bt")))
    if clock.check(sol, *acts) == z3.sat:
        return None
    core = {str(a) for a in sol.unsat_core()}
    refuting = visible | {i for i in range(n) if str(acts[i]) in core}
    domains = enc.domains()

    def size(i: int) -> int:
        dom = domains[i]
        return 2 if dom is None else dom[1] - dom[0] + 1

    def shrink(most_values_first: bool) -> set[int]:
        # drop whole classes of constants with as many values (in the given order of
        # sizes), else one at a time, while the path stays refuted
        keep = set(refuting)
        order = sorted(keep - visible, key=lambda i: (-size(i) if most_values_first
                                                      else size(i), i))
        for _, group in itertools.groupby(order, key=size):
            members = set(group)
            if clock.check(sol, *(acts[i] for i in keep - members)) == z3.unsat:
                keep -= members
                continue
            for i in sorted(members):
                if clock.check(sol, *(acts[j] for j in keep - {i})) == z3.unsat:
                    keep.discard(i)
        return keep

    # A path is often refuted by either of two constants (a scheduler's turn, or its
    # phase or counter); which one a single greedy pass keeps depends on the order
    # alone, and the wrong one can leave IC3 counting. Keep what either order needs.
    return shrink(True) | shrink(False)


def prove(enc: Encoding, bad: Bad, deadline: float | None, focus: Bad | None = None,
          samples: Sequence[Sequence[int]] = (),
          stop: Callable[[], str | None] | None = None) -> tuple[str, str]:
    """Whether a state satisfying ``bad`` is reachable: ``("unreachable", how)`` once the
    invariant is verified, ``("reachable", depth)`` with the number of reactions to a
    bad state, or ``("unknown", reason)``. The first abstraction keeps the constants
    that ``focus`` (by default ``bad``) reads; ``samples`` are reachable states (values
    of :meth:`Frame.flat`) that rule out candidate invariants cheaply. ``stop``, asked
    before every query, names a limit reached (the caller's memory limit, say), or
    None: the verdict is then ``(limit, what was done)``, as at the ``deadline``
    (``("timeout", ...)``)."""
    clock = _Clock(deadline, stop)
    s, x, t = enc.frame("f!s"), enc.reaction("f!x"), enc.frame("f!t")
    names = {str(v): i for i, v in enumerate(s.flat())}
    everything = frozenset(range(len(names)))
    visible = frozenset(names[c] for c in _constants((focus or bad)(s, x, t)) if c in names)
    rounds = 0
    try:
        while True:
            rounds += 1
            short = _short_violation(enc, bad, clock, visible, SHORT_DEPTH)
            invariant: list[Cube] | None = None
            if short is not None:
                depth = short
            else:
                known = houdini(enc, clock, visible, samples)
                invariant, depth = _Ic3(enc, bad, clock, visible, known).run()
            if invariant is not None:
                if not verify(enc, bad, invariant, clock):
                    return "unknown", "the invariant found by IC3 did not verify " \
                                      "(internal error)"
                return "unreachable", (
                    f"IC3, an inductive invariant of {len(invariant)} clauses over "
                    f"{len(visible)} of {len(everything)} state constants, frame {depth}, "
                    f"{rounds} abstraction(s), {clock.queries:,} queries; verified")
            if visible == everything:
                return "reachable", str(depth)
            needed = _concretise(enc, bad, depth, clock, visible)
            if needed is None:
                return "reachable", str(depth)
            visible = visible | needed if not needed <= visible else everything
    except _Timeout as limit:
        return limit.limit, f"after {clock.queries:,} queries, {rounds} abstraction(s)"
