"""Syntax tree to model: names resolved, types checked, every semantic error located.

Errors are collected, not raised one at a time, so that a file with three mistakes
gets three diagnostics in one run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace

from ..errors import Diagnostic, ModelError, Span, did_you_mean
from ..model import expr as E
from ..model.machine import Assignment, Machine, Transition, Variable, resolve_else
from ..model.signals import groups, quoted_value, signal_of, value_text, valued, values_of
from .ast import CheckAst, MachineAst, Name, Node, TransitionAst
from .formula import Formula, parse_formula


@dataclass(frozen=True, slots=True)
class CheckSpec:
    """One ``check`` line, resolved against its subject."""

    subject: str
    kind: str
    negated: bool
    arg: E.Expr | str | None
    text: str
    span: Span
    formula: Formula | None = None  # `ltl` and `ctl`: the formula, its atoms resolved
    fairness: tuple[E.Expr, ...] = ()  # the `fair` declarations of the block

    @property
    def path(self) -> str:
        return self.span.path

    @property
    def line(self) -> int:
        return self.span.line


class _Errors:
    def __init__(self) -> None:
        self.items: list[Diagnostic] = []

    def add(self, message: str, span: Span | None, hint: str | None = None) -> None:
        self.items.append(Diagnostic(message, span, hint))


@dataclass(frozen=True, slots=True)
class _Scope:
    """What the names in one expression may refer to."""

    machine: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    variables: Mapping[str, Variable]
    states: tuple[str, ...] = ()
    for_check: bool = False  # checks may read outputs and states; guards may not
    # For a system's checks: each member's states (its variables are in `variables`,
    # named `Member.name`).
    members: Mapping[str, tuple[str, ...]] | None = None
    # Enumerated signals readable here: signal -> its valued names (`x` -> `x=a`, ...).
    enums: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # The enumerated outputs, read or not (a guard may not read them: said once).
    output_enums: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    # `in(State)` in a guard of a hierarchical machine (lang/lower_hierarchy.py); None:
    # `in(...)` reads a state name like a check's atom, and is no guard's.
    in_state: Callable[[Node, _Errors], E.Expr] | None = None


def make_scope(machine: str, inputs: tuple[str, ...], outputs: tuple[str, ...],
               variables: Mapping[str, Variable], states: tuple[str, ...] = (),
               for_check: bool = False,
               members: Mapping[str, tuple[str, ...]] | None = None,
               in_state: Callable[[Node, _Errors], E.Expr] | None = None) -> _Scope:
    """A scope, with the enumerated signals read off the valued names."""
    readable = inputs + outputs if for_check else inputs
    return _Scope(machine, inputs, outputs, variables, states, for_check, members,
                  groups(readable), groups(outputs), in_state)


def _enum_signal(node: Node, scope: _Scope) -> str | None:
    """The enumerated signal that ``node`` names, if it is one readable here."""
    if node.kind != "name" or len(node.value) != 1:  # type: ignore[arg-type]
        return None
    name: str = node.value[0]  # type: ignore[index]
    return name if name in scope.enums else None


def _lower_enum_compare(op: str, signal: str, other: Node, node: Node, scope: _Scope,
                        errors: _Errors) -> E.Expr:
    """``x == a`` (x present with value a) and ``x != a`` (its negation)."""
    if op not in ("==", "!="):
        errors.add(f"'{signal}' is an enumerated signal; it can only be compared with "
                   "'==' or '!='", node.span)
        return E.FALSE
    value: str | None = None
    if other.kind == "name" and len(other.value) == 1:  # type: ignore[arg-type]
        value = other.value[0]  # type: ignore[index]
    elif other.kind == "int" or other.kind == "str":
        value = str(other.value)
    values = values_of(scope.enums[signal])
    if value is None:
        errors.add(f"compare the enumerated signal '{signal}' with one of its values",
                   other.span, "its values are " + ", ".join(value_text(v) for v in values))
        return E.FALSE
    if value not in values:
        errors.add(f"{quoted_value(value)} is not a value of '{signal}'", other.span,
                   did_you_mean(value, values) or
                   "its values are " + ", ".join(value_text(v) for v in values))
        return E.FALSE
    atom = E.Signal(valued(signal, value))
    return atom if op == "==" else E.Not(atom)


def _lower_expr(node: Node, scope: _Scope, errors: _Errors, want: str = "bool") -> E.Expr:
    """``node`` as a model expression of type ``want`` (``bool`` or ``int``)."""
    kind = node.kind
    if kind == "bool":
        if want == "int":
            errors.add("expected a number, found a condition", node.span)
        return E.Const(bool(node.value))
    if kind == "int":
        if want == "bool":
            errors.add("expected a condition, found a number", node.span,
                       "compare it, for example 'count == 3'")
        return E.IntLit(int(node.value))  # type: ignore[call-overload]
    if kind == "name":
        return _lower_name(node, scope, errors, want)
    if kind == "in":
        return _lower_in(node, scope, errors, want)
    if kind == "not":
        return E.Not(_lower_expr(node.children[0], scope, errors, "bool"))
    if kind == "neg":
        return E.Neg(_lower_expr(node.children[0], scope, errors, "int"))
    if kind in ("and", "or"):
        if want == "int":
            errors.add("expected a number, found a condition", node.span)
        args = tuple(_lower_expr(c, scope, errors, "bool") for c in node.children)
        return E.And(args) if kind == "and" else E.Or(args)
    if kind == "arith":
        if want == "bool":
            errors.add("expected a condition, found a number", node.span)
        op = str(node.value)
        left = _lower_expr(node.children[0], scope, errors, "int")
        right = _lower_expr(node.children[1], scope, errors, "int")
        return E.Arith(op, left, right)  # type: ignore[arg-type]
    if kind == "str":
        errors.add("a quoted value is only meaningful compared with an enumerated signal",
                   node.span,
                   "for example 'x == \"a b\"'")
        return E.FALSE
    if kind == "cmp":
        if want == "int":
            errors.add("expected a number, found a comparison", node.span)
        op = str(node.value)
        left_node, right_node = node.children
        for a, b in ((left_node, right_node), (right_node, left_node)):
            sig = _enum_signal(a, scope)
            if sig is not None:
                return _lower_enum_compare(op, sig, b, node, scope, errors)
            parts = a.value if a.kind == "name" else ()
            assert isinstance(parts, tuple)
            if not scope.for_check and len(parts) == 1 and parts[0] in scope.output_enums:
                errors.add(f"'{parts[0]}' is an output of {scope.machine}; a guard reads "
                           "inputs only", a.span)
                return E.FALSE
        pure = _pure_signal_against_number(left_node, right_node, scope)
        if pure is not None:
            errors.add(f"'{pure}' is a pure signal: it is present or absent, with no value "
                       "to compare", node.span,
                       f"test that it is present by naming it ('{pure}'), absent with "
                       f"'!{pure}'")
            return E.FALSE
        side = "int"
        if op in ("==", "!=") and (_is_boolean(left_node, scope) or
                                   _is_boolean(right_node, scope)):
            side = "bool"
        left = _lower_expr(left_node, scope, errors, side)
        right = _lower_expr(right_node, scope, errors, side)
        return E.Compare(op, left, right)  # type: ignore[arg-type]
    raise AssertionError(kind)  # pragma: no cover


def _pure_signal_against_number(left: Node, right: Node, scope: _Scope) -> str | None:
    """The pure signal a comparison compares with a number (``timeR == 1``), if it
    does: a mistake worth its own message, since such a signal has no value."""
    for a, b in ((left, right), (right, left)):
        parts = a.value if a.kind == "name" else ()
        if b.kind == "int" and isinstance(parts, tuple) and len(parts) == 1:
            name = str(parts[0])
            readable = name in scope.inputs or (scope.for_check and name in scope.outputs)
            if readable and name not in scope.variables and name not in scope.enums:
                return name
    return None


def _lower_in(node: Node, scope: _Scope, errors: _Errors, want: str) -> E.Expr:
    """``in(State)``: the current state is ``State`` (docs/statecharts.md)."""
    if want == "int":
        errors.add("expected a number, found a condition", node.span)
    if scope.in_state is not None:
        return scope.in_state(node, errors)
    if not scope.for_check:
        errors.add(f"'in(...)' in a guard reads a state of a hierarchical machine; "
                   f"{scope.machine} has no refined state", node.span,
                   "a guard of a flat machine reads its inputs and variables")
        return E.FALSE
    as_name = Node("name", node.span, node.value)
    atom = _lower_name(as_name, scope, errors, "bool")
    if not isinstance(atom, (E.InState, E.Const)):
        errors.add(f"'{'.'.join(node.value)}' is not a state of "  # type: ignore[arg-type]
                   f"{scope.machine}", node.span)
        return E.FALSE
    return atom


def _is_boolean(node: Node, scope: _Scope) -> bool:
    if node.kind in ("bool", "not", "and", "or", "cmp"):
        return True
    if node.kind == "name" and (len(node.value) == 1  # type: ignore[arg-type]
                                or scope.members is not None):
        name = ".".join(node.value)  # type: ignore[arg-type]
        if scope.members is not None and name not in scope.variables:
            owners = [v for v in scope.variables if v.endswith("." + name)]
            name = owners[0] if len(owners) == 1 else name
        v = scope.variables.get(name)
        return v.is_bool if v else name in scope.inputs or name in scope.outputs
    return False


def _lower_name(node: Node, scope: _Scope, errors: _Errors, want: str) -> E.Expr:
    parts: tuple[str, ...] = node.value  # type: ignore[assignment]
    if scope.members is not None:
        member_atom = _lower_member_name(parts, node, scope, errors)
        if member_atom is not None:
            return member_atom
        if len(parts) >= 2:
            parts = (".".join(parts),)  # a variable `Member.name`
        elif parts[0] not in scope.variables:
            owners = [v for v in scope.variables if v.endswith("." + parts[0])]
            if len(owners) == 1:  # a variable only one member has may be written alone
                parts = (owners[0],)
    if len(parts) > 1:
        if scope.for_check and len(parts) == 2 and parts[0] == scope.machine:
            parts = parts[1:]
        else:
            errors.add(f"'{'.'.join(parts)}' names a member of a system, but "
                       f"{scope.machine} is a machine", node.span)
            return E.FALSE
    name = parts[0]
    var = scope.variables.get(name)
    if var is None and name in scope.enums:
        if want == "int":
            errors.add(f"'{name}' is a signal, not a number", node.span)
            return E.IntLit(0)
        return E.disj(*(E.Signal(n) for n in scope.enums[name]))  # present, any value
    is_signal = name in scope.inputs or (scope.for_check and name in scope.outputs)
    is_state = scope.for_check and name in scope.states
    if var is not None:
        if want == "int" and var.is_bool:
            errors.add(f"variable '{name}' is a bool; expected a number", node.span)
        if want == "bool" and not var.is_bool:
            errors.add(f"variable '{name}' is a number; expected a condition", node.span,
                       f"compare it, for example '{name} == 0'")
        return E.Var(name)
    if want == "int" and (is_signal or is_state):
        errors.add(f"'{name}' is a signal, not a number", node.span)
        return E.IntLit(0)
    if is_signal and is_state:
        errors.add(f"'{name}' is both a signal and a state of {scope.machine}", node.span,
                   f"write '{scope.machine}.{name}' for the state")
        return E.FALSE
    if is_signal:
        return E.Signal(name)
    if is_state:
        return E.InState(name)
    if not scope.for_check and name in {signal_of(o) for o in scope.outputs}:
        errors.add(f"'{name}' is an output of {scope.machine}; a guard reads inputs only",
                   node.span)
        return E.FALSE
    pool: list[str] = [*dict.fromkeys(map(signal_of, scope.inputs)), *scope.variables]
    if scope.for_check:
        pool += [*dict.fromkeys(map(signal_of, scope.outputs)), *scope.states]
    what = "name" if scope.for_check else "signal"
    errors.add(f"undeclared {what} '{name}' in {scope.machine}", node.span,
               did_you_mean(name, pool) or
               (f"declare it with 'input {name}'" if not scope.for_check else None))
    return E.FALSE


def _lower_member_name(parts: tuple[str, ...], node: Node, scope: _Scope,
                       errors: _Errors) -> E.Expr | None:
    """In a system's check: ``Member.state``, or a state name that only one member has
    (None when the name is something else: a signal or a ``Member.variable``)."""
    assert scope.members is not None
    if len(parts) >= 2:  # `Member.state`, `Member.Inner.state` (a nested system), or a variable
        if ".".join(parts) in scope.variables:
            return None
        member, name = ".".join(parts[:-1]), parts[-1]
        if member not in scope.members:
            errors.add(f"'{member}' is not a member of {scope.machine}", node.span,
                       did_you_mean(member, scope.members))
            return E.FALSE
        if name in scope.members[member]:
            return E.InState(name, member)
        pool = [*scope.members[member],
                *(v[len(member) + 1:] for v in scope.variables if v.startswith(member + "."))]
        errors.add(f"'{name}' is not a state or variable of {member}", node.span,
                   did_you_mean(name, pool))
        return E.FALSE
    name = parts[0]
    owners = [m for m, states in scope.members.items() if name in states]
    if not owners:
        return None
    if name in scope.inputs or name in scope.outputs or len(owners) > 1:
        what = "a signal and a state" if len(owners) == 1 else "a state of several members"
        errors.add(f"'{name}' is {what} in {scope.machine}", node.span,
                   f"write '{owners[0]}.{name}' for the state")
        return E.FALSE
    return E.InState(name, owners[0])


def _check_names_unique(names: Iterable[Name], what: str, errors: _Errors) -> None:
    seen: dict[str, Name] = {}
    for n in names:
        if n.text in seen:
            first = seen[n.text].span
            errors.add(f"{what} '{n.text}' is declared twice", n.span,
                       f"first declared at line {first.line}")
        else:
            seen[n.text] = n


@dataclass(slots=True)
class _Declarations:
    """The declaration lines of one ``machine`` block, gathered."""

    inputs: list[Name] = field(default_factory=list)
    outputs: list[Name] = field(default_factory=list)
    states: list[Name] | None = None  # None: no 'states' line
    initial: list[Name] = field(default_factory=list)
    stutter: bool = False
    domains: dict[str, tuple[Name, ...]] = field(default_factory=dict)  # enumerated: values

    def encoded(self, names: list[Name]) -> tuple[str, ...]:
        """The signal names of the machine: ``x=a, x=b`` for ``x : {a, b}``."""
        out: dict[str, None] = {}
        for n in names:
            if n.text in self.domains:
                out.update(dict.fromkeys(valued(n.text, v.text) for v in self.domains[n.text]))
            else:
                out[n.text] = None
        return tuple(out)


def _declarations(m: MachineAst, errors: _Errors) -> _Declarations:
    """The signals, states, initial states and stuttering a machine declares; names
    declared twice, values listed twice and signals both input and output reported."""
    decls = _Declarations()
    for d in m.decls:
        if d.kind in ("input", "output"):
            (decls.inputs if d.kind == "input" else decls.outputs).extend(d.names)
            for n, values in zip(d.names, d.values or [None] * len(d.names), strict=True):
                if values is not None:
                    decls.domains.setdefault(n.text, values)
                    seen_values: dict[str, Name] = {}
                    for val in values:
                        if val.text in seen_values:
                            errors.add(f"value {quoted_value(val.text)} of '{n.text}' is listed "
                                       "twice", val.span,
                                       f"first at column {seen_values[val.text].span.column}")
                        seen_values.setdefault(val.text, val)
        elif d.kind == "states":
            decls.states = [*(decls.states or []), *d.names]
        elif d.kind == "initial":
            decls.initial.extend(d.names)
        elif d.kind == "stutter":
            decls.stutter = True
    _check_names_unique(decls.inputs, "input", errors)
    _check_names_unique(decls.outputs, "output", errors)
    output_names = {o.text for o in decls.outputs}
    for i in decls.inputs:
        if i.text in output_names:
            errors.add(f"signal '{i.text}' is declared both input and output", i.span)
    if decls.states is not None:
        _check_names_unique(decls.states, "state", errors)
    return decls


def _variables(m: MachineAst, decls: _Declarations, errors: _Errors) -> dict[str, Variable]:
    """The machine's variables by name, their ranges and initial values checked.

    A variable with a bad declaration is still entered (with a harmless initial value),
    so that its uses are not reported again as unknown names; the machine is not built
    anyway.
    """
    name = m.name.text
    signals = {n.text for n in (*decls.inputs, *decls.outputs)}
    variables: dict[str, Variable] = {}
    for v in m.variables:
        if v.name.text in variables:
            errors.add(f"variable '{v.name.text}' is declared twice", v.name.span)
            continue
        if v.name.text in signals:
            errors.add(f"'{v.name.text}' is already a signal of {name}", v.name.span)
        if not v.is_bool and v.low > v.high:
            errors.add(f"empty range {v.low}..{v.high} for variable '{v.name.text}'", v.span)
            variables[v.name.text] = Variable(v.name.text, v.low, v.low, v.low)
            continue
        if v.is_bool != isinstance(v.initial, bool) or (
            not v.is_bool and not v.low <= int(v.initial) <= v.high
        ):
            shown = str(v.initial).lower()
            if v.is_bool:
                errors.add(f"initial value {shown} of '{v.name.text}' is not a bool",
                           v.init_span, "write 'true' or 'false'")
            elif isinstance(v.initial, bool):
                errors.add(f"initial value {shown} of '{v.name.text}' is not a number",
                           v.init_span, f"'{v.name.text}' ranges over {v.low}..{v.high}")
            else:
                errors.add(f"initial value {shown} of '{v.name.text}' is outside its range "
                           f"{v.low}..{v.high}", v.init_span)
            variables[v.name.text] = Variable(v.name.text, v.low, v.high,
                                              False if v.is_bool else v.low, v.is_bool)
            continue
        variables[v.name.text] = Variable(v.name.text, v.low, v.high, v.initial, v.is_bool)
    return variables


def _states(m: MachineAst, decls: _Declarations, errors: _Errors) -> list[str]:
    """The machine's states: the declared list, or the order of first appearance (then
    every state named is one); the initial states checked."""
    name = m.name.text
    if decls.states is not None:
        states = [s.text for s in decls.states]
        known = set(states)
        for n in decls.initial:
            if n.text not in known:
                errors.add(f"initial state '{n.text}' is not in 'states'", n.span,
                           did_you_mean(n.text, states))
    else:
        order: dict[str, None] = {}
        for n in decls.initial:
            order.setdefault(n.text)
        for t in m.transitions:
            order.setdefault(t.source.text)
            order.setdefault(t.target.text)
        states = list(order)
    _check_names_unique(decls.initial, "initial state", errors)
    if not decls.initial:
        errors.add(f"machine {name} has no initial state", m.name.span,
                   "add a line 'initial STATE'")
    return states


def _emitted(t: TransitionAst, scope: _Scope, decls: _Declarations,
             errors: _Errors) -> frozenset[str]:
    """The output signals a transition emits (``y = p`` as the valued name ``y=p``)."""
    name = scope.machine
    output_names = {o.text for o in decls.outputs}
    outs: list[str] = []
    emitted: dict[str, Name] = {}
    for o, ov in zip(t.outputs, t.output_values or [None] * len(t.outputs), strict=True):
        if o.text in scope.output_enums:
            choices = [v.text for v in decls.domains[o.text]]
            if ov is None:
                errors.add(f"'{o.text}' is an enumerated output; say which value it "
                           "has", o.span,
                           f"write '{o.text} = {value_text(choices[0])}' (its values are "
                           + ", ".join(value_text(v) for v in choices) + ")")
            elif ov.text not in choices:
                errors.add(f"{quoted_value(ov.text)} is not a value of '{o.text}'",
                           ov.span, did_you_mean(ov.text, choices) or
                           "its values are " + ", ".join(value_text(v) for v in choices))
            elif o.text in emitted:
                errors.add(f"'{o.text}' is given two values in one reaction", o.span,
                           f"it is already emitted at column {emitted[o.text].span.column}")
            else:
                emitted[o.text] = o
                outs.append(valued(o.text, ov.text))
            continue
        if ov is not None and o.text in output_names:
            errors.add(f"'{o.text}' is a pure output; it has no value", ov.span,
                       f"declare its values, e.g. 'output {o.text} : "
                       f"{{{value_text(ov.text)}, ...}}'")
            continue
        if o.text not in output_names:
            if o.text in scope.inputs or o.text in groups(scope.inputs):
                errors.add(f"'{o.text}' is an input of {name}; only outputs can be "
                           "emitted", o.span)
            else:
                errors.add(f"'{o.text}' is not declared as an output of {name}", o.span,
                           did_you_mean(o.text, output_names) or
                           f"declare it with 'output {o.text}'")
        outs.append(o.text)
    return frozenset(outs)


def _assignments(t: TransitionAst, scope: _Scope, errors: _Errors) -> tuple[Assignment, ...]:
    """The ``do`` part of a transition: each target a variable, assigned once, the value
    of its type."""
    out: list[Assignment] = []
    assigned: set[str] = set()
    for target, value in t.assignments:
        var = scope.variables.get(target.text)
        if var is None:
            errors.add(f"'{target.text}' is not a variable of {scope.machine}", target.span,
                       did_you_mean(target.text, scope.variables))
            continue
        if target.text in assigned:
            errors.add(f"'{target.text}' is assigned twice in one transition", target.span)
        assigned.add(target.text)
        rhs = _lower_expr(value, scope, errors, "bool" if var.is_bool else "int")
        out.append(Assignment(target.text, rhs))
    return tuple(out)


def _transitions(m: MachineAst, scope: _Scope, decls: _Declarations,
                 errors: _Errors) -> list[Transition]:
    """The machine's transitions, states, guards and outputs resolved (``else`` kept as
    such; at most one per state)."""
    transitions: list[Transition] = []
    else_seen: dict[str, Span] = {}
    for t in m.transitions:
        for n, role in ((t.source, "source of a transition"),
                        (t.target, "target of a transition")):
            if decls.states is not None and n.text not in scope.states:
                errors.add(f"unknown state '{n.text}' ({role}); it is not in 'states'",
                           n.span, did_you_mean(n.text, scope.states) or
                           f"add it to the 'states' line of {scope.machine}")
        if t.is_else:
            if t.source.text in else_seen:
                errors.add(f"two 'else' transitions leave state '{t.source.text}'",
                           t.else_span or t.span,
                           f"the first is at line {else_seen[t.source.text].line}")
            else:
                else_seen[t.source.text] = t.span
        guard = _lower_expr(t.guard, scope, errors) if t.guard is not None else E.TRUE
        outputs = _emitted(t, scope, decls, errors)
        transitions.append(Transition(t.source.text, t.target.text, guard, outputs,
                                      t.is_else, _assignments(t, scope, errors),
                                      t.span.line, t.span))
    return transitions


def lower_machine(
    m: MachineAst, errors_out: list[Diagnostic], visible: Iterable[str] = ()
) -> tuple[Machine | None, list[CheckSpec]]:
    """Build the :class:`Machine` of one ``machine`` block (None if it has errors)."""
    errors = _Errors()
    name = m.name.text
    decls = _declarations(m, errors)
    variables = _variables(m, decls, errors)
    states = _states(m, decls, errors)
    scope = make_scope(name, decls.encoded(decls.inputs), decls.encoded(decls.outputs),
                       variables, tuple(states))
    transitions = _transitions(m, scope, decls, errors)
    check_scope = make_scope(name, scope.inputs, scope.outputs, variables, tuple(states),
                             True)
    checks = with_fairness([_lower_check(c, name, check_scope, errors, visible)
                            for c in m.checks], m.fairness, check_scope, errors)

    errors_out.extend(errors.items)
    if errors.items:
        return None, []
    try:
        machine = Machine(name, scope.inputs, scope.outputs, tuple(states),
                          tuple(n.text for n in decls.initial), resolve_else(transitions),
                          decls.stutter, tuple(variables.values()), m.span)
    except ModelError as err:  # the checks above should have caught it; say where anyway
        errors_out.extend(Diagnostic(d.message, m.name.span) for d in err.diagnostics)
        return None, []
    return machine, [c for c in checks if c is not None]


def with_fairness(checks: list[CheckSpec | None], fairness: Iterable[Node], scope: _Scope,
                  errors: _Errors) -> list[CheckSpec | None]:
    """``checks``, each with the block's ``fair`` guards (read like a check's atoms)."""
    guards = tuple(_lower_expr(g, scope, errors) for g in fairness)
    if not guards:
        return checks
    return [None if c is None else replace(c, fairness=guards) for c in checks]


def _lower_check(c: CheckAst, subject: str, scope: _Scope, errors: _Errors,
                 visible: Iterable[str]) -> CheckSpec | None:
    arg: E.Expr | str | None = None
    if c.kind in ("never", "always"):
        assert isinstance(c.arg, Node)
        arg = _lower_expr(c.arg, scope, errors)
    elif c.kind == "reachable":
        assert isinstance(c.arg, Node)
        parts: tuple[str, ...] = c.arg.value  # type: ignore[assignment]
        if scope.members is not None:  # a system: `Member.state`
            atom = _lower_member_name(parts, c.arg, scope, errors)
            if not isinstance(atom, E.InState):
                if atom is None:
                    errors.add(f"'{'.'.join(parts)}' is not a state of a member of "
                               f"{subject}", c.arg.span, "write 'Member.state'")
                return None
            return CheckSpec(subject, c.kind, c.negated, atom, c.text, c.span)
        target = parts[-1] if len(parts) == 1 or parts[0] == subject else None
        if target is None or target not in scope.states or len(parts) > 2:
            errors.add(f"'{'.'.join(parts)}' is not a state of {subject}", c.arg.span,
                       did_you_mean(parts[-1], scope.states))
        arg = E.InState(parts[-1])
    elif c.kind in ("refines", "simulates", "equivalent"):
        assert isinstance(c.arg, Name)
        pool = list(visible)
        if c.arg.text not in pool:
            errors.add(f"unknown machine '{c.arg.text}'", c.arg.span,
                       did_you_mean(c.arg.text, pool) or
                       "define it in this file, or import the file that defines it: "
                       "'import \"other.fsm\"' at the top of this file")
        arg = c.arg.text
    elif c.kind in ("ltl", "ctl"):
        arg = str(c.arg)
        formula = parse_formula(arg, c.kind, c.arg_span,
                                lambda node: _lower_expr(node, scope, errors), errors.add)
        return CheckSpec(subject, c.kind, c.negated, arg, c.text, c.span, formula)
    return CheckSpec(subject, c.kind, c.negated, arg, c.text, c.span)
