"""Implementations as black boxes: a Python factory or a subprocess, queried and cached.

A *target* reacts to one input symbol at a time from its initial state; ``reset``
starts it again. Two kinds:

- :class:`PythonTarget`: ``pkg.module:make`` names a factory; ``make()`` returns an object
  with ``react(inputs) -> outputs`` (present input signals in, present output signals
  out), or a callable taking the inputs. The user names the module on the command line:
  importing it runs its code, which is what they ask for.
- :class:`CommandTarget`: a program that reads one input symbol per line (the present
  signals separated by spaces, ``absent`` for none) and writes one output symbol per
  line (the same syntax; an empty line or ``absent`` for none). A new process is started
  for every run, unless the program understands a reset line (``reset_line``: written
  to start a run again in the same process). A program that does not answer within the
  timeout, exits or writes something that is not a symbol is an error naming the inputs
  that caused it.

:class:`QueryCache` answers repeated queries (and prefixes of answered ones) from a tree
of the words already run, and counts what reached the target and how long it took.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import re
import selectors
import shlex
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, Protocol

from ..errors import Diagnostic, FsmUsageError
from ..model.fsm_text import is_identifier
from ..model.machine import Symbol
from ..model.trace import format_symbol

TARGET_SYNTAX = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*\Z")


class TargetError(FsmUsageError):
    """The implementation failed: it raised, crashed, hung or answered nonsense."""


class Target(Protocol):
    """An implementation under test: ``reset`` to its initial state, then ``react``."""

    description: str

    def reset(self) -> None: ...

    def react(self, x: Symbol, history: Sequence[Symbol]) -> Symbol:
        """The output on ``x``; ``history`` is the inputs applied since the reset (for
        the error message when the target fails)."""
        ...

    def close(self) -> None: ...


def inputs_text(inputs: Iterable[Symbol]) -> str:
    """``{timeR}; absent; {timeR, isCar}``: a sequence of inputs for error messages."""
    shown = "; ".join(format_symbol(x) for x in inputs)
    return shown or "(none: at the reset)"


def _failure(target: str, what: str, history: Sequence[Symbol], hint: str | None = None
             ) -> TargetError:
    return TargetError(Diagnostic(f"target {target} {what}, on the inputs {inputs_text(history)}",
                                  None, hint))


def _symbol_of(value: object, target: str, history: Sequence[Symbol]) -> Symbol:
    """A Python target's answer as an output symbol: an iterable of signal names (a set,
    a list), one name, or None for absent."""
    if value is None:
        return frozenset()
    names: list[object] = [value] if isinstance(value, str) else list(value) \
        if isinstance(value, Iterable) else [value]
    for n in names:
        if not isinstance(n, str) or not is_identifier(n):
            raise _failure(target, f"answered {value!r}, which is not a set of signal names",
                           history, "react(inputs) returns the present output signals, "
                           "e.g. {'sigR'}")
    return frozenset(str(n) for n in names)


def resolve_factory(spec: str) -> Callable[[], Any]:
    """The factory ``pkg.module:make`` names (the module imported, the current directory
    first on the path, as ``python -m`` would).

    Raises
    ------
    FsmUsageError
        For a malformed name, a module that cannot be imported, a missing attribute.
    """
    if not TARGET_SYNTAX.match(spec):
        raise FsmUsageError(Diagnostic(f"a Python target looks like pkg.module:make, got "
                                       f"{spec!r}"))
    module_name, _, attr = spec.partition(":")
    cwd = str(Path.cwd())
    if cwd not in sys.path:
        sys.path.insert(0, cwd)
    try:
        module = importlib.import_module(module_name)
    except ImportError as err:
        raise FsmUsageError(Diagnostic(f"cannot import {module_name}: {err}", None,
                                       "run from the directory that holds the package")
                            ) from None
    except Exception as err:
        raise FsmUsageError(Diagnostic(f"importing {module_name} failed: "
                                       f"{type(err).__name__}: {err}")) from None
    factory = getattr(module, attr, None)
    if not callable(factory):
        raise FsmUsageError(Diagnostic(f"{module_name} has no callable {attr!r}"))
    return factory  # type: ignore[no-any-return]


class PythonTarget:
    """``make()`` per run; each reaction is ``impl.react(set)``, or ``impl(set)``.

    ``factory`` is the name ``pkg.module:make`` or the factory itself (a class, a
    function), shown as ``module:qualname``.
    """

    def __init__(self, factory: str | Callable[[], Any]):
        if isinstance(factory, str):
            self.description = factory
            self.factory = resolve_factory(factory)
        else:
            self.description = (f"{getattr(factory, '__module__', '?')}:"
                                f"{getattr(factory, '__qualname__', repr(factory))}")
            self.factory = factory
        self.impl: Any = None

    def reset(self) -> None:
        try:
            self.impl = self.factory()
        except Exception as err:
            raise _failure(self.description, f"raised {type(err).__name__}: {err} when made",
                           ()) from None

    def react(self, x: Symbol, history: Sequence[Symbol]) -> Symbol:
        react = getattr(self.impl, "react", None)
        call = react if callable(react) else self.impl
        if not callable(call):
            raise _failure(self.description, "made an object with no react(inputs) method "
                           "that is not callable either", history)
        try:
            value = call(set(x))
        except Exception as err:
            raise _failure(self.description, f"raised {type(err).__name__}: {err}",
                           (*history, x)) from None
        return _symbol_of(value, self.description, (*history, x))

    def close(self) -> None:
        self.impl = None


def parse_symbol_line(line: str) -> Symbol | None:
    """An output line as a symbol (``sigR sigG``, ``{sigR, sigG}``, ``absent`` or
    nothing), or None when it is not one."""
    text = line.strip()
    if text.startswith("{") and text.endswith("}"):
        text = text[1:-1]
    names = [n for n in re.split(r"[\s,]+", text) if n]
    if names == ["absent"]:
        return frozenset()
    if not all(is_identifier(n) for n in names):
        return None
    return frozenset(names)


class CommandTarget:
    """A subprocess per run: one input line in, one output line out, within ``timeout``
    seconds per reaction."""

    def __init__(self, command: str, timeout: float = 5.0, reset_line: str | None = None):
        self.description = repr(command)
        self.reset_line = reset_line
        self.argv = shlex.split(command)
        if not self.argv:
            raise FsmUsageError(Diagnostic("--command is empty"))
        self.timeout = timeout
        self.proc: subprocess.Popen[bytes] | None = None
        self.buffer = b""
        # The last lines of its standard error, read as they come by a thread: a target
        # that writes much there would otherwise block once the pipe is full.
        self.errors: deque[bytes] = deque(maxlen=20)
        self.drain: threading.Thread | None = None

    def reset(self) -> None:
        proc = self.proc
        if self.reset_line is not None and proc is not None and proc.poll() is None:
            assert proc.stdin is not None
            try:
                proc.stdin.write((self.reset_line + "\n").encode())
                proc.stdin.flush()
                return
            except OSError:
                pass  # it died: start it again
        self.close()
        try:
            self.proc = subprocess.Popen(self.argv, stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        except OSError as err:
            raise FsmUsageError(Diagnostic(f"cannot start {self.description}: "
                                           f"{err.strerror or err}")) from None
        self.buffer = b""
        self.errors = deque(maxlen=20)
        self.drain = threading.Thread(target=_keep_lines, args=(self.proc.stderr, self.errors),
                                      daemon=True)
        self.drain.start()

    def _stderr_tail(self) -> str | None:
        """The last line the target wrote on its standard error (once it has exited)."""
        if self.drain is not None:
            self.drain.join(timeout=1.0)
        lines = [s for s in (b.decode("utf-8", "replace").strip() for b in self.errors) if s]
        return f"its standard error ends: {lines[-1][:200]}" if lines else None

    def react(self, x: Symbol, history: Sequence[Symbol]) -> Symbol:
        proc = self.proc
        assert proc is not None and proc.stdin is not None and proc.stdout is not None
        inputs = (*history, x)
        line = (" ".join(sorted(x)) or "absent") + "\n"
        try:
            proc.stdin.write(line.encode())
            proc.stdin.flush()
        except (BrokenPipeError, OSError):
            code = proc.wait(timeout=self.timeout)
            raise _failure(self.description, f"exited with code {code} before reading "
                           "its input", inputs, self._stderr_tail()) from None
        answer = self._read_line(proc, inputs)
        symbol = parse_symbol_line(answer)
        if symbol is None:
            raise _failure(self.description, f"wrote {answer.strip()!r}, which is not an "
                           "output symbol", inputs, "write the present output signals "
                           "separated by spaces, or 'absent'")
        return symbol

    def _read_line(self, proc: subprocess.Popen[bytes], inputs: Sequence[Symbol]) -> str:
        assert proc.stdout is not None
        deadline = time.monotonic() + self.timeout
        fd = proc.stdout.fileno()
        with selectors.DefaultSelector() as sel:
            sel.register(fd, selectors.EVENT_READ)
            while b"\n" not in self.buffer:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    self.close()
                    raise _failure(self.description, f"did not answer within "
                                   f"{self.timeout:g} s (hung)", inputs,
                                   "a target writes one output line per input line and "
                                   "flushes it; --target-timeout waits longer")
                chunk = os.read(fd, 65536)
                if not chunk:
                    code = proc.wait(timeout=self.timeout)
                    tail = self._stderr_tail()
                    raise _failure(self.description, f"exited with code {code} instead of "
                                   "answering", inputs, tail)
                self.buffer += chunk
        line, _, self.buffer = self.buffer.partition(b"\n")
        return line.decode("utf-8", "replace")

    def close(self) -> None:
        proc, self.proc = self.proc, None
        if proc is None:
            return
        for stream in (proc.stdin, proc.stdout, proc.stderr):
            if stream is not None:
                with contextlib.suppress(OSError):
                    stream.close()
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def _keep_lines(stream: Any, lines: deque[bytes]) -> None:
    """Read ``stream`` to its end, keeping its last lines in ``lines``."""
    with contextlib.suppress(OSError, ValueError):
        for line in iter(stream.readline, b""):
            lines.append(line)


class QueryCache:
    """The answers of a target, in a tree of the input words already run.

    ``query(word)`` returns the outputs on ``word`` from a reset; a word that is a prefix
    of one already run is answered from the tree. ``runs`` and ``steps`` count what
    reached the target, ``hits`` the queries answered from the tree, ``seconds`` the
    time spent in the target.
    """

    def __init__(self, target: Target):
        self.target = target
        self.root: dict[Symbol, tuple[Symbol, dict[Any, Any]]] = {}
        self.runs = self.steps = self.hits = 0
        self.seconds = 0.0

    def cached(self, word: Sequence[Symbol]) -> list[Symbol] | None:
        node, out = self.root, []
        for x in word:
            entry = node.get(x)
            if entry is None:
                return None
            out.append(entry[0])
            node = entry[1]
        return out

    def query(self, word: Sequence[Symbol]) -> list[Symbol]:
        hit = self.cached(word)
        if hit is not None:
            self.hits += 1
            return hit
        out = self.run(word)
        node = self.root
        for x, y in zip(word, out, strict=True):
            entry = node.setdefault(x, (y, {}))
            node = entry[1]
        return out

    def run(self, word: Sequence[Symbol]) -> list[Symbol]:
        """Run ``word`` on the target itself from a reset, not from the tree (how a
        counterexample is replayed)."""
        start = time.perf_counter()
        try:
            self.target.reset()
            out = []
            for i, x in enumerate(word):
                out.append(self.target.react(x, word[:i]))
        finally:
            self.seconds += time.perf_counter() - start
        self.runs += 1
        self.steps += len(word)
        return out


__all__ = [
    "CommandTarget",
    "PythonTarget",
    "QueryCache",
    "Target",
    "TargetError",
    "inputs_text",
    "parse_symbol_line",
    "resolve_factory",
]
