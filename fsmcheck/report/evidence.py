"""The evidence of an outcome as plain text: its message, witnesses and trace table.

Shared by the JUnit failure bodies, the GitHub annotations and the pytest plugin, so that
a failing check reads the same everywhere.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..checks import CheckOutcome
from ..lang.loader import Spec
from ..model.machine import Machine, Transition
from ..model.trace import Trace, trace_table


def subject_machine(spec: Spec | None, subject: str) -> Machine | None:
    """The machine a check is about, when the spec has it as a machine."""
    if spec is None:
        return None
    machines: Mapping[str, Machine] = spec.machines
    return machines.get(subject)


def transition_at(machine: Machine | None, line: int | None) -> Transition | None:
    """The transition written on ``line`` (the first one, for rows expanded by an import)."""
    if machine is None or line is None:
        return None
    return next((t for t in machine.transitions if t.line == line), None)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], indent: str) -> str:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    lines = ["  ".join(c.ljust(widths[i]) for i, c in enumerate(r)).rstrip()
             for r in [header, *rows]]
    return "\n".join(indent + line for line in lines)


def trace_text(trace: Trace, machine: Machine | None, indent: str = "    ") -> str:
    """A trace as a table ``step state input output [vars]``, then the final state.

    Examples
    --------
    >>> from fsmcheck.model.trace import Step
    >>> t = Trace((Step("red", frozenset({"timeR"}), frozenset({"sigR"})),), "red")
    >>> print(trace_text(t, None, indent=""))
    step  state  input    output
    0     red    {timeR}  {sigR}
    final state: red
    """
    variables = [v.name for v in machine.variables] if machine is not None else []
    header = ["step", "state", "input", "output", *(["vars"] if variables else [])]
    rows = trace_table(trace, variables, machine.inputs if machine else None,
                       machine.outputs if machine else None)
    out = [_table(header, rows, indent) if rows else indent + "(no reaction)"]
    if trace.loop_start is not None:
        out.append(f"{indent}the run loops back to step {trace.loop_start}")
    out.append(f"{indent}final state: {trace.final}")
    if trace.blocked is not None:
        out.append(f"{indent}blocked at step {trace.blocked.step}: {trace.blocked.reason}")
    return "\n".join(out)


def evidence_text(outcome: CheckOutcome, spec: Spec | None, indent: str = "    ") -> str:
    """The message, each witness in the seed's notation, the result's details and the
    counterexample's table."""
    machine = subject_machine(spec, outcome.check.subject)
    lines = [outcome.message]
    order = machine.inputs if machine is not None else None
    lines += [indent + w.describe(order) for w in outcome.result.witnesses]
    lines += [indent + d for d in outcome.result.details]  # a hybrid automaton's evidence
    trace = outcome.result.counterexample
    if trace is not None:
        lines.append(trace_text(trace, machine, indent))
    return "\n".join(lines)
