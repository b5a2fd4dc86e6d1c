"""Machines in Jupyter: a machine shows as its state diagram.

The model does not know how it is drawn (``model`` sits below ``render``), so the
notebook display is registered with IPython's formatters instead of being a method of
:class:`~fsmcheck.model.machine.Machine`: ``import fsmcheck`` in a running IPython
kernel calls :func:`register` (so does ``%load_ext fsmcheck``).
"""

from __future__ import annotations

from typing import Any

from ..model.machine import Machine
from .diagram import machine_dot, render_dot


def svg(machine: Machine) -> str | None:
    """The state diagram as SVG, or None when no Graphviz program is installed."""
    try:  # a notebook's display must never raise; without 'dot' it shows repr()
        return render_dot(machine_dot(machine), "svg").decode("utf-8")
    except Exception:
        return None


def mimebundle(machine: Machine) -> dict[str, str]:
    """SVG when it can be drawn, the DOT source always, and the plain repr."""
    bundle = {"text/plain": repr(machine)}
    try:
        bundle["text/vnd.graphviz"] = machine_dot(machine)
    except Exception:
        return bundle
    drawn = svg(machine)
    if drawn is not None:
        bundle["image/svg+xml"] = drawn
    return bundle


def register(shell: Any) -> None:
    """Show machines as diagrams in the IPython ``shell`` (an ``InteractiveShell``)."""
    formatters = shell.display_formatter.formatters
    formatters["image/svg+xml"].for_type(Machine, svg)
    formatters["text/plain"].for_type(Machine, lambda m, p, cycle: p.text(repr(m)))
    shell.display_formatter.mimebundle_formatter.for_type(
        Machine, lambda m, include=None, exclude=None: mimebundle(m))
