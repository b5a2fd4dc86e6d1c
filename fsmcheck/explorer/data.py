"""What the explorer page steps through, computed by the engine and embedded as JSON.

The page never decides a reaction itself: Python explores the reachable states (up to a
bound) of the :class:`fsmcheck.engine.model.StateSpace` with the search core and writes,
for every state, its reactions grouped by input cube. The page only looks up which of
those reactions match the input signals the user turned on. Traces to replay
(counterexamples, exported traces) are matched against the same graph here, so a trace
the page shows is a path in it.

Shapes (all indices are positions in the lists next to them):

- ``states[i] = {"m": [mode index per member], "v": [variable values], "e": EDGES}``
  where ``EDGES`` is ``null`` for a state beyond the bound (found, not expanded);
- an edge is ``[care, value, target, outputs, [mark per member], violation]``:
  ``care``/``value`` are bit masks over ``inputs`` (bit ``k`` is ``inputs[k]``), the
  reaction is possible on input symbol ``x`` when ``(x ^ value) & care == 0``;
  ``outputs`` a mask over ``outputs``; ``target`` the state index, or -1 when the
  reaction leaves a variable's range (``violation`` then says how); a mark is
  ``[diagram edge, line of its label]`` for the transition the member took, or -1;
- ``traces[k] = {"name", "note", "start", "steps": [[edge index, input mask]...],
  "loop_start", "watch"}``;
- ``bound = {"max_states", "explored", "complete", "found"}`` and ``stopped``, the limit
  that ended the exploration as a user reads it (null when it is complete).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from ..engine.core import search
from ..engine.limits import Budget, Limits, current_limits
from ..engine.model import Edge, StateSpace
from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.machine import Machine, Transition
from ..model.system import System
from ..model.trace import format_symbol, state_json

Subject = Machine | System

#: Reachable states explored by default before the page says the bound was reached.
DEFAULT_MAX_STATES = 20_000
MAX_SIGNALS = 31  # inputs (and outputs) of a page: bits of a JavaScript 32-bit integer


@dataclass(frozen=True, slots=True)
class TraceInput:
    """A trace to embed: its cli.md JSON and what to call it in the page.

    ``watch`` holds guards (text and model expression) to show at every step, such as
    the property a counterexample violates.
    """

    name: str
    data: Mapping[str, Any]
    note: str = ""
    watch: tuple[tuple[str, E.Expr], ...] = ()


@dataclass(slots=True)
class _Graph:
    space: StateSpace
    index: dict[int, int] = field(default_factory=dict)
    codes: list[int] = field(default_factory=list)
    rows: list[dict[str, Any]] = field(default_factory=list)
    expanded: list[list[Edge] | None] = field(default_factory=list)


def expr_json(e: E.Expr) -> list[Any]:
    """A model expression as the nested lists the page evaluates.

    >>> expr_json(E.And((E.Signal("a"), E.Not(E.InState("red")))))
    ['and', [['sig', 'a'], ['not', ['in', None, 'red']]]]
    """
    if isinstance(e, E.Const):
        return ["const", e.value]
    if isinstance(e, E.Signal):
        return ["sig", e.name]
    if isinstance(e, E.Var):
        return ["var", e.name]
    if isinstance(e, E.InState):
        return ["in", e.member, e.state]
    if isinstance(e, E.IntLit):
        return ["int", e.value]
    if isinstance(e, E.Neg):
        return ["neg", expr_json(e.arg)]
    if isinstance(e, E.Not):
        return ["not", expr_json(e.arg)]
    if isinstance(e, E.Arith):
        return ["arith", e.op, expr_json(e.left), expr_json(e.right)]
    if isinstance(e, E.Compare):
        return ["cmp", e.op, expr_json(e.left), expr_json(e.right)]
    if isinstance(e, E.And):
        return ["and", [expr_json(a) for a in e.args]]
    if isinstance(e, E.Or):
        return ["or", [expr_json(a) for a in e.args]]
    raise TypeError(f"not an expression: {e!r}")


def members_of(subject: Subject) -> list[tuple[str, Machine]]:
    """The machines drawn and named in the page: each member, or the machine itself."""
    if isinstance(subject, System):
        return [(m.name, m.machine) for m in subject.members]
    return [(subject.name, subject)]


def edge_groups(machine: Machine) -> list[tuple[str, str]]:
    """The (source, target) pairs of ``machine``'s transitions, in first-appearance order:
    the diagram draws one edge per pair (parallel transitions merged)."""
    return list(dict.fromkeys((t.source, t.target) for t in machine.transitions))


def _group_index(machine: Machine) -> dict[tuple[str, str], tuple[int, list[Transition]]]:
    pairs = {pair: k for k, pair in enumerate(edge_groups(machine))}
    out: dict[tuple[str, str], tuple[int, list[Transition]]] = {}
    for t in machine.transitions:
        pair = (t.source, t.target)
        out.setdefault(pair, (pairs[pair], []))[1].append(t)
    return out


def _mark(groups: Mapping[tuple[str, str], tuple[int, list[Transition]]],
          t: Transition) -> list[int] | int:
    """Where the diagram draws transition ``t``: [edge, line of the edge's label], or -1
    (the stuttering self-loop of a ``stutter`` machine is not drawn)."""
    found = groups.get((t.source, t.target))
    if found is None:
        return -1
    k, members = found
    if t in members:
        return [k, members.index(t)]
    # A stutter machine's transitions are rebuilt with a narrower guard: same line.
    lines = [u.line for u in members]
    return [k, lines.index(t.line)] if t.line and t.line in lines else [k, -1]


def build_data(subject: Subject, *, max_states: int = DEFAULT_MAX_STATES,
               traces: Sequence[TraceInput] = (),
               limits: Limits | None = None) -> dict[str, Any]:
    """The page's data: the reachable graph (the first ``max_states`` states expanded,
    breadth first), names, and ``traces``. The exploration also stops at the time and
    memory limits of ``limits`` (the current ones by default).

    Raises
    ------
    FsmUsageError
        When a trace is not a trace of ``subject``.
    """
    if max_states < 1:
        raise FsmUsageError(Diagnostic(f"--max-states must be at least 1, got {max_states}"))
    space = StateSpace(subject)
    for kind, names in (("input", space.inputs), ("output", space.outputs)):
        if len(names) > MAX_SIGNALS:  # the page keeps a reaction's signals in a 32-bit mask
            raise FsmUsageError(Diagnostic(
                f"{subject.name} has {len(names)} {kind} signals; the explorer shows at "
                f"most {MAX_SIGNALS} (each value of an enumerated signal counts as one)",
                None, "use fsmcheck run, or explore a smaller machine"))
    g = _Graph(space)
    members = members_of(subject)
    groups = [_group_index(m) for _n, m in members]
    mode_index = [{s: k for k, s in enumerate(m.states)} for _n, m in members]
    out_bits = {space.bits[o]: k for k, o in enumerate(space.outputs)}
    cache: dict[int, int] = {}

    def outputs_mask(bits: int) -> int:
        got = cache.get(bits)
        if got is None:
            got = 0
            for b, k in out_bits.items():
                if bits >> b & 1:
                    got |= 1 << k
            cache[bits] = got
        return got

    def add(code: int) -> int:
        i = g.index.get(code)
        if i is None:
            i = g.index[code] = len(g.codes)
            g.codes.append(code)
            modes: list[int] = []
            values: list[int | bool] = []
            for k, (c, local) in enumerate(zip(space.components, space.unpack(code),
                                               strict=True)):
                mode, vals = c.decode(local)
                modes.append(mode_index[k][mode])
                values.extend(v for _n, v in vals)
            g.rows.append({"m": modes, "v": values, "e": None})
            g.expanded.append(None)
        return i

    def expand(i: int, edges: list[Edge] | None = None) -> list[Edge]:
        done = g.expanded[i]
        if done is not None:
            return done
        if edges is None:
            edges = list(space.edges(g.codes[i]))
        rows = []
        for e in edges:
            target = -1 if e.target is None else add(e.target)
            marks = [_mark(groups[k], r.transition) if r is not None else -1
                     for k, r in enumerate(e.choice)]
            row: list[Any] = [e.care & space.input_mask, e.value & e.care & space.input_mask,
                              target, outputs_mask(e.outputs & space.visible_mask), marks]
            if e.violation is not None:
                row.append(e.violation)
            rows.append(row)
        g.rows[i]["e"] = rows
        g.expanded[i] = edges
        return edges

    budget = Budget(replace(limits if limits is not None else current_limits(),
                            max_states=None))
    expansion = _Expansion(space, max_states, budget)
    walk = search(expansion, budget)
    initial = [add(c) for c in dict.fromkeys(space.initial())]
    for code in walk.states:
        add(code)
    for i in range(walk.expanded):
        expand(i, expansion.edges.pop(g.codes[i]))

    embedded = [_match_trace(g, t, add, expand) for t in traces]
    variables = []
    for name, m in members:
        for v in m.variables:
            full = f"{name}.{v.name}" if isinstance(subject, System) else v.name
            variables.append({"name": full, "bool": v.is_bool})
    return {
        "subject": subject.name,
        "system": isinstance(subject, System),
        "inputs": list(space.inputs),
        "outputs": list(space.outputs),
        "variables": variables,
        "members": [{"name": n, "states": list(m.states),
                     "edges": [list(p) for p in edge_groups(m)]} for n, m in members],
        "initial": initial,
        "states": g.rows,
        "bound": {"max_states": max_states, "explored": walk.expanded,
                  "complete": walk.complete, "found": len(walk.states)},
        # What ended the exploration before the end: the bound (--max-states), the time
        # or the memory limit, as the page says it.
        "stopped": None if walk.complete else budget.describe(walk.limit),
        "traces": embedded,
    }


class _Expansion:
    """The page's graph as the search core (:func:`~fsmcheck.engine.core.search`)
    explores it: the reactions of each state, kept for the page, and their targets
    (a reaction that leaves a variable's range leads nowhere). At most ``bound`` states
    are expanded, the first ones breadth first; the next ends the walk at the state
    limit (their successors found are shown without their reactions)."""

    def __init__(self, space: StateSpace, bound: int, budget: Budget):
        self.space, self.bound, self.budget = space, bound, budget
        self.edges: dict[int, list[Edge]] = {}  # packed state -> its reactions

    def initial(self) -> list[int]:
        return self.space.initial()

    def successors(self, code: int) -> list[tuple[Edge, int]]:
        if len(self.edges) >= self.bound:
            raise self.budget.stop("max-states", len(self.edges))
        edges = self.edges[code] = list(self.space.edges(code))
        return [(e, e.target) for e in edges if e.target is not None]


def _match_trace(g: _Graph, t: TraceInput, add: Any, expand: Any) -> dict[str, Any]:
    """``t`` as a path in the graph: the edge taken at every step (states beyond the
    bound are expanded as the trace needs them)."""
    space = g.space
    data = t.data
    try:
        steps = list(data["steps"])
        final = data["final"]
        keys = [(s["state"], dict(s.get("vars", {}))) for s in steps]
        keys.append((final, dict(data.get("final_vars", {}))))
        inputs = [frozenset(s.get("input", ())) for s in steps]
        outputs = [frozenset(s.get("output", ())) for s in steps]
    except (KeyError, TypeError, AttributeError) as err:
        raise FsmUsageError(Diagnostic(f"{t.name}: not a trace in the cli.md shape "
                                       f"(missing {err})")) from None
    bit = {s: k for k, s in enumerate(space.inputs)}
    for k, x in enumerate(inputs):
        unknown = sorted(x - set(bit))
        if unknown:
            raise FsmUsageError(Diagnostic(
                f"{t.name}: step {k}: '{unknown[0]}' is not an input of {space.subject.name}"))

    def same(code: int, key: tuple[Any, dict[str, Any]], check_vars: bool) -> bool:
        state, vals = space.show(code)
        return state_json(state) == key[0] and (not check_vars or dict(vals) == key[1])

    has_final_vars = "final_vars" in data or not steps
    starts = [c for c in space.initial() if same(c, keys[0], True)]
    if not starts:
        raise FsmUsageError(Diagnostic(
            f"{t.name}: it does not start in an initial state of {space.subject.name}"))
    code = starts[0]
    path: list[list[int]] = []
    blocked = data.get("blocked")
    for k, x in enumerate(inputs):
        i = add(code)
        xbits = sum(1 << bit[s] for s in x)
        want_out = outputs[k]
        last = k + 1 == len(inputs)
        chosen = None
        for n, e in enumerate(expand(i)):
            if (xbits ^ e.value) & e.care & space.input_mask:
                continue
            if space.symbol(e.outputs & space.visible_mask) != want_out or e.target is None:
                continue
            if same(e.target, keys[k + 1], not last or has_final_vars):
                chosen = n
                break
        if chosen is None:
            state, _v = space.show(code)
            raise FsmUsageError(Diagnostic(
                f"{t.name}: step {k}: no reaction of {space.subject.name} in {state} on "
                f"{format_symbol(x)} gives {format_symbol(want_out)} and the next state "
                "of the trace"))
        path.append([chosen, xbits])
        target = expand(i)[chosen].target
        assert target is not None
        code = target
    add(code)
    loop = data.get("loop_start")
    return {
        "name": t.name,
        "note": t.note,
        "start": g.index[starts[0]],
        "steps": path,
        "loop_start": loop if isinstance(loop, int) else None,
        "blocked": blocked.get("reason") if isinstance(blocked, Mapping) else None,
        "watch": [[text, expr_json(e)] for text, e in t.watch],
    }
