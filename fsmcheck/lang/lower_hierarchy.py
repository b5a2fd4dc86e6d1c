"""A ``machine`` block with refined states to its flat :class:`Machine`.

The block is read into the hierarchy of :mod:`fsmcheck.lang.hierarchy` (names resolved
in two passes, so that ``in(...)`` may name a state written further down), checked for
the mistakes the flattening could not explain (a history transition into an unrefined
state, a preemptive one from an unrefined state, an output read where no parallel region
emits it), flattened, and its checks lowered over the flat machine's configurations:
``Traffic.green`` in a check is every configuration in which region Traffic is in green.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

from ..errors import Diagnostic, ModelError, Span, did_you_mean
from ..model import expr as E
from ..model.machine import Variable
from ..model.signals import signal_of
from . import formula as F
from .ast import MachineAst, Node, RefinementAst, RegionAst, TransitionAst, VarDecl
from .hierarchy import (
    Flattened,
    HierarchicalMachine,
    HierarchyError,
    HTransition,
    Refinement,
    Region,
    flatten_hierarchy,
)
from .lower import (
    CheckSpec,
    _assignments,
    _Declarations,
    _declarations,
    _emitted,
    _Errors,
    _lower_check,
    _lower_expr,
    _variables,
    make_scope,
    with_fairness,
)


@dataclass(slots=True)
class _Info:
    """One region as written, with what name resolution needs."""

    key: str
    key_span: Span
    states: list[str]
    transitions: tuple[TransitionAst, ...]
    var_decls: tuple[VarDecl, ...]
    initial: list[str]
    finals: list[str]
    parent: _Info | None
    parent_state: str | None
    parallel: bool  # a region of an AND-state (or the top): it starts a variable group
    refinements: dict[str, tuple[list[_Info], bool, Span]] = field(default_factory=dict)

    def chain(self) -> list[_Info]:
        out: list[_Info] = []
        r: _Info | None = self
        while r is not None:
            out.append(r)
            r = r.parent
        return out[::-1]

    def group(self) -> _Info:
        r = self
        while not r.parallel and r.parent is not None:
            r = r.parent
        return r


class _Reader:
    """The two passes over one hierarchical ``machine`` block."""

    def __init__(self, m: MachineAst, errors: _Errors):
        self.m = m
        self.errors = errors
        self.decls = _declarations(m, errors)
        self.regions: dict[str, _Info] = {}
        self.inputs = self.decls.encoded(self.decls.inputs)
        self.outputs = self.decls.encoded(self.decls.outputs)

    # -- pass 1: the tree of regions ---------------------------------------------------

    def collect(self, key: str, key_span: Span, decls: Iterable[tuple[str, list[str],
                list[Span]]], var_decls: tuple[VarDecl, ...],
                transitions: tuple[TransitionAst, ...], refinements: tuple[RefinementAst, ...],
                parent: _Info | None, parent_state: str | None, parallel: bool) -> _Info:
        errors = self.errors
        if key in self.regions:
            errors.add(f"two regions are called '{key}' in {self.m.name.text}", key_span,
                       "region names, and the names of refined states, are unique in a "
                       "machine: rename one")
        declared: list[str] | None = None
        initial: list[str] = []
        finals: list[str] = []
        spans: dict[str, Span] = {}
        for kind, names, where in decls:
            if kind == "states":
                declared = [*(declared or []), *names]
            elif kind == "initial":
                initial.extend(names)
            elif kind == "final":
                finals.extend(names)
            for n, sp in zip(names, where, strict=True):
                spans.setdefault(f"{kind}:{n}", sp)
        order: dict[str, None] = {}
        for n in (*initial, *finals):
            order.setdefault(n)
        for t in transitions:
            order.setdefault(t.source.text)
            order.setdefault(t.target.text)
        for r in refinements:
            order.setdefault(r.state.text)
        states = declared if declared is not None else list(order)
        info = _Info(key, key_span, states, transitions, var_decls, initial, finals, parent,
                     parent_state, parallel)
        self.regions.setdefault(key, info)
        where_ = f"region {key}" if parent is not None else f"machine {key}"
        if not initial:
            errors.add(f"{where_} has no initial state", key_span,
                       "add a line 'initial STATE'")
        if declared is not None:
            for n in order:
                if n not in declared:
                    sp = next((t.source.span if t.source.text == n else t.target.span
                               for t in transitions if n in (t.source.text, t.target.text)),
                              spans.get(f"initial:{n}") or spans.get(f"final:{n}") or key_span)
                    errors.add(f"unknown state '{n}' in {where_}; it is not in 'states'", sp,
                               did_you_mean(n, declared))
        for f in finals:
            leaving = [t for t in transitions if t.source.text == f]
            if leaving:
                errors.add(f"final state '{f}' has a transition out of it", leaving[0].span,
                           "a final state stays where it is; remove the transition or "
                           "the 'final' mark")
        seen: dict[str, Span] = {}
        for r in refinements:
            if r.state.text in seen:
                errors.add(f"state '{r.state.text}' is refined twice", r.state.span,
                           f"its first refinement is at line {seen[r.state.text].line}")
                continue
            seen[r.state.text] = r.state.span
            if r.state.text in finals:
                errors.add(f"final state '{r.state.text}' cannot be refined", r.state.span)
            self.collect_refinement(r, info)
        return info

    def collect_refinement(self, r: RefinementAst, owner: _Info) -> None:
        body = r.body
        if body.regions:
            stray = [*(d.span for d in body.decls), *(v.span for v in body.variables),
                     *(t.span for t in body.transitions), *(x.span for x in body.refinements)]
            if stray:
                self.errors.add(f"the refinement of '{r.state.text}' holds regions and "
                                "also a machine of its own", stray[0],
                                "put these lines inside one of its regions")
            children = [self.collect_body(g, g.name.text if g.name else r.state.text,
                                          g.name.span if g.name else r.state.span,
                                          owner, r.state.text, True)
                        for g in body.regions]
            owner.refinements[r.state.text] = (children, True, r.span)
        else:
            child = self.collect_body(body, r.state.text, r.state.span, owner, r.state.text,
                                      False)
            owner.refinements[r.state.text] = ([child], False, r.span)

    def collect_body(self, body: RegionAst, key: str, key_span: Span, parent: _Info,
                     parent_state: str, parallel: bool) -> _Info:
        decls = [(d.kind, [n.text for n in d.names], [n.span for n in d.names])
                 for d in body.decls]
        return self.collect(key, key_span, decls, body.variables, body.transitions,
                            body.refinements, parent, parent_state, parallel)

    def collect_top(self) -> _Info:
        m = self.m
        decls = [(d.kind, [n.text for n in d.names], [n.span for n in d.names])
                 for d in m.decls if d.kind in ("states", "initial")]
        return self.collect(m.name.text, m.name.span, decls, m.variables, m.transitions,
                            m.refinements, None, None, True)

    # -- names -------------------------------------------------------------------------

    def resolve_state(self, path: tuple[str, ...], span: Span) -> E.Expr:
        """``in(path)``: ``InState(state, region key)``."""
        if len(path) == 1:
            owners = [r.key for r in self.regions.values() if path[0] in r.states]
            if len(owners) == 1:
                return E.InState(path[0], owners[0])
            if owners:
                self.errors.add(f"'{path[0]}' is a state of several regions of "
                                f"{self.m.name.text}", span,
                                "write " + " or ".join(f"'{k}.{path[0]}'" for k in owners))
            else:
                pool = [s for r in self.regions.values() for s in r.states]
                self.errors.add(f"unknown state '{path[0]}' in 'in(...)'", span,
                                did_you_mean(path[0], pool))
            return E.FALSE
        key, state = path[-2], path[-1]
        region = self.regions.get(key)
        if region is None:
            self.errors.add(f"'{key}' is not a region of {self.m.name.text}", span,
                            did_you_mean(key, self.regions))
            return E.FALSE
        if state not in region.states:
            self.errors.add(f"'{state}' is not a state of region {key}", span,
                            did_you_mean(state, region.states))
            return E.FALSE
        chain = {n for r in region.chain() for n in (r.key, r.parent_state) if n}
        if any(p not in chain for p in path[:-2]):
            self.errors.add(f"'{'.'.join(path)}' is not a path to a state of "
                            f"{self.m.name.text}", span, f"write '{key}.{state}'")
            return E.FALSE
        return E.InState(state, key)

    def done(self, region: _Info, source: str, span: Span) -> E.Expr:
        """``done`` in a guard of a transition from ``source``: every region of its
        refinement is in a final state."""
        ref = region.refinements.get(source)
        if ref is None:
            self.errors.add(f"'done' in a guard of a transition from '{source}', which is "
                            "not refined", span,
                            "'done' holds when the refinement of the source state is in "
                            "a final state")
            return E.FALSE
        parts: list[E.Expr] = []
        for child in ref[0]:
            if not child.finals:
                self.errors.add(f"'done' from '{source}', but region {child.key} of its "
                                "refinement has no final state", span,
                                f"mark one with 'final STATE' in region {child.key}")
                return E.FALSE
            parts.append(E.disj(*(E.InState(f, child.key) for f in child.finals)))
        return E.conj(*parts)

    # -- pass 2: transitions -----------------------------------------------------------

    def group_variables(self) -> dict[str, dict[str, Variable]]:
        """The variables of each group (a region of an AND-state, or the top, with the
        OR-states inside it): one flat level, so their names are unique in it."""
        out: dict[str, dict[str, Variable]] = {}
        for r in self.regions.values():
            g = r.group().key
            ast = MachineAst(self.m.name, (), r.var_decls, (), (), self.m.span)
            seen = out.setdefault(g, {})
            for name, v in _variables(ast, _Declarations(), self.errors).items():
                if name in seen:
                    span = next(d.name.span for d in r.var_decls if d.name.text == name)
                    self.errors.add(f"variable '{name}' is declared twice in region "
                                    f"{g}", span,
                                    "the regions of one level share their variables")
                seen.setdefault(name, v)
        return out

    def lower_region(self, info: _Info, variables: dict[str, dict[str, Variable]],
                     own_vars: dict[str, list[Variable]]) -> Region:
        pool = variables.get(info.group().key, {})
        transitions: list[HTransition] = []
        for t in info.transitions:
            transitions.append(self.lower_transition(t, info, pool))
        refinements = []
        for state, (children, parallel, span) in info.refinements.items():
            regions = tuple(self.lower_region(c, variables, own_vars) for c in children)
            refinements.append((state, Refinement(regions, parallel, span)))
        return Region(info.key, tuple(info.states), tuple(info.initial), tuple(transitions),
                      tuple(refinements), frozenset(info.finals),
                      tuple(own_vars.get(info.key, ())))

    def lower_transition(self, t: TransitionAst, info: _Info,
                         pool: dict[str, Variable]) -> HTransition:
        errors = self.errors

        def in_state(node: Node, errs: _Errors) -> E.Expr:
            if node.value is None:
                return self.done(info, t.source.text, node.span)
            return self.resolve_state(node.value, node.span)  # type: ignore[arg-type]

        scope = make_scope(self.m.name.text, self.inputs + self.outputs, self.outputs, pool,
                           tuple(info.states), in_state=in_state)
        guard: E.Expr = E.TRUE
        if t.guard is not None:
            guard = _lower_expr(_with_done(t.guard, scope.inputs, pool), scope, errors)
        out_scope = make_scope(self.m.name.text, self.inputs, self.outputs, pool)
        outputs = _emitted(t, out_scope, self.decls, errors)
        assigns = _assignments(t, out_scope, errors)
        refined = set(info.refinements)
        if t.history and t.target.text not in refined:
            errors.add(f"history transition into '{t.target.text}', which is not refined",
                       t.history, "'history' resumes the refinement of the target state; "
                       "an unrefined state has nothing to resume")
        if t.preemptive and t.source.text not in refined:
            errors.add(f"preemptive transition from '{t.source.text}', which is not refined",
                       t.preemptive, "'preemptive' stops the refinement of the source state "
                       "from reacting; an unrefined state has none")
        return HTransition(t.source.text, t.target.text, guard, outputs, t.is_else, assigns,
                           t.span.line, t.span, t.history is not None,
                           t.preemptive is not None)

    # -- signals between regions ---------------------------------------------------------

    def check_signals(self, top: Region) -> None:
        """Guards read the inputs, and the outputs of parallel regions only; parallel
        regions emit different signals (as the members of a composition)."""
        emitters: dict[str, list[str]] = {}
        regions = {r.key: r for r in _walk(top)}
        for r in regions.values():
            for t in r.transitions:
                for o in t.outputs:
                    emitters.setdefault(signal_of(o), [])
                    if r.key not in emitters[signal_of(o)]:
                        emitters[signal_of(o)].append(r.key)
        outputs = set(self.outputs)
        for key, info in self.regions.items():
            for written, ht in zip(info.transitions, regions[key].transitions, strict=True):
                for x in sorted(E.signals_of(ht.guard) & outputs):
                    span = _name_span(written.guard, signal_of(x)) or written.span
                    who = emitters.get(signal_of(x), [])
                    if not who:
                        self.errors.add(f"'{signal_of(x)}' is an output of "
                                        f"{self.m.name.text} that no region emits; a guard "
                                        "reads the inputs, and the outputs of parallel "
                                        "regions", span)
                    for q in who:
                        if not self.parallel(info, self.regions[q]):
                            self.errors.add(
                                f"'{signal_of(x)}' is read in region {key} and emitted in "
                                f"region {q}, which is not parallel to it", span,
                                "a guard reads the outputs of parallel regions only (the "
                                "regions of one AND-state)")
                            break
        for info in self.regions.values():
            for state, (children, parallel, _sp) in info.refinements.items():
                if not parallel:
                    continue
                owner: dict[str, str] = {}
                for c in children:
                    below = {k for k in regions if self.regions[k].chain()[:len(c.chain())]
                             == c.chain()}
                    for sig, who in emitters.items():
                        if not below & set(who):
                            continue
                        if sig in owner:
                            self.errors.add(f"'{sig}' is emitted in both regions "
                                            f"{owner[sig]} and {c.key} of state '{state}'",
                                            c.key_span, "as in a composition, one region "
                                            "emits each signal; rename one")
                        owner.setdefault(sig, c.key)

    @staticmethod
    def parallel(a: _Info, b: _Info) -> bool:
        ca, cb = a.chain(), b.chain()
        i = 0
        while i < min(len(ca), len(cb)) and ca[i] is cb[i]:
            i += 1
        if i == len(ca) or i == len(cb):
            return False  # one contains the other
        return ca[i].parent_state == cb[i].parent_state and ca[i].parallel


def _walk(r: Region) -> Iterable[Region]:
    yield r
    for _s, ref in r.refinements:
        for c in ref.regions:
            yield from _walk(c)


def _with_done(node: Node, signals: tuple[str, ...], variables: dict[str, Variable]) -> Node:
    """``node`` with the name ``done`` (when no signal or variable has it) as the ``in``
    node without a path that the resolver reads as "the refinement is done"."""
    if node.kind == "name" and node.value == ("done",) and "done" not in variables and \
            "done" not in {signal_of(s) for s in signals}:
        return Node("in", node.span, None)
    if not node.children:
        return node
    return replace(node, children=tuple(_with_done(c, signals, variables)
                                        for c in node.children))


def _name_span(node: Node | None, name: str) -> Span | None:
    if node is None:
        return None
    if node.kind == "name" and node.value == (name,):
        return node.span
    for c in node.children:
        found = _name_span(c, name)
        if found is not None:
            return found
    return None


def _map_atoms(f: F.Formula, fn: _AtomMap) -> F.Formula:
    if isinstance(f, F.Atom):
        return F.Atom(fn(f.expr))
    if isinstance(f, F.Quantified):
        return F.Quantified(f.path, _map_atoms(f.arg, fn))  # type: ignore[arg-type]
    if isinstance(f, (F.Not, F.Next, F.Always, F.Eventually)):
        return type(f)(_map_atoms(f.arg, fn))
    return type(f)(_map_atoms(f.left, fn), _map_atoms(f.right, fn))


class _AtomMap:
    """``InState(state, region)`` atoms as the configurations they stand for."""

    def __init__(self, flat: Flattened):
        self.flat = flat

    def __call__(self, e: E.Expr) -> E.Expr:
        if isinstance(e, E.InState) and e.member is not None:
            return self.flat.atom(e.member, e.state)
        if isinstance(e, E.Not):
            return E.Not(self(e.arg))
        if isinstance(e, (E.And, E.Or)):
            return type(e)(tuple(self(a) for a in e.args))
        if isinstance(e, E.Compare):
            return E.Compare(e.op, self(e.left), self(e.right))
        return e


def lower_hierarchical(m: MachineAst, errors_out: list[Diagnostic], visible: Iterable[str] = ()
                       ) -> tuple[Flattened | None, list[CheckSpec]]:
    """The flat machine of one hierarchical ``machine`` block (None if it has errors),
    and its checks."""
    errors = _Errors()
    reader = _Reader(m, errors)
    top_info = reader.collect_top()
    variables = reader.group_variables()
    own_vars: dict[str, list[Variable]] = {}
    for info in reader.regions.values():
        g = variables.get(info.group().key, {})
        own_vars[info.key] = [g[d.name.text] for d in info.var_decls if d.name.text in g]
    top = reader.lower_region(top_info, variables, own_vars)
    if not errors.items:
        reader.check_signals(top)
    if errors.items:
        errors_out.extend(errors.items)
        return None, []
    h = HierarchicalMachine(m.name.text, reader.inputs, reader.outputs, top,
                            reader.decls.stutter, m.span)
    try:
        flat = flatten_hierarchy(h)
    except HierarchyError as err:
        errors_out.append(Diagnostic(str(err), err.span, "break the loop, or make a region "
                                     "on it emit the loop signal whatever the others do"))
        return None, []
    except ModelError as err:
        errors_out.extend(Diagnostic(d.message, m.name.span) for d in err.diagnostics)
        return None, []
    machine = flat.machine
    members = {r.key: tuple(r.states) for r in reader.regions.values()}
    scope = make_scope(m.name.text, machine.inputs, machine.outputs,
                       {v.name: v for v in machine.variables}, (), True, members,
                       in_state=lambda node, errs: reader.resolve_state(
                           node.value or ("done",), node.span))  # type: ignore[arg-type]
    checks = with_fairness([_lower_check(c, m.name.text, scope, errors, visible)
                            for c in m.checks], m.fairness, scope, errors)
    errors_out.extend(errors.items)
    if errors.items:
        return None, []
    to_flat = _AtomMap(flat)
    out: list[CheckSpec] = []
    for c in checks:
        if c is None:
            continue
        arg = c.arg if c.arg is None or isinstance(c.arg, str) else to_flat(c.arg)
        formula = _map_atoms(c.formula, to_flat) if c.formula is not None else None
        out.append(replace(c, arg=arg, formula=formula,
                           fairness=tuple(to_flat(g) for g in c.fairness)))
    return flat, out
