"""Evidence of a violation: shortest paths in the product, lassos through an accepting
component, traces replayed through the simulator, and the reference semantics of LTL on
a lasso (:func:`holds_on_lasso`) that confirms every lasso before it is reported."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

from ..analyses.statespace import Subject, env_of, replayed, state_map, step_of
from ..engine.model import Edge, StateSpace
from ..lang.formula import (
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
    Release,
    Until,
    WeakUntil,
    to_string,
)
from ..model import expr as E
from ..model.trace import Trace
from .fairness import Fairness
from .ltl_product import Product

Path = list[tuple[int, Edge]]  # (product state, reaction taken from it)


def shortest_path(p: Product, sources: list[int], goal: Callable[[int], bool] | None,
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


def continues(p: Product, code: int) -> bool:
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


def find_lasso(p: Product, scc: list[int]) -> tuple[Path, int]:
    """A stem to the accepting SCC and a cycle in it through every acceptance bit:
    the whole path and the index where the cycle begins.

    The stem is a shortest path from the initial states into ``scc``; the cycle is built
    from shortest paths inside ``scc``, one acceptance bit at a time, then back to the
    entry. So the lasso is short, but it is the shortest of the whole product only when
    ``scc`` holds one (a shortest lasso overall would need a search per accepting state).
    """
    inside = set(scc)
    found = shortest_path(p, p.initial(), inside.__contains__, None)
    assert found is not None
    stem, entry = found
    cycle: Path = []
    here = entry
    missing = p.all
    while missing:
        bit = missing & -missing
        seg = shortest_path(p, [here], None, inside, want_acc=bit)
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
        back = shortest_path(p, [here], entry.__eq__, inside, min_one=not cycle)
        assert back is not None
        cycle += back[0]
    return stem + cycle, len(stem)


def to_trace(p: Product, subject: Subject, path: Path, end: int,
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


def confirm_lasso(formula: Formula, p: Product, path: Path, loop: int,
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
