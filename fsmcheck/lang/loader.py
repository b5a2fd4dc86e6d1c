"""Files to specs: reading (safely), imports (relative, confined, cycles detected), lowering.

A :class:`Spec` is one loaded file: the machines it defines, the machines it can see
through ``import``, and its ``check`` lines.

An ``import`` reads only files inside the *import roots*: the directory of the file
loaded, the current directory, and what :func:`use_import_roots` adds (the command
line's paths and ``--allow-import``); a path that leaves them (``/etc/passwd``,
``../../x``, a symbolic link out) is an error that reads nothing. A file that is
imported and does not parse (as ``.fsm`` text, KISS2 or DOT) is never quoted: its errors
say where, not what the file holds, so that a report cannot carry a host's file.

Python state machines (:mod:`fsmcheck.importers.pyclass`) load as one machine each: a
command-line ``pkg.module:ClassName`` in place of a file (the user's own request), and
``import "py:pkg.module:ClassName"`` in a ``.fsm`` file only inside
:func:`allow_python_imports` (``--allow-python``): importing a module runs its code, and
a ``.fsm`` file may come from anyone. What such an import could not read exactly (a
condition computed by the class, so that the model over-approximates it) is collected in
the list :func:`python_notes` returns.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Iterator, Mapping
from contextvars import ContextVar
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import (
    Diagnostic,
    FsmError,
    FsmSemanticError,
    FsmSyntaxError,
    FsmUsageError,
    Source,
    Span,
    did_you_mean,
    read_source,
)
from ..model.machine import Machine
from ..model.system import System
from .ast import FileAst, is_hierarchical
from .lower import CheckSpec, lower_machine
from .lower_system import Machines, lower_system
from .parser import PartialSyntaxError, parse_text

if TYPE_CHECKING:  # loaded by a spec that has one (a small check does not pay for them)
    from ..model.hybrid import HybridAutomaton
    from .hierarchy import Flattened

_ROOTS: ContextVar[tuple[Path, ...]] = ContextVar("import_roots", default=())
_ALLOW_PYTHON: ContextVar[bool] = ContextVar("allow_python", default=False)
_NOTES: ContextVar[list[str] | None] = ContextVar("python_notes", default=None)
PY_PREFIX = "py:"


@contextlib.contextmanager
def allow_python_imports(allowed: bool = True) -> Iterator[list[str]]:
    """Let ``import "py:..."`` lines run Python modules (when ``allowed``), for the loads
    inside the block; yields the list that collects the notes of Python imports."""
    notes: list[str] = []
    token, notes_token = _ALLOW_PYTHON.set(allowed), _NOTES.set(notes)
    try:
        yield notes
    finally:
        _ALLOW_PYTHON.reset(token)
        _NOTES.reset(notes_token)


def _python_spec(ref: str, span: Span | None = None) -> Spec:
    """The spec of a Python state machine: its one machine, and the two checks its
    import implies (``deterministic``, ``receptive``), located at the reference."""
    from ..importers.pyclass import import_python

    imported = import_python(ref)
    machine = imported.machine
    notes = _NOTES.get()
    if notes is not None:
        notes.extend(f"{ref}: {n}" for n in imported.notes)
    source = span.source if span is not None else Source(ref, ref)
    where = span or Span(source, 1, 1, 1, 1 + len(ref))
    checks = tuple(CheckSpec(subject=machine.name, kind=kind, negated=False, arg=None,
                             text=kind, span=where) for kind in ("deterministic", "receptive"))
    return Spec(ref, source, {machine.name: machine}, (machine.name,), checks)


@contextlib.contextmanager
def use_import_roots(paths: Iterable[str | os.PathLike[str]]) -> Iterator[None]:
    """Let imports read below ``paths`` too (directories, or single files), for the
    loads inside the block: the command line's paths and ``--allow-import``."""
    token = _ROOTS.set((*_ROOTS.get(), *(Path(p).resolve() for p in paths)))
    try:
        yield
    finally:
        _ROOTS.reset(token)


def import_roots(path: str | os.PathLike[str] | None) -> tuple[Path, ...]:
    """Where the imports of the file at ``path`` (None: text) may read: its directory,
    the current directory, and the roots of :func:`use_import_roots`."""
    own = [Path(path).resolve().parent] if path is not None else []
    return (*own, Path.cwd().resolve(), *_ROOTS.get())


def inside(path: Path, roots: Iterable[Path]) -> bool:
    """Whether the resolved ``path`` is one of ``roots`` or below one."""
    return any(path == r or path.is_relative_to(r) for r in roots)


@dataclass(frozen=True)
class Spec:
    """One loaded ``.fsm`` file.

    Examples
    --------
    >>> spec = load_text("machine M {\\n initial a\\n a -> a\\n}")
    >>> spec.machine("M").states
    ('a',)
    """

    path: str
    source: Source
    machines: Mapping[str, Machine]
    own: tuple[str, ...]
    checks: tuple[CheckSpec, ...]
    systems: Mapping[str, System] = field(default_factory=dict)  # by name; also in machines
    hybrids: Mapping[str, HybridAutomaton] = field(default_factory=dict)  # this file's
    # Hierarchical machines of this file by name (their flat machines are in machines).
    hierarchies: Mapping[str, Flattened] = field(default_factory=dict)

    def machine(self, name: str) -> Machine:
        """The machine called ``name``; an :class:`FsmUsageError` naming the choices if none."""
        if name in self.machines:
            return self.machines[name]
        if name in self.hybrids:
            raise FsmUsageError(Diagnostic(
                f"'{name}' is a hybrid automaton, not a finite-state machine", None,
                "for a hybrid automaton use 'fsmcheck simulate', 'fsmcheck check' or "
                "'fsmcheck render' (docs/hybrid.md)"))
        known = sorted(self.machines)
        hint = did_you_mean(name, known) or (
            f"the file defines {', '.join(known)}" if known else "the file defines no machine"
        )
        raise FsmUsageError(Diagnostic(f"no machine '{name}' in {self.path}", None, hint))


def _format_spec(path: str) -> Spec:
    """The spec a ``.kiss2``, ``.dot`` or ``.scxml`` file stands for: its one machine, and the two
    checks the format raises, located at its first row or edge, since such a file states
    no properties: ``check deterministic`` (rows or edges may overlap; an ONFSM is not)
    and ``check receptive`` (an incompletely specified or partial machine is not)."""
    from ..importers import dot, kiss2, scxml

    source = read_source(path)
    if path.endswith(".scxml"):
        machine = scxml.load_scxml(source, kiss2.machine_name(path))
        line = next((i for i, text in enumerate(source.text.split("\n"), start=1)
                     if "<scxml" in text), 1)
    elif path.endswith(".kiss2"):
        k = kiss2.read_kiss2(source)
        machine = kiss2.to_machine(k, kiss2.machine_name(path))
        line = k.rows[0].line if k.rows else 1
    else:
        graph = dot.read_dot(source)
        machine = dot.to_machine(graph, kiss2.machine_name(path)).machine
        line = machine.transitions[0].line if machine.transitions else (
            graph.span.line if graph.span else 1)
    span = Span(source, line, 1, line, 1 + len(source.line_text(line).rstrip()))
    checks = tuple(CheckSpec(subject=machine.name, kind=kind, negated=False, arg=None,
                             text=kind, span=span) for kind in ("deterministic", "receptive"))
    return Spec(source.path, source, {machine.name: machine}, (machine.name,), checks)


class _Loader:
    def __init__(self, roots: tuple[Path, ...]) -> None:
        self.cache: dict[Path, Spec] = {}
        self.roots = roots

    def load(self, path: Path, shown: str, stack: tuple[Path, ...]) -> Spec:
        key = path.resolve()
        if key in self.cache:
            return self.cache[key]
        if path.suffix in (".kiss2", ".dot", ".scxml"):  # other formats: one machine
            self.cache[key] = _format_spec(shown)
            return self.cache[key]
        source = read_source(shown)
        spec = self.build(self.parse(source.text, shown, key, stack), key, (*stack, key))
        self.cache[key] = spec
        return spec

    def python_import(self, ref: str, span: Span, errors: list[Diagnostic],
                      visible: dict[str, Machine], origin: dict[str, str]) -> bool:
        """``import "py:pkg.module:Name"``: refused without ``--allow-python``. Whether
        the machine was imported (else an error says why)."""
        from ..importers.reference import REFERENCE

        if not REFERENCE.match(ref):
            errors.append(Diagnostic(f"'py:{ref}' does not name a Python class: expected "
                                     "py:pkg.module:ClassName", span))
            return False
        if not _ALLOW_PYTHON.get():
            errors.append(Diagnostic(
                f"importing the Python class {ref} would run the code of its module: "
                "refused", span, "pass --allow-python if you trust this file and the "
                "module"))
            return False
        try:
            imported = _python_spec(ref, span)
        except FsmError as err:
            errors.extend(Diagnostic(d.message, span, d.hint) for d in err.diagnostics)
            return False
        for name in imported.own:
            if name in visible and origin[name] != ref:
                errors.append(Diagnostic(f"machine '{name}' is defined both in "
                                         f"{origin[name]} and in {ref}", span))
            visible[name] = imported.machines[name]
            origin[name] = ref
        return True

    def parse(self, text: str, shown: str, key: Path | None, stack: tuple[Path, ...]
              ) -> FileAst:
        """The syntax tree of ``text``. After a syntax error, the blocks that parsed are
        lowered too, so that one run reports their semantic errors beside the syntax
        errors (those that name a block left out are not: they are consequences)."""
        try:
            return parse_text(text, shown)
        except PartialSyntaxError as err:
            if err.partial is None:
                raise FsmSyntaxError(err.diagnostics) from None
            more: tuple[Diagnostic, ...] = ()
            try:
                self.build(err.partial, key, (*stack, key) if key is not None else stack)
            except FsmError as semantic:
                more = tuple(d for d in semantic.diagnostics
                             if not any(f"'{name}'" in d.message for name in err.dropped))
            found = sorted((*err.diagnostics, *more),
                           key=lambda d: (d.span.line, d.span.column) if d.span else (0, 0))
            raise FsmSyntaxError(found) from None

    def build(self, ast: FileAst, key: Path | None, stack: tuple[Path, ...]) -> Spec:
        errors: list[Diagnostic] = []
        visible: dict[str, Machine] = {}
        systems: dict[str, System] = {}
        origin: dict[str, str] = {}
        unavailable: list[str] = []  # machines of Python imports refused or failed
        base = key.parent if key is not None else Path.cwd()
        for imp in ast.imports:
            if imp.path.startswith(PY_PREFIX):
                ref = imp.path[len(PY_PREFIX):]
                if not self.python_import(ref, imp.span, errors, visible, origin):
                    unavailable.append(ref.rsplit(":", 1)[-1])
                continue
            target = (base / imp.path)
            resolved = target.resolve()
            if not inside(resolved, self.roots):
                # Nothing is read, not even whether the file exists.
                errors.append(Diagnostic(
                    f"cannot import '{imp.path}': it is outside the directories imports "
                    "may read", imp.span,
                    "imports read below the directory of the file checked, the current "
                    "directory and the paths on the command line; --allow-import DIR "
                    "adds one"))
                continue
            if resolved in stack:
                chain = [p.name for p in stack[stack.index(resolved):]] + [resolved.name]
                errors.append(Diagnostic("import cycle: " + " -> ".join(chain), imp.span))
                continue
            if not target.is_file():
                errors.append(Diagnostic(f"cannot import '{imp.path}': no such file", imp.span,
                                         f"paths are relative to {base}"))
                continue
            shown = os.path.relpath(target) if not Path(imp.path).is_absolute() else imp.path
            try:
                imported = self.load(target, shown, stack)
            except FsmError as err:
                errors.append(Diagnostic(f"imported file '{imp.path}' has errors", imp.span))
                errors.extend(_unquoted(err, target) if _not_parsed(err, target)
                              else err.diagnostics)
                continue
            for name in imported.own:
                if name in visible and origin[name] != imported.path:
                    errors.append(Diagnostic(
                        f"machine '{name}' is defined both in {origin[name]} and in "
                        f"{imported.path}", imp.span))
                if name in imported.systems:
                    systems[name] = imported.systems[name]
                else:
                    visible[name] = imported.machines[name]
                origin[name] = imported.path

        own: list[str] = []
        checks: list[CheckSpec] = []
        hierarchies: dict[str, Flattened] = {}
        seen_spans: dict[str, int] = {}
        names_in_file = [m.name.text for m in ast.machines] + [s.name.text for s in ast.systems]
        all_visible = [*visible, *systems, *names_in_file]
        for m in ast.machines:
            name = m.name.text
            if name in seen_spans:
                errors.append(Diagnostic(f"duplicate machine name '{name}'", m.name.span,
                                         f"'{name}' is first defined at line "
                                         f"{seen_spans[name]}"))
                continue
            if name in visible:
                errors.append(Diagnostic(f"machine '{name}' is also defined in "
                                         f"{origin[name]}, which this file imports",
                                         m.name.span))
                continue
            seen_spans[name] = m.name.span.line
            if is_hierarchical(m):
                from .lower_hierarchy import lower_hierarchical  # statecharts load with one

                flat, mchecks = lower_hierarchical(m, errors, all_visible)
                machine = flat.machine if flat is not None else None
                if flat is not None:
                    hierarchies[name] = flat
            else:
                machine, mchecks = lower_machine(m, errors, all_visible)
            if machine is not None:
                visible[name] = machine
                own.append(name)
                checks.extend(mchecks)
        hybrid_names = {h.name.text for h in ast.hybrids}
        for s in ast.systems:
            name = s.name.text
            if name in seen_spans or name in visible or name in systems:
                errors.append(Diagnostic(f"duplicate name '{name}'", s.name.span))
                continue
            composed = [i.machine for _, group, _ in s.compose for i in group
                        if i.machine.text in hybrid_names]
            if composed:  # a hybrid automaton in a system: not supported (docs/hybrid.md)
                errors.extend(Diagnostic(
                    f"'{n.text}' is a hybrid automaton: composing it with machines is not "
                    "supported yet", n.span, "simulate and check it on its own "
                    "(docs/hybrid.md)") for n in composed)
                continue
            seen_spans[name] = s.name.span.line
            system, schecks = lower_system(s, Machines(visible, systems), errors, all_visible)
            if system is not None:
                systems[name] = system
                own.append(name)
                checks.extend(schecks)
        hybrids: dict[str, HybridAutomaton] = {}
        for h in ast.hybrids:
            name = h.name.text
            if name in seen_spans or name in visible or name in systems:
                errors.append(Diagnostic(f"duplicate name '{name}'", h.name.span))
                continue
            seen_spans[name] = h.name.span.line
            from .lower_hybrid import lower_hybrid  # hybrid automata load with one

            automaton, hchecks = lower_hybrid(h, errors)
            if automaton is not None:
                hybrids[name] = automaton
                checks.extend(hchecks)
        if errors:
            # "unknown machine 'Light'" after the import of Light was refused is a
            # consequence of that error, not another one
            raise FsmSemanticError(_dedupe([
                d for d in errors if not any(f"'{n}'" in d.message for n in unavailable)]))
        return Spec(ast.source.path, ast.source, Machines(visible, systems), tuple(own),
                    tuple(checks), systems, hybrids, hierarchies)


def _not_parsed(err: FsmError, path: Path) -> bool:
    """Whether ``err`` may say what an imported file holds that is not text of its
    format (or cannot be read as text): then no line of it is shown. KISS2 and DOT
    errors are never quoted; a ``.fsm`` file's are once it parsed (semantic errors)."""
    return path.suffix in (".kiss2", ".dot", ".scxml") or isinstance(err, (FsmSyntaxError,
                                                                 FsmUsageError))


def _unquoted(err: FsmError, path: Path) -> list[Diagnostic]:
    """Where ``err`` starts, without the text: a message that holds nothing read from
    the file (the first error only: the others would be guesses about text not shown)."""
    kind = {".kiss2": "KISS2", ".dot": "DOT", ".scxml": "SCXML"}.get(path.suffix, ".fsm")
    first = err.diagnostics[0]
    if first.span is None:  # a file that cannot be read as text: nothing of it is shown
        return [Diagnostic(first.message, None, path=first.path)]
    span = first.span
    where = Span(Source(span.path, ""), span.line, span.column, span.line, span.column + 1)
    return [Diagnostic(f"not valid {kind} text here (an imported file that does not parse "
                       "is not quoted)", where,
                       f"check {span.path} on its own to see the error")]


def _dedupe(items: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[str] = set()
    out: list[Diagnostic] = []
    for d in items:
        key = d.render()
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


def load_file(path: str | os.PathLike[str]) -> Spec:
    """Load a ``.fsm`` file and the files it imports.

    Raises
    ------
    FsmError
        Unreadable file, syntax error, or semantic errors (all of the file's at once).
    """
    from ..importers.reference import is_reference

    if is_reference(str(path)):  # pkg.module:ClassName, a Python state machine
        return _python_spec(str(path))
    return _Loader(import_roots(path)).load(Path(path), str(path), ())


def load_text(text: str, path: str = "<string>") -> Spec:
    """Load ``.fsm`` text; imports are relative to the current directory."""
    loader = _Loader(import_roots(None))
    return loader.build(loader.parse(text, path, None, ()), None, ())
