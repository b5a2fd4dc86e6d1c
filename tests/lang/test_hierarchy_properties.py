"""The flattening of hierarchical machines against a direct interpreter of their semantics.

Hypothesis builds random hierarchical machines (refinements nested up to depth 3,
OR-states and AND-states, history and reset entries, preemptive transitions, `else`,
final states with `done`, `in(...)` guards), writes them as `.fsm` text, and loads them
with fsmcheck, which flattens them (fsmcheck/lang/hierarchy.py). The interpreter below
reads the generated description directly and executes docs/statecharts.md step by step:
it keeps the current state of every region (active or not) in a dictionary, and never
builds a configuration graph. Both must give the same traces, configuration names
included, on every input sequence tried.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.simulate import is_trace, iter_traces
from fsmcheck.lang.loader import load_text

INPUTS = ("a", "b")
OUTPUTS = ("x", "y", "z", "w")


@dataclass
class T:
    src: str
    dst: str
    # ("true",) ("sig", a) ("not", g) ("and", g, h) ("or", g, h) ("in", key, s) ("done",)
    guard: tuple[object, ...]
    outputs: tuple[str, ...]
    is_else: bool = False
    history: bool = False
    preemptive: bool = False


@dataclass
class R:
    key: str
    states: list[str]
    initial: str
    transitions: list[T] = field(default_factory=list)
    refinements: dict[str, tuple[bool, list[R]]] = field(default_factory=dict)
    finals: set[str] = field(default_factory=set)
    emits: tuple[str, ...] = OUTPUTS  # the regions of an AND-state emit different signals


# -- generation -------------------------------------------------------------------------


@st.composite
def machines(draw: st.DrawFn) -> R:
    counter = itertools.count()
    all_states: list[tuple[str, str]] = []  # (region key, state), for in(...)

    def region(key: str, depth: int, sub: bool, emits: tuple[str, ...]) -> R:
        n = draw(st.integers(1, 3))
        states = [f"s{next(counter)}" for _ in range(n)]
        all_states.extend((key, s) for s in states)
        r = R(key, states, states[0], emits=emits)
        if sub and n > 1 and draw(st.booleans()):
            r.finals.add(states[-1])
        for s in states:
            if depth < 3 and s not in r.finals and draw(st.integers(0, 2)) == 0:
                parallel = draw(st.booleans())
                if parallel:
                    kids = [region(f"K{next(counter)}", depth + 1, True, emits[i::2])
                            for i in range(2)]
                else:
                    kids = [region(s, depth + 1, True, emits)]
                r.refinements[s] = (parallel, kids)
        return r

    top = region("M", 0, False, OUTPUTS)

    def transitions(r: R) -> None:
        for s in r.states:
            if s in r.finals:
                continue
            refined = s in r.refinements
            for _ in range(draw(st.integers(0 if refined else 1, 2))):
                dst = draw(st.sampled_from(r.states))
                g = draw(guards(refined and _has_finals(r.refinements[s][1]), all_states))
                outs = tuple(draw(st.lists(st.sampled_from(r.emits), max_size=2, unique=True))
                             if r.emits else ())
                r.transitions.append(T(
                    s, dst, g, outs,
                    history=dst in r.refinements and draw(st.booleans()),
                    preemptive=refined and draw(st.booleans())))
            if draw(st.booleans()):
                dst = draw(st.sampled_from(r.states))
                outs = tuple(draw(st.lists(st.sampled_from(r.emits), max_size=1))
                             if r.emits else ())
                r.transitions.append(T(s, dst, ("true",), outs, is_else=True,
                                       history=dst in r.refinements and draw(st.booleans())))
        for _par, kids in r.refinements.values():
            for k in kids:
                transitions(k)

    transitions(top)
    return top


def _has_finals(kids: list[R]) -> bool:
    return all(k.finals for k in kids)


def guards(done_ok: bool, states: list[tuple[str, str]]) -> st.SearchStrategy[tuple[object, ...]]:
    atoms: list[st.SearchStrategy[tuple[object, ...]]] = [
        st.just(("true",)), st.sampled_from(INPUTS).map(lambda s: ("sig", s))]
    atoms.append(st.sampled_from(states).map(lambda ks: ("in", ks[0], ks[1])))
    if done_ok:
        atoms.append(st.just(("done",)))
    base = st.one_of(*atoms)
    return st.recursive(base, lambda g: st.one_of(
        g.map(lambda a: ("not", a)), st.tuples(st.just("and"), g, g),
        st.tuples(st.just("or"), g, g)), max_leaves=3)


# -- the text fsmcheck reads --------------------------------------------------------------


def guard_text(g: tuple[object, ...]) -> str:
    kind = g[0]
    if kind == "true":
        return "true"
    if kind == "sig":
        return str(g[1])
    if kind == "in":
        return f"in({g[1]}.{g[2]})"
    if kind == "done":
        return "done"
    if kind == "not":
        return f"!({guard_text(g[1])})"  # type: ignore[arg-type]
    op = " && " if kind == "and" else " || "
    return f"({guard_text(g[1])}{op}{guard_text(g[2])})"  # type: ignore[arg-type]


def body_text(r: R, indent: str) -> list[str]:
    lines = [f"{indent}states {', '.join(r.states)}", f"{indent}initial {r.initial}"]
    if r.finals:
        lines.append(f"{indent}final {', '.join(sorted(r.finals))}")
    for t in r.transitions:
        marks = (" history" if t.history else "") + (" preemptive" if t.preemptive else "")
        cond = " else" if t.is_else else f" when {guard_text(t.guard)}"
        outs = f" / {', '.join(t.outputs)}" if t.outputs else ""
        lines.append(f"{indent}{t.src} -> {t.dst}{marks}{cond}{outs}")
    for s, (parallel, kids) in r.refinements.items():
        lines.append(f"{indent}{s} {{")
        if parallel:
            for k in kids:
                lines.append(f"{indent}    region {k.key} {{")
                lines.extend(body_text(k, indent + "        "))
                lines.append(f"{indent}    }}")
        else:
            lines.extend(body_text(kids[0], indent + "    "))
        lines.append(f"{indent}}}")
    return lines


def machine_text(top: R) -> str:
    return "\n".join(["machine M {", f"    input {', '.join(INPUTS)}",
                      f"    output {', '.join(OUTPUTS)}", *body_text(top, "    "), "}", ""])


# -- the interpreter ------------------------------------------------------------------------

Cur = dict[str, str]  # region key -> its current (or, inactive, last) state


def subregions(r: R) -> list[R]:
    return [k for _p, kids in r.refinements.values() for k in kids]


def reset(r: R, cur: Cur) -> None:
    """Region ``r`` and everything inside it to their initial states."""
    cur[r.key] = r.initial
    for k in subregions(r):
        reset(k, cur)


def active_keys(r: R, cur: Cur) -> set[str]:
    out = {r.key}
    if cur[r.key] in r.refinements:
        for k in r.refinements[cur[r.key]][1]:
            out |= active_keys(k, cur)
    return out


def holds(g: tuple[object, ...], x: frozenset[str], cur: Cur, active: set[str], r: R,
          src: str) -> bool:
    kind = g[0]
    if kind == "true":
        return True
    if kind == "sig":
        return g[1] in x
    if kind == "in":
        return g[1] in active and cur[str(g[1])] == g[2]
    if kind == "done":
        return all(cur[k.key] in k.finals for k in r.refinements[src][1])
    if kind == "not":
        return not holds(g[1], x, cur, active, r, src)  # type: ignore[arg-type]
    a = holds(g[1], x, cur, active, r, src)  # type: ignore[arg-type]
    b = holds(g[2], x, cur, active, r, src)  # type: ignore[arg-type]
    return a and b if kind == "and" else a or b


Reaction = tuple[frozenset[str], Cur]  # outputs, the new states of the regions


def react(r: R, cur: Cur, x: frozenset[str], active: set[str]) -> list[Reaction]:
    """Every way region ``r`` (active) reacts to ``x``: read ``cur``, never change it."""
    s = cur[r.key]
    if s in r.finals:
        return [(frozenset(), {})]
    own = [t for t in r.transitions if t.src == s]
    plain = [t for t in own if not t.is_else and holds(t.guard, x, cur, active, r, s)]
    enabled = plain or [t for t in own if t.is_else]

    def take(t: T, changes: Cur) -> Cur:
        new = {**cur, **changes}
        new[r.key] = t.dst
        if t.dst in r.refinements and not t.history:
            for k in r.refinements[t.dst][1]:
                reset(k, new)
        return {k: v for k, v in new.items() if cur.get(k) != v or k in changes
                or k == r.key}

    if s not in r.refinements:
        return [(frozenset(t.outputs), take(t, {})) for t in enabled]
    preempting = [t for t in enabled if t.preemptive]
    if preempting:
        return [(frozenset(t.outputs), take(t, {})) for t in preempting]
    kids = r.refinements[s][1]
    out: list[Reaction] = []
    for combo in itertools.product(*(react(k, cur, x, active) for k in kids)):
        outs = frozenset().union(*(o for o, _c in combo))
        changes: Cur = {}
        for _o, c in combo:
            changes.update(c)
        if enabled:
            out.extend((outs | frozenset(t.outputs), take(t, changes)) for t in enabled)
        else:
            out.append((outs, changes))
    return out


def kept(r: R) -> list[str]:
    """The states of ``r`` entered by history, in order: their memory is in the name."""
    return list(dict.fromkeys(t.dst for t in r.transitions
                              if t.history and t.dst in r.refinements))


def sub_name(r: R, s: str, cur: Cur) -> str:
    parallel, kids = r.refinements[s]
    if parallel:
        return "{" + ", ".join(f"{k.key}: {name(k, cur)}" for k in kids) + "}"
    return name(kids[0], cur)


def name(r: R, cur: Cur) -> str:
    """The configuration of ``r`` as docs/statecharts.md writes it."""
    s = cur[r.key]
    text = s if s not in r.refinements else f"{s}.{sub_name(r, s, cur)}"
    for k in kept(r):
        if k != s:
            text += f" H({k}.{sub_name(r, k, cur)})"
    return text


def interpret(top: R, xs: list[frozenset[str]]) -> set[tuple[object, ...]]:
    cur: Cur = {}
    reset(top, cur)
    out: set[tuple[object, ...]] = set()

    def go(i: int, cur: Cur, steps: tuple[tuple[str, frozenset[str]], ...]) -> None:
        if i == len(xs):
            out.add((steps, name(top, cur), False))
            return
        reactions = react(top, cur, xs[i], active_keys(top, cur))
        if not reactions:
            out.add((steps, name(top, cur), True))
        for o, changes in reactions:
            go(i + 1, {**cur, **changes}, (*steps, (name(top, cur), o)))

    go(0, cur, ())
    return out


# -- the property ---------------------------------------------------------------------------

symbols = st.frozensets(st.sampled_from(INPUTS))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(machines(), st.lists(st.lists(symbols, max_size=4), min_size=1, max_size=3))
def test_flattening_matches_the_interpreter(top: R, sequences: list[list[frozenset[str]]]
                                            ) -> None:
    text = machine_text(top)
    flat = load_text(text).machine("M")
    for xs in sequences:
        got = set()
        for trace in iter_traces(flat, xs):
            if trace.blocked is None:
                assert is_trace(flat, trace) is None
            got.add((tuple((s.state, s.output) for s in trace.steps), trace.final,
                     trace.blocked is not None))
        assert got == interpret(top, xs), text
