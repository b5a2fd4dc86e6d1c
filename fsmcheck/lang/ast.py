"""The syntax tree of a ``.fsm`` file: what was written, where, before names are resolved."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import Source, Span


@dataclass(frozen=True, slots=True)
class Name:
    text: str
    span: Span


@dataclass(frozen=True, slots=True)
class Node:
    """An expression as written.

    ``kind`` is one of ``name`` (``value`` the dotted parts as a tuple), ``int``,
    ``bool``, ``not``, ``neg``, ``and``, ``or``, ``cmp`` and ``arith`` (``value`` the
    operator).
    """

    kind: str
    span: Span
    value: object = None
    children: tuple[Node, ...] = ()


@dataclass(frozen=True, slots=True)
class Decl:
    """``input``, ``output``, ``states``, ``initial`` (``names``) or ``stutter``.

    For ``input`` and ``output``, ``values`` has one entry per name: the values of an
    enumerated signal (``x : {a, b}``), or None for a pure signal.
    """

    kind: str
    names: tuple[Name, ...]
    span: Span
    values: tuple[tuple[Name, ...] | None, ...] = ()


@dataclass(frozen=True, slots=True)
class VarDecl:
    name: Name
    is_bool: bool
    low: int
    high: int
    initial: int | bool
    init_span: Span
    span: Span


@dataclass(frozen=True, slots=True)
class TransitionAst:
    source: Name
    target: Name
    guard: Node | None
    is_else: bool
    outputs: tuple[Name, ...]
    assignments: tuple[tuple[Name, Node], ...]
    span: Span
    else_span: Span | None = None  # the word `else`, for errors about it
    # One entry per output: the value after `=` (`/ y = p`), or None (`/ y`).
    output_values: tuple[Name | None, ...] = ()
    # Hierarchical machines (docs/statecharts.md): the words `history` and `preemptive`
    # after the target, where written.
    history: Span | None = None
    preemptive: Span | None = None


@dataclass(frozen=True, slots=True)
class CheckAst:
    """``check [not] KIND ARG``; ``text`` is everything after ``check``."""

    kind: str
    negated: bool
    arg: Node | Name | str | None
    arg_span: Span | None
    text: str
    span: Span


@dataclass(frozen=True, slots=True)
class MachineAst:
    name: Name
    decls: tuple[Decl, ...]
    variables: tuple[VarDecl, ...]
    transitions: tuple[TransitionAst, ...]
    checks: tuple[CheckAst, ...]
    span: Span
    fairness: tuple[Node, ...] = ()  # `fair GUARD` declarations
    refinements: tuple[RefinementAst, ...] = ()  # `STATE { ... }` (docs/statecharts.md)


@dataclass(frozen=True, slots=True)
class RegionAst:
    """The body of a refinement, or one ``region NAME { ... }`` of an AND-state.

    It is written like a machine without signal declarations: ``decls`` holds its
    ``states``, ``initial`` and ``final`` lines. ``name`` is None for the body of an
    OR-state (one machine written directly inside the refined state).
    """

    name: Name | None
    decls: tuple[Decl, ...]
    variables: tuple[VarDecl, ...]
    transitions: tuple[TransitionAst, ...]
    refinements: tuple[RefinementAst, ...]
    regions: tuple[RegionAst, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class RefinementAst:
    """``STATE { ... }``: the state ``state`` refined by ``body``."""

    state: Name
    body: RegionAst
    span: Span


@dataclass(frozen=True, slots=True)
class InstanceAst:
    alias: Name | None
    machine: Name
    renames: tuple[tuple[Name, Name], ...]
    span: Span


@dataclass(frozen=True, slots=True)
class SystemAst:
    name: Name
    compose: tuple[tuple[bool, tuple[InstanceAst, ...], Span], ...]
    hides: tuple[Name, ...]
    checks: tuple[CheckAst, ...]
    span: Span
    fairness: tuple[Node, ...] = ()  # `fair GUARD` declarations


@dataclass(frozen=True, slots=True)
class ImportAst:
    path: str
    span: Span


@dataclass(frozen=True, slots=True)
class FileAst:
    source: Source
    imports: tuple[ImportAst, ...] = ()
    machines: tuple[MachineAst, ...] = ()
    systems: tuple[SystemAst, ...] = ()
    order: tuple[str, ...] = field(default=())  # machine and system names as written
    hybrids: tuple[HybridAst, ...] = ()


# -- hybrid automata (lang/hybrid_parse.py builds them, lang/lower_hybrid.py lowers) ------
# Their expressions are Nodes too, with the kind ``real`` for a number (a Fraction).


@dataclass(frozen=True, slots=True)
class ModeAst:
    name: Name
    flows: tuple[tuple[Name, Node], ...]  # x' = e
    invariants: tuple[Node, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class JumpAst:
    source: Name
    target: Name
    guard: Node | None
    outputs: tuple[Name, ...]
    resets: tuple[tuple[Name, Node], ...]
    span: Span


@dataclass(frozen=True, slots=True)
class HybridCheckAst:
    """``check [not] zeno`` or ``check always|never COND [up to K jumps]``."""

    check: CheckAst
    jumps: int | None = None


@dataclass(frozen=True, slots=True)
class HybridAst:
    name: Name
    decls: tuple[Decl, ...]  # input, output, initial
    params: tuple[tuple[Name, Node], ...]
    variables: tuple[tuple[Name, Node], ...]  # cont x : real = e
    modes: tuple[ModeAst, ...]
    jumps: tuple[JumpAst, ...]
    regularize: tuple[Node, ...]
    checks: tuple[HybridCheckAst, ...]
    span: Span


def is_hierarchical(m: MachineAst) -> bool:
    """Whether ``m`` uses the hierarchical extension (docs/statecharts.md)."""
    def uses_in(n: Node | None) -> bool:
        return n is not None and (n.kind == "in" or any(uses_in(c) for c in n.children))

    return bool(m.refinements) or any(
        t.history or t.preemptive or uses_in(t.guard) for t in m.transitions)
