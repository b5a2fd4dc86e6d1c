"""pytest helpers: does a Python implementation, or a recorded log, meet a specification?

:func:`assert_refines` drives an implementation made by a factory; :func:`assert_conforms`
reads a recorded log. Both raise :class:`AssertionError` with the behavior as a table,
beside the states the specification can be in before each reaction, and the step at
which that set becomes empty (the reaction no state of the specification can produce).

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> log = [({"timeR"}, {"sigR"}), ({"timeR", "isCar"}, {"sigG"}), (set(), {"sigY"})]
>>> try:
...     assert_conforms(log, tl)
... except AssertionError as failure:
...     print(failure)
the log does not conform to TrafficLight: reaction 2, input absent with output {sigY}, ...
  step  input           output  TrafficLight can be in
  0     {timeR}         {sigR}  {red}
  1     {timeR, isCar}  {sigG}  {red}
  2     absent          {sigY}  {green}
  at step 2 no state of TrafficLight can react so: its set of possible states becomes empty
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from .analyses.blackbox import PythonTarget, QueryCache
from .analyses.conformance import LogReaction, check_conformance, read_log
from .analyses.learning import learn, replay
from .analyses.refinement import check_containment
from .analyses.testgen import NotTestable, generate_suite
from .cli.learn_cmd import divergence_table
from .lang.loader import load_file
from .model.machine import Machine, Symbol

__all__ = ["assert_conforms", "assert_refines"]


def _spec(spec: Machine | str) -> Machine:
    """A machine, or ``"path/to/file.fsm:Name"``."""
    if isinstance(spec, Machine):
        return spec
    path, sep, name = spec.rpartition(":")
    if not sep or not path:
        raise ValueError(f"expected a Machine or 'FILE.fsm:NAME' for spec but got {spec!r}")
    return load_file(path).machine(name)


def assert_conforms(log: str | Path | Iterable[tuple[Iterable[str], Iterable[str]]],
                    spec: Machine | str) -> None:
    """Assert that ``spec`` can produce the recorded ``log``.

    Parameters
    ----------
    log
        A log file (CSV with a header of signal names, or JSON lines, as ``fsmcheck
        conform`` reads), or (inputs, outputs) pairs of signal names.
    spec
        The specification: a machine, or ``"FILE.fsm:NAME"``.
    """
    machine = _spec(spec)
    if isinstance(log, (str, Path)):
        reactions: list[LogReaction] = [(x, y) for x, y, _line in read_log(machine, str(log))]
    else:
        reactions = [(frozenset(x), frozenset(y)) for x, y in log]
    result = check_conformance(machine, reactions)
    if not result.holds:
        assert result.failing_index is not None
        shown = reactions[:result.failing_index + 1]
        raise AssertionError(result.message + "\n" + divergence_table(
            machine, [x for x, _y in shown], [y for _x, y in shown], "  "))


def assert_refines(factory: Callable[[], Any] | str, spec: Machine | str, *,
                   extra_states: int = 1, random_tests: int = 1000, seed: int = 0) -> None:
    """Assert that the implementation ``factory()`` makes refines ``spec``.

    ``factory`` returns an object with ``react(inputs) -> outputs`` (present signals in,
    present signals out), or a callable; it is called once per test, for a fresh
    implementation. A deterministic, receptive ``spec`` is checked with its complete
    HSI suite (:mod:`fsmcheck.analyses.testgen`) with ``extra_states``: an
    implementation with at most that many more states than the minimal specification
    passes only if it is equivalent. Any other ``spec`` is checked by learning a model of
    the implementation (AALpy, with the suite and ``random_tests`` as the equivalence
    oracle) and deciding refinement on it; the counterexample is replayed on the
    implementation.
    """
    machine = _spec(spec)
    target = PythonTarget(factory)
    cache = QueryCache(target)
    try:
        suite = generate_suite(machine, "hsi", extra_states)
    except NotTestable:
        suite = None
    if suite is not None:
        for test in suite.tests:
            inputs = list(suite.inputs(test))
            outputs = cache.query(inputs)
            if outputs != list(suite.expected(test)):
                _fail(target.description, machine, inputs, outputs)
        return
    learned = learn(cache, machine, extra_states=extra_states, random_tests=random_tests,
                    seed=seed)
    result = check_containment(learned.machine, machine)
    if result.counterexample is not None:
        inputs = list(result.counterexample.inputs)
        _fail(target.description, machine, inputs,
              replay(cache, inputs, result.counterexample.outputs))
    if not result.holds:
        raise AssertionError(result.message)


def _fail(description: str, spec: Machine, inputs: list[Symbol], outputs: list[Symbol]
          ) -> None:
    """The shortest prefix of the behavior that ``spec`` cannot produce, as a table."""
    for k in range(1, len(inputs) + 1):
        if not check_conformance(spec, list(zip(inputs[:k], outputs[:k], strict=True))).holds:
            break
    raise AssertionError(f"{description} does not refine {spec.name}:\n"
                         + divergence_table(spec, inputs[:k], outputs[:k], "  "))
