"""Plots of a hybrid automaton's run: the continuous variables against time, the mode
as a band under them, the Zeno point marked; and the run as CSV.

Matplotlib is optional (the ``plot`` extra): it is imported only when a plot is drawn,
and only this package imports it.
"""

from __future__ import annotations

import csv
import io
from fractions import Fraction

from ..hybrid.simulate import HybridRun, time_text
from .wave import STATE_ROW, Row, Wave


def run_points(run: HybridRun) -> list[tuple[float, str, tuple[float, ...]]]:
    """``(t, mode, values)`` at every event (each visit's entry and exit) and at the
    solver's samples inside the visits of linear flows."""
    out: list[tuple[float, str, tuple[float, ...]]] = []
    for seg in run.segments:
        inside = seg.samples or ((float(seg.start), tuple(map(float, seg.entry))),
                                 (float(seg.end), tuple(map(float, seg.exit))))
        out.extend((t, seg.mode, values) for t, values in inside)
    return out


def run_csv(run: HybridRun) -> str:
    """The run as CSV: ``t, mode, x1, x2, ...`` at every event (exact values as
    fractions' decimal expansions to 17 digits)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t", "mode", *run.automaton.variables])
    for t, mode, values in run_points(run):
        w.writerow([repr(t), mode, *(repr(v) for v in values)])
    return buf.getvalue()


def plot_run(run: HybridRun, fmt: str, zeno_time: Fraction | float | None = None,
             title: str | None = None) -> bytes:
    """The run as an SVG or PNG image: the variables against time, a band of the modes
    below, and a dashed line at the Zeno time if one is given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "fsmcheck"  # the same bytes on every run
    a = run.automaton
    points = run_points(run)
    fig, (ax, band) = plt.subplots(2, 1, sharex=True, figsize=(8, 4.2),
                                   gridspec_kw={"height_ratios": [5, 1]})
    times = [p[0] for p in points]
    for i, v in enumerate(a.variables):
        ax.plot(times, [p[2][i] for p in points], label=v, linewidth=1.4)
    colours = ["#cfe2f3", "#fce5cd", "#d9ead3", "#ead1dc", "#fff2cc", "#d0e0e3"]
    names = [m.name for m in a.modes]
    for seg in run.segments:
        if seg.end > seg.start:
            c = colours[names.index(seg.mode) % len(colours)]
            band.axvspan(float(seg.start), float(seg.end), color=c, linewidth=0)
    for m in names:  # legend entries for the modes that occur
        if any(s.mode == m for s in run.segments):
            band.plot([], [], color=colours[names.index(m) % len(colours)], linewidth=8,
                      label=m)
    band.set_yticks([])
    band.set_ylabel("mode")
    band.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    if zeno_time is not None:
        for axis in (ax, band):
            axis.axvline(float(zeno_time), color="#cc0000", linestyle="--", linewidth=1)
        ax.annotate(f"Zeno point t = {float(zeno_time):g}", (float(zeno_time), ax.get_ylim()[1]),
                    xytext=(-6, -14), textcoords="offset points", ha="right",
                    color="#cc0000", fontsize=9)
    ax.axhline(0, color="#999999", linewidth=0.6)
    ax.set_ylabel("value")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    ax.set_title(title or f"{a.name}: {run.reason}", fontsize=10)
    band.set_xlabel("t")
    band.set_xlim(0, float(run.end))
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, metadata={"Date": None} if fmt == "svg" else None)
    plt.close(fig)
    return buf.getvalue()


def jump_wave(run: HybridRun) -> Wave:
    """The discrete side of a run as the timing diagram of :mod:`fsmcheck.render.wave`:
    reaction ``i`` is the ``i``-th jump; the rows are the mode, the jump's time and the
    output signals present at it."""
    jumps = [s for s in run.segments if s.jump is not None]
    modes = (*(s.mode for s in jumps), run.segments[-1].mode)
    times = (*(time_text(s.end, run.exact) for s in jumps), time_text(run.end, run.exact))
    rows = [Row(STATE_ROW, "data", "state", modes), Row("t", "data", "var", times)]
    for out in run.automaton.outputs:
        rows.append(Row(out, "bit", "output",
                        tuple(s.jump is not None and out in s.jump.outputs for s in jumps)))
    return Wave(f"{run.automaton.name}: jumps", len(jumps), tuple(rows))
