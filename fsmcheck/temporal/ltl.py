"""LTL model checking: simplification, a tableau to a generalised Büchi automaton, the
product with a state space built on the fly, and an SCC-based emptiness check.

A run of a machine or system is the sequence of its reactions; position ``i`` is
reaction ``i`` (the state and variables before it, the signals present in it), as for
invariants. A formula holds when every infinite run (every fair one, with fairness)
satisfies it. Runs that stop (a state without a reaction) are finite and are not runs
in this sense; the result says when the model has such states.

The negation of the formula, simplified in negation normal form, is translated by the
tableau of Gerth, Peled, Vardi and Wolper (1995) into a generalised Büchi automaton
whose nodes carry the literals that must hold at their position. The product with the
state space reads the literals on each reaction; Couvreur's (1999) SCC algorithm finds an
accepting strongly connected component on the fly, in time linear in the product. A
violation is a lasso (stem, then a cycle that meets every acceptance set and fairness
guard); when the negation is a co-safety formula (a safety property was violated), the
shortest bad prefix is reported instead: every continuation of it violates the property.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.temporal.ltl_syntax import parse
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> check_ltl(light, parse("G (sigY -> X (sigY || sigR))")).status
'holds'
>>> r = check_ltl(light, parse("G F sigG"))
>>> r.status, r.counterexample.loop_start
('fails', 1)
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from ..analyses.statespace import Subject, env_of, replayed, state_map, step_of
from ..engine.model import Edge, StateSpace
from ..engine.predicate import compile_guard
from ..engine.search import Limits, current_limits
from ..model import expr as E
from ..model.trace import Blocked, Trace
from ..results import CheckResult
from .fairness import Fairness
from .ltl_syntax import (
    FALSE,
    TRUE,
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Next,
    Not,
    Or,
    Quantified,
    Release,
    Until,
    WeakUntil,
    atoms,
    to_string,
)

# -- negation normal form and simplification -------------------------------------------


def nnf(f: Formula, negated: bool = False) -> Formula:
    """``f`` (or ``!f``) with negations on atoms only, over ``&& || X U R``.

    >>> from fsmcheck.temporal.ltl_syntax import parse
    >>> to_string(nnf(parse("!G (p -> F q)")))
    'true U (p && false R !q)'
    """
    if isinstance(f, Atom):
        if isinstance(f.expr, E.Const):
            return FALSE if f.expr.value == negated else TRUE
        return Not(f) if negated else f
    if isinstance(f, Not):
        return nnf(f.arg, not negated)
    if isinstance(f, And):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Or(a, b) if negated else And(a, b)
    if isinstance(f, Or):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return And(a, b) if negated else Or(a, b)
    if isinstance(f, Implies):
        return nnf(Or(Not(f.left), f.right), negated)
    if isinstance(f, Iff):
        return nnf(Or(And(f.left, f.right), And(Not(f.left), Not(f.right))), negated)
    if isinstance(f, Next):
        return Next(nnf(f.arg, negated))
    if isinstance(f, Always):  # G a = false R a
        return Until(TRUE, nnf(f.arg, True)) if negated else Release(FALSE, nnf(f.arg))
    if isinstance(f, Eventually):  # F a = true U a
        return Release(FALSE, nnf(f.arg, True)) if negated else Until(TRUE, nnf(f.arg))
    if isinstance(f, Until):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Release(a, b) if negated else Until(a, b)
    if isinstance(f, Release):
        a, b = nnf(f.left, negated), nnf(f.right, negated)
        return Until(a, b) if negated else Release(a, b)
    if isinstance(f, WeakUntil):  # a W b = b R (a || b)
        return nnf(Release(f.right, Or(f.left, f.right)), negated)
    if isinstance(f, Quantified):
        raise ValueError(f"'{to_string(f)}' is CTL, not LTL")
    raise TypeError(f"not a formula: {f!r}")


def simplify(f: Formula) -> Formula:
    """``f`` in negation normal form, with constants folded and redundant operators
    removed (``F F a = F a``, ``G G a = G a``, ``a && a = a``, ``a && !a = false``...).

    >>> from fsmcheck.temporal.ltl_syntax import parse
    >>> to_string(simplify(parse("F F (p && true) || false")))
    'true U p'
    >>> to_string(simplify(parse("X (p && !p) || G true")))
    'true'
    """
    return _simplify(nnf(f))


def _negation(f: Formula) -> Formula:
    return f.arg if isinstance(f, Not) else Not(f)


def _simplify(f: Formula) -> Formula:
    if isinstance(f, (Atom, Not)):
        return f
    if isinstance(f, And):
        a, b = _simplify(f.left), _simplify(f.right)
        if a == FALSE or b == FALSE or a == _negation(b):
            return FALSE
        if a in (TRUE, b):
            return b
        if b == TRUE:
            return a
        return And(a, b)
    if isinstance(f, Or):
        a, b = _simplify(f.left), _simplify(f.right)
        if a == TRUE or b == TRUE or a == _negation(b):
            return TRUE
        if a in (FALSE, b):
            return b
        if b == FALSE:
            return a
        return Or(a, b)
    if isinstance(f, Next):
        a = _simplify(f.arg)
        return a if a in (TRUE, FALSE) else Next(a)
    if isinstance(f, Until):
        a, b = _simplify(f.left), _simplify(f.right)
        if b in (TRUE, FALSE) or a in (FALSE, b):
            return b
        if a == TRUE and isinstance(b, Until) and b.left == TRUE:
            return b  # F F x = F x
        return Until(a, b)
    if isinstance(f, Release):
        a, b = _simplify(f.left), _simplify(f.right)
        if b in (TRUE, FALSE) or a in (TRUE, b):
            return b
        if a == FALSE and isinstance(b, Release) and b.left == FALSE:
            return b  # G G x = G x
        return Release(a, b)
    raise TypeError(f"not in negation normal form: {f!r}")


def is_cosafe(f: Formula) -> bool:
    """Whether the NNF formula ``f`` uses only ``X U && ||`` (a co-safety formula: every
    run that satisfies it has a finite prefix all of whose continuations do)."""
    if isinstance(f, (Atom, Not)):
        return True
    if isinstance(f, Release):
        return False
    if isinstance(f, (And, Or, Until)):
        return is_cosafe(f.left) and is_cosafe(f.right)
    if isinstance(f, Next):
        return is_cosafe(f.arg)
    return False


# -- the tableau -----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Buchi:
    """A generalised Büchi automaton with literals on its nodes.

    A run visits a node at each position; the position must satisfy the node's literals
    (atoms by index in ``atoms``: ``positive`` present, ``negative`` absent). It is
    accepting when, for every acceptance set ``k``, it visits infinitely often nodes
    whose ``accepting`` mask has bit ``k``. ``sinks`` are nodes after which nothing is
    required (their successors are unconstrained and accepting).
    """

    atoms: tuple[E.Expr, ...]
    positive: tuple[int, ...]  # bit masks over atoms
    negative: tuple[int, ...]
    successors: tuple[tuple[int, ...], ...]
    initial: tuple[int, ...]
    accepting: tuple[int, ...]
    sets: int
    sinks: frozenset[int]

    @property
    def size(self) -> int:
        return len(self.positive)


_INIT = -1


def to_buchi(f: Formula, extra_atoms: tuple[E.Expr, ...] = ()) -> Buchi:
    """The tableau automaton of ``f`` (an LTL formula; simplified first): it accepts
    exactly the runs that satisfy ``f``.

    ``extra_atoms`` are numbered after the formula's own (fairness guards read them).

    >>> from fsmcheck.temporal.ltl_syntax import parse
    >>> b = to_buchi(parse("F p"))
    >>> b.size, b.sets
    (3, 1)
    """
    g = simplify(f)
    atom_list = list(dict.fromkeys([*atoms(g), *extra_atoms]))
    untils = list(dict.fromkeys(h for h in _subformulas(g) if isinstance(h, Until)))
    keys: dict[tuple[frozenset[Formula], frozenset[Formula]], int] = {}
    olds: list[frozenset[Formula]] = []
    nexts: list[frozenset[Formula]] = []
    incoming: list[set[int]] = []
    # (incoming, formulas still to process, old, next), processed depth first
    stack: list[tuple[frozenset[int], tuple[Formula, ...], frozenset[Formula],
                      tuple[Formula, ...]]] = [(frozenset({_INIT}), (g,), frozenset(), ())]
    while stack:
        inc, new, old, nxt = stack.pop()
        if not new:
            key = (old, frozenset(nxt))
            if key in keys:
                incoming[keys[key]] |= inc
                continue
            n = len(olds)
            keys[key] = n
            olds.append(old)
            nexts.append(frozenset(nxt))
            incoming.append(set(inc))
            stack.append((frozenset({n}), nxt, frozenset(), ()))
            continue
        eta, rest = new[-1], new[:-1]
        if eta in old:
            stack.append((inc, rest, old, nxt))
            continue
        old2 = old | {eta}
        if isinstance(eta, (Atom, Not)):
            if eta == FALSE or _negation(eta) in old:
                continue  # contradiction: this node cannot exist
            stack.append((inc, rest, old2, nxt))
        elif isinstance(eta, And):
            stack.append((inc, _add(rest, (eta.right, eta.left), old2), old2, nxt))
        elif isinstance(eta, Next):
            stack.append((inc, rest, old2, _add(nxt, (eta.arg,), frozenset())))
        elif isinstance(eta, (Or, Until, Release)):
            first: tuple[Formula, ...]
            first_next: tuple[Formula, ...]
            second: tuple[Formula, ...]
            if isinstance(eta, Or):
                first, first_next, second = (eta.left,), (), (eta.right,)
            elif isinstance(eta, Until):  # a U b = b || (a && X (a U b))
                first, first_next, second = (eta.left,), (eta,), (eta.right,)
            else:  # a R b = (a && b) || (b && X (a R b))
                first, first_next, second = (eta.right,), (eta,), (eta.right, eta.left)
            # Pushed second so that it is expanded first: the branch that fulfils an
            # obligation now gets the smaller node numbers.
            stack.append((inc, _add(rest, first, old2), old2,
                          _add(nxt, first_next, frozenset())))
            stack.append((inc, _add(rest, second, old2), old2, nxt))
        else:
            raise TypeError(f"not in negation normal form: {eta!r}")
    index = {a: i for i, a in enumerate(atom_list)}
    positive, negative, accepting = [], [], []
    succ: list[list[int]] = [[] for _ in olds]
    initial = []
    for n, old in enumerate(olds):
        pos = neg = 0
        for h in old:
            if isinstance(h, Atom) and not isinstance(h.expr, E.Const):
                pos |= 1 << index[h.expr]
            elif isinstance(h, Not):
                assert isinstance(h.arg, Atom)
                neg |= 1 << index[h.arg.expr]
        positive.append(pos)
        negative.append(neg)
        acc = 0
        for k, u in enumerate(untils):
            assert isinstance(u, Until)
            if u not in old or u.right in old:
                acc |= 1 << k
        accepting.append(acc)
        for i in sorted(incoming[n]):
            if i == _INIT:
                initial.append(n)
            else:
                succ[i].append(n)
    sinks = frozenset(n for n in range(len(olds))
                      if not nexts[n] and positive[n] == 0 and negative[n] == 0)
    return Buchi(tuple(atom_list), tuple(positive), tuple(negative),
                 tuple(tuple(s) for s in succ), tuple(initial), tuple(accepting),
                 len(untils), sinks)


def _add(items: tuple[Formula, ...], more: tuple[Formula, ...],
         old: frozenset[Formula]) -> tuple[Formula, ...]:
    out = list(items)
    for m in more:
        if m not in out and m not in old:
            out.append(m)
    return tuple(out)


def _subformulas(f: Formula) -> Iterator[Formula]:
    yield f
    if isinstance(f, (And, Or, Until, Release)):
        yield from _subformulas(f.left)
        yield from _subformulas(f.right)
    elif isinstance(f, (Not, Next)):
        yield from _subformulas(f.arg)


# -- the product and its emptiness -----------------------------------------------------


class _Product:
    """The product of a state space with a Büchi automaton, explored on demand.

    A product state ``code * nodes + q`` is at a position where the system is in
    ``code`` and the automaton in node ``q``; its successors are the reactions from
    ``code`` that satisfy ``q``'s literals, each followed by every successor node.
    """

    def __init__(self, space: StateSpace, buchi: Buchi, fairness: Fairness):
        self.space, self.buchi = space, buchi
        self.nq = buchi.size
        self.tests = [compile_guard(a, space) for a in buchi.atoms]
        index = {a: i for i, a in enumerate(buchi.atoms)}
        self.fair_bits = [1 << index[g] for g in fairness.guards]
        self.all = (1 << (buchi.sets + len(self.fair_bits))) - 1
        self.letters: dict[int, list[tuple[int, Edge]]] = {}
        self.succ: dict[int, list[tuple[int, int, Edge]]] = {}
        self.violation: tuple[int, Edge] | None = None
        self.deadlocks = 0

    def letters_of(self, code: int) -> list[tuple[int, Edge]]:
        """Each reaction from ``code`` with the mask of the atoms it satisfies."""
        out = self.letters.get(code)
        if out is not None:
            return out
        space = self.space
        codes = space.unpack(code)
        shown, visible = space.input_mask, space.visible_mask
        out = []
        for e in space.edges(code):
            bits = (e.value & e.care & shown) | (e.outputs & visible)
            mask = 0
            for k, t in enumerate(self.tests):
                if t(codes, bits):
                    mask |= 1 << k
            out.append((mask, e))
        if not out:
            self.deadlocks += 1
        self.letters[code] = out
        return out

    def initial(self) -> list[int]:
        return [c * self.nq + q for c in self.space.initial() for q in self.buchi.initial]

    def successors(self, key: int) -> list[tuple[int, int, Edge]]:
        """(acceptance mask, successor, reaction) from product state ``key``."""
        out = self.succ.get(key)
        if out is not None:
            return out
        code, q = divmod(key, self.nq)
        b = self.buchi
        pos, neg, nexts = b.positive[q], b.negative[q], b.successors[q]
        base = b.accepting[q]
        shift = b.sets
        out = []
        for mask, e in self.letters_of(code):
            if mask & pos != pos or mask & neg:
                continue
            if e.target is None:
                if self.violation is None:
                    self.violation = (key, e)
                continue
            acc = base
            for k, bit in enumerate(self.fair_bits):
                if mask & bit:
                    acc |= 1 << (shift + k)
            t = e.target * self.nq
            for q2 in nexts:
                out.append((acc, t + q2, e))
        self.succ[key] = out
        return out


@dataclass(slots=True)
class _Emptiness:
    accepting: list[int] | None = None  # the states of an accepting SCC (found early)
    complete: bool = False
    limit: str | None = None
    states: int = 0
    seconds: float = 0.0


def _find_accepting_scc(p: _Product, limits: Limits) -> _Emptiness:
    """Couvreur's on-the-fly SCC algorithm with acceptance on edges."""
    start = time.monotonic()
    deadline = None if limits.timeout is None else start + limits.timeout
    res = _Emptiness()
    number: dict[int, int] = {}  # depth-first number; 0 once its SCC is finished
    roots: list[list[int]] = []  # [number, acceptance seen in the SCC so far]
    arcs: list[int] = []  # acceptance of the edge that entered each root
    live: list[int] = []
    todo: list[tuple[int, Iterator[tuple[int, int, Edge]]]] = []
    count = 0

    def push(key: int, acc: int) -> None:
        nonlocal count
        count += 1
        number[key] = count
        roots.append([count, 0])
        arcs.append(acc)
        live.append(key)
        todo.append((key, iter(p.successors(key))))

    for init in p.initial():
        if init in number:
            continue
        push(init, 0)
        while todo:
            if p.violation is not None:
                res.states, res.seconds = count, time.monotonic() - start
                return res
            s, it = todo[-1]
            step = next(it, None)
            if step is None:
                todo.pop()
                if roots[-1][0] == number[s]:
                    roots.pop()
                    arcs.pop()
                    while True:
                        x = live.pop()
                        number[x] = 0
                        if x == s:
                            break
                continue
            acc, d, _e = step
            n = number.get(d)
            if n is None:
                push(d, acc)
                if limits.max_states is not None and count >= limits.max_states:
                    res.limit = "max-states"
                    break
                if count & 1023 == 0 and deadline is not None and time.monotonic() >= deadline:
                    res.limit = "timeout"
                    break
                continue
            if n == 0:
                continue
            a = acc
            while n < roots[-1][0]:
                r = roots.pop()
                a |= r[1] | arcs.pop()
            roots[-1][1] |= a
            if roots[-1][1] == p.all:
                root = roots[-1][0]
                j = len(live) - 1
                while number[live[j]] != root:
                    j -= 1
                res.accepting = live[j:]
                res.states, res.seconds = count, time.monotonic() - start
                return res
        if res.limit is not None:
            break
    res.complete = res.limit is None
    res.states, res.seconds = count, time.monotonic() - start
    return res


Path = list[tuple[int, Edge]]  # (product state, reaction taken from it)


def _bfs(p: _Product, sources: list[int], goal: Callable[[int], bool] | None,
         within: set[int] | None, want_acc: int = 0,
         min_one: bool = False) -> tuple[Path, int] | None:
    """A shortest path from ``sources`` to a state satisfying ``goal`` (or, with
    ``want_acc``, over an edge carrying that acceptance bit), staying inside ``within``;
    returns the path and the state reached. ``min_one`` asks for at least one edge."""
    parent: dict[int, tuple[int, Edge] | None] = {}
    queue: deque[int] = deque()
    for s in sources:
        if s not in parent:
            parent[s] = None
            if not min_one and not want_acc and goal is not None and goal(s):
                return [], s
            queue.append(s)
    while queue:
        s = queue.popleft()
        for acc, d, e in p.successors(s):
            if within is not None and d not in within:
                continue
            hit = bool(acc & want_acc) if want_acc else (goal is not None and goal(d))
            if hit:
                path: Path = [(s, e)]
                x = s
                while True:
                    px = parent[x]
                    if px is None:
                        break
                    path.append(px)
                    x = px[0]
                return path[::-1], d
            if d not in parent:
                parent[d] = (s, e)
                queue.append(d)
    return None


def _continues(p: _Product, code: int) -> bool:
    """Whether some infinite run of the system starts in ``code`` (a cycle is reachable)."""
    colour: dict[int, int] = {code: 1}  # 1 on the stack, 2 finished
    stack = [(code, iter([e.target for _m, e in p.letters_of(code) if e.target is not None]))]
    while stack:
        c, it = stack[-1]
        t = next(it, None)
        if t is None:
            colour[c] = 2
            stack.pop()
            continue
        k = colour.get(t)
        if k == 1:
            return True
        if k is None:
            colour[t] = 1
            stack.append((t, iter([e.target for _m, e in p.letters_of(t)
                                   if e.target is not None])))
    return False


def _lasso(p: _Product, scc: list[int]) -> tuple[Path, int]:
    """A stem to the accepting SCC and a cycle in it through every acceptance bit:
    the whole path and the index where the cycle begins.

    The stem is a shortest path from the initial states into ``scc``; the cycle is built
    from shortest paths inside ``scc``, one acceptance bit at a time, then back to the
    entry. So the lasso is short, but it is the shortest of the whole product only when
    ``scc`` holds one (a shortest lasso overall would need a search per accepting state).
    """
    inside = set(scc)
    found = _bfs(p, p.initial(), inside.__contains__, None)
    assert found is not None
    stem, entry = found
    cycle: Path = []
    here = entry
    missing = p.all
    while missing:
        bit = missing & -missing
        seg = _bfs(p, [here], None, inside, want_acc=bit)
        assert seg is not None, "an accepting SCC lacks an acceptance bit"
        path, here = seg
        for s, e in path:
            for acc, _d, e2 in p.successors(s):
                if e2 is e:
                    missing &= ~acc
                    break
        missing &= ~bit
        cycle += path
    if here != entry or not cycle:
        back = _bfs(p, [here], entry.__eq__, inside, min_one=not cycle)
        assert back is not None
        cycle += back[0]
    return stem + cycle, len(stem)


def _trace(p: _Product, subject: Subject, path: Path, end: int,
           loop_start: int | None) -> Trace:
    space = p.space
    steps = tuple(step_of(space, key // p.nq, e) for key, e in path)
    final, vals = space.show(end // p.nq)
    return replayed(subject, Trace(steps, final, vals, loop_start))


def _letter_env(space: StateSpace, code: int,
                e: Edge) -> tuple[frozenset[str], dict[str, int | bool], dict[str | None, str]]:
    bits = (e.value & e.care & space.input_mask) | (e.outputs & space.visible_mask)
    return space.symbol(bits), env_of(space, code), state_map(space, code)


def holds_on_lasso(f: Formula, letters: list[tuple[frozenset[str], dict[str, int | bool],
                                                   dict[str | None, str]]],
                   loop_start: int) -> bool:
    """The reference semantics: whether the infinite word ``letters[:loop_start]``
    followed by ``letters[loop_start:]`` forever satisfies ``f`` (atoms by
    :func:`fsmcheck.model.expr.holds`). Tests and the checker use it to confirm
    counterexamples independently of the automaton."""
    n = len(letters)
    succ = [i + 1 for i in range(n - 1)] + [loop_start]

    def ev(g: Formula) -> list[bool]:
        if isinstance(g, Atom):
            return [E.holds(g.expr, sym, env, states) for sym, env, states in letters]
        if isinstance(g, Not):
            return [not v for v in ev(g.arg)]
        if isinstance(g, (And, Or, Implies, Iff, Until, Release, WeakUntil)):
            a, b = ev(g.left), ev(g.right)
            if isinstance(g, And):
                return [x and y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Or):
                return [x or y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Implies):
                return [not x or y for x, y in zip(a, b, strict=True)]
            if isinstance(g, Iff):
                return [x == y for x, y in zip(a, b, strict=True)]
            least = isinstance(g, Until)
            if isinstance(g, WeakUntil):  # greatest fixpoint of b || (a && X .)
                v = [True] * n
                for _ in range(n + 1):
                    v = [b[i] or (a[i] and v[succ[i]]) for i in range(n)]
                return v
            v = [not least] * n
            for _ in range(n + 1):
                if least:
                    v = [b[i] or (a[i] and v[succ[i]]) for i in range(n)]
                else:
                    v = [b[i] and (a[i] or v[succ[i]]) for i in range(n)]
            return v
        if isinstance(g, Next):
            a = ev(g.arg)
            return [a[succ[i]] for i in range(n)]
        if isinstance(g, Always):
            return ev(Release(FALSE, g.arg))
        if isinstance(g, Eventually):
            return ev(Until(TRUE, g.arg))
        raise ValueError(f"'{to_string(g)}' is not LTL")

    return ev(f)[0]


def check_ltl(subject: Subject, formula: Formula, fairness: Fairness | None = None,
              limits: Limits | None = None, text: str | None = None) -> CheckResult:
    """Whether every infinite (fair) run of ``subject`` satisfies ``formula``.

    Returns a result whose counterexample is a lasso (``loop_start`` set) or, for a
    violated safety property without fairness, the shortest bad prefix.
    """
    shown = text or to_string(formula)
    limits = limits or current_limits()
    fairness = fairness or Fairness()
    buchi = to_buchi(Not(formula), fairness.guards)
    observed = frozenset().union(*(E.signals_of(a) for a in buchi.atoms))
    space = StateSpace(subject, observed)
    p = _Product(space, buchi, fairness)
    res = _find_accepting_scc(p, limits)
    runs = fairness.describe()
    sized = (f"{res.states:,} product states, automaton of {buchi.size} "
             f"node{'' if buchi.size == 1 else 's'}")
    if p.violation is not None:
        key, e = p.violation
        found = _bfs(p, p.initial(), key.__eq__, None)
        assert found is not None
        steps = tuple(step_of(space, k // p.nq, e2) for k, e2 in found[0])
        last = step_of(space, key // p.nq, e)
        reason = e.violation or "a variable leaves its range"
        trace = replayed(subject, Trace(steps, last.state, last.vars, None,
                                        Blocked(len(steps), last.state, last.input, reason)))
        return CheckResult("fails", f"step {len(steps)}: {reason}, before {shown} could be "
                                    "decided", counterexample=trace)
    if res.accepting is None:
        if not res.complete:
            why = {"max-states": "the state limit (--max-states)",
                   "timeout": "the time limit (--timeout)"}.get(res.limit or "", "a limit")
            return CheckResult("unknown", f"no violation of {shown} found so far; stopped at "
                                          f"{why} after {sized}")
        note = ""
        if p.deadlocks:
            note = (f"; {p.deadlocks} reachable state{'s have' if p.deadlocks > 1 else ' has'}"
                    " no reaction: runs that stop there are finite and not checked")
        return CheckResult("holds", f"{shown} holds on {runs} ({sized}){note}")
    if not fairness and is_cosafe(simplify(Not(formula))) and buchi.sinks:
        sinks, nq = buchi.sinks, p.nq
        found = _bfs(p, p.initial(), lambda k: k % nq in sinks, None)
        if found is not None and _continues(p, found[1] // nq):
            path, end = found
            trace = _trace(p, subject, path, end, None)
            n = len(path)
            return CheckResult("fails", f"{shown} is violated after {n} reaction"
                                        f"{'' if n == 1 else 's'}: every continuation of "
                                        "this prefix violates it", counterexample=trace)
    path, loop = _lasso(p, res.accepting)
    end = path[loop][0]
    trace = _trace(p, subject, path, end, loop)
    _confirm_lasso(formula, p, path, loop, fairness)
    cycle = len(path) - loop
    return CheckResult("fails", f"{shown} fails on a run that repeats from step {loop} "
                                f"(a cycle of {cycle} reaction{'' if cycle == 1 else 's'}; "
                                f"{runs})", counterexample=trace)


def _confirm_lasso(formula: Formula, p: _Product, path: Path, loop: int,
                   fairness: Fairness) -> None:
    """The lasso closes, violates ``formula`` by the reference semantics, and is fair."""
    space = p.space
    last_edge = path[-1][1]
    if last_edge.target != path[loop][0] // p.nq:
        raise AssertionError("internal error: the lasso does not close")
    letters = [_letter_env(space, key // p.nq, e) for key, e in path]
    if holds_on_lasso(formula, letters, loop):
        raise AssertionError(f"internal error: the lasso found satisfies {to_string(formula)}")
    for g in fairness.guards:
        if not any(E.holds(g, *letter) for letter in letters[loop:]):
            raise AssertionError(f"internal error: the lasso is not fair ({E.to_text(g)})")
