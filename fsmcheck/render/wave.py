"""Timing diagrams: a trace as waveforms, written as SVG, VCD or WaveDrom JSON.

One row per pure signal (high during the reactions in which it is present), a row for
the state with its name in each segment (and one per variable), and a reaction axis.
Reaction ``i`` happens in state ``s_i``; the state row ends with the final state after
the last reaction. The SVG is drawn here, without Graphviz; the VCD is written with pyvcd
(signals as 1-bit wires, the state as a string variable, reaction ``i`` at time ``i``),
so that GTKWave opens it.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.analyses.simulate import run
>>> m = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> w = wave_of_trace(m, run(m, [frozenset({"timeR"}), frozenset({"timeR", "isCar"})]),
...                   signals=["sigR", "sigG"])
>>> [(r.name, r.values) for r in w.rows]
[('state', ('red', 'red', 'green')), ('sigR', (True, False)), ('sigG', (False, True))]
>>> to_wavedrom(w)["signal"][1]
{'name': 'sigR', 'wave': '10'}
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import IO, Any, Literal
from xml.sax.saxutils import escape, quoteattr

from ..errors import Diagnostic, FsmUsageError, did_you_mean, visible
from ..model.machine import Machine
from ..model.signals import groups, signal_of, values_of
from ..model.trace import Trace

STATE_ROW = "state"


@dataclass(frozen=True, slots=True)
class Row:
    """One row of a timing diagram.

    A ``bit`` row has one boolean per reaction. A ``data`` row (the state, a variable)
    has one value per reaction and then the value after the last reaction.
    ``role`` is ``input``, ``output``, ``state`` or ``var``.
    """

    name: str
    kind: Literal["bit", "data"]
    role: str
    values: tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class Wave:
    """A timing diagram: ``reactions`` columns and the rows drawn over them."""

    title: str
    reactions: int
    rows: tuple[Row, ...]


def state_text(state: object) -> str:
    """A state as one label: a name, or ``A.s, B.t`` for a system's ``{A: s, B: t}``."""
    if isinstance(state, dict):
        return ", ".join(f"{k}.{v}" for k, v in state.items())
    return str(state)


def wave_of_trace(machine: Machine, trace: Trace,
                  signals: Sequence[str] | None = None) -> Wave:
    """The timing diagram of ``trace``.

    Parameters
    ----------
    machine
        The machine the trace belongs to (for its signals, variables and their order).
    trace
        The trace to draw.
    signals
        The signal and variable rows to draw, in that order (the state row always comes
        first); default: the inputs, the outputs, then the variables, as declared.

    Raises
    ------
    FsmUsageError
        When ``signals`` names something that is neither a signal nor a variable.
    """
    var_names = [v.name for v in machine.variables]
    enums = groups((*machine.inputs, *machine.outputs))
    # An enumerated signal is one row (its value, empty when absent), not one per value.
    known = [*dict.fromkeys(signal_of(n) for n in (*machine.inputs, *machine.outputs)),
             *var_names]
    chosen = list(signals) if signals is not None else known
    for name in chosen:
        if name not in known:
            hint = did_you_mean(name, known) or (
                f"the signals of {machine.name} are {', '.join(known)}" if known
                else f"{machine.name} has no signals")
            raise FsmUsageError(Diagnostic(
                f"--signals: '{name}' is not a signal of {machine.name}", None, hint))
    if len(set(chosen)) != len(chosen):
        dup = next(n for n in chosen if chosen.count(n) > 1)
        raise FsmUsageError(Diagnostic(f"--signals: '{dup}' is named twice"))

    steps = trace.steps
    states = (*(s.state for s in steps), trace.final)
    members = getattr(trace.final, "parts", None)  # a system's state: model.ProductState
    if members:
        # One state row per member, as Exercise 5 plots the lights on one time axis.
        rows = [Row(member, "data", "state",
                    tuple(dict(getattr(st, "parts", ())).get(member, "") for st in states))
                for member, _s in members]
    else:
        rows = [Row(STATE_ROW, "data", "state", tuple(state_text(st) for st in states))]
    for name in chosen:
        if name in var_names:
            final = dict(trace.final_vars).get(name, "")
            rows.append(Row(name, "data", "var",
                            (*(_value(dict(s.vars).get(name, "")) for s in steps),
                             _value(final))))
        elif name in enums:
            role = "input" if enums[name][0] in machine.inputs else "output"

            def value_in(symbol: frozenset[str], values: tuple[str, ...] = enums[name]) -> str:
                return next(iter(values_of(v for v in values if v in symbol)), "")

            rows.append(Row(name, "data", role,
                            (*(value_in(s.input if role == "input" else s.output)
                               for s in steps), "")))
        else:
            role = "input" if name in machine.inputs else "output"
            rows.append(Row(name, "bit", role,
                            tuple(name in (s.input if role == "input" else s.output)
                                  for s in steps)))
    return Wave(machine.name, len(steps), tuple(rows))


def _value(v: object) -> str:
    return str(v).lower() if isinstance(v, bool) else str(v)


# -- WaveDrom ------------------------------------------------------------------------------


def to_wavedrom(wave: Wave) -> dict[str, Any]:
    """WaveDrom's JSON (https://wavedrom.com): ``{"signal": [...], "head": ..., "foot": ...}``.

    WaveDrom has no place for the state after the last reaction: it is in the footer.
    """
    signal: list[dict[str, Any]] = []
    finals: list[str] = []
    for row in wave.rows:
        if row.kind == "bit":
            chars = ["1" if v else "0" for v in row.values]
            signal.append({"name": row.name, "wave": _dots(chars)})
        else:
            vals = list(row.values[: wave.reactions])
            chars, data = [], []
            for i, v in enumerate(vals):
                if i and v == vals[i - 1]:
                    chars.append(".")
                else:
                    chars.append("=")
                    data.append(v)
            signal.append({"name": row.name, "wave": "".join(chars), "data": data})
            if row.role == "state":
                finals.append(str(row.values[-1]))
    final = ", ".join(finals)
    return {"signal": signal,
            "head": {"text": wave.title, "tick": 0},
            "foot": {"text": f"final state: {final}"}}


def wavedrom_text(wave: Wave) -> str:
    """:func:`to_wavedrom` as JSON text, one signal a line (as WaveDrom sources are written)."""
    import json

    data = to_wavedrom(wave)
    signals = ",\n".join("    " + json.dumps(sig, ensure_ascii=False) for sig in data["signal"])
    rest = "".join(f',\n  "{k}": {json.dumps(v, ensure_ascii=False)}'
                   for k, v in data.items() if k != "signal")
    return '{\n  "signal": [\n' + signals + "\n  ]" + rest + "\n}\n"


def _dots(chars: list[str]) -> str:
    return "".join("." if i and c == chars[i - 1] else c for i, c in enumerate(chars))


# -- VCD -----------------------------------------------------------------------------------


def write_vcd(wave: Wave, stream: IO[str]) -> None:
    """The wave as a Value Change Dump on ``stream`` (pyvcd).

    Reaction ``i`` is at time ``i`` (timescale 1 s: one reaction per unit); at time
    ``reactions`` every signal is low and the state is the final state. Pure signals are
    1-bit wires, the state a string variable, integer variables integers, booleans wires.
    The header carries no date, so the same trace gives the same file.
    """
    from vcd import VCDWriter

    top = _vcd_name(wave.title).replace(".", "_") or "machine"
    with VCDWriter(stream, timescale="1 s", date="", version="fsmcheck") as w:
        handles = []
        for row in wave.rows:
            # A system's rows go into one scope per member: TOP.Member.state, .count
            scope, name = top, _vcd_name(row.name)
            if row.role == "state" and row.name != STATE_ROW:
                scope, name = f"{top}.{name}", STATE_ROW
            elif "." in name:
                member, name = name.rsplit(".", 1)
                scope = f"{top}.{member}"
            if row.kind == "bit":
                handles.append(w.register_var(scope, name, "wire", size=1, init=0))
            elif row.role == "var" and all(_is_int(v) for v in row.values):
                size = max(1, max(abs(int(v)) for v in row.values).bit_length() + 1)
                handles.append(w.register_var(scope, name, "integer", size=size, init=0))
            elif row.role == "var" and all(v in ("true", "false") for v in row.values):
                handles.append(w.register_var(scope, name, "wire", size=1, init=0))
            else:
                handles.append(w.register_var(scope, name, "string", init=""))
        for t in range(wave.reactions + 1):
            for row, var in zip(wave.rows, handles, strict=True):
                if row.kind == "bit":
                    w.change(var, t, int(bool(row.values[t])) if t < wave.reactions else 0)
                elif var.type.value == "integer":
                    w.change(var, t, int(row.values[t]))
                elif var.type.value == "wire":
                    w.change(var, t, int(row.values[t] == "true"))
                elif row.role in ("input", "output"):  # an enumerated signal
                    w.change(var, t, _vcd_name(str(row.values[t])) or "absent")
                else:
                    w.change(var, t, _vcd_name(str(row.values[t])))


def _is_int(v: object) -> bool:
    return isinstance(v, str) and v.lstrip("-").isdigit()


def _vcd_name(text: str) -> str:
    # VCD identifiers and string values are whitespace-delimited tokens.
    return "_".join(text.split()) if text else text


# -- SVG -----------------------------------------------------------------------------------

_FONT = "Helvetica, Arial, sans-serif"
_CHAR = 7.4  # average advance of a 12px sans-serif character, for layout
_ROW = 30
_HIGH, _LOW = 7, 23  # y offsets of a high and a low signal within its row
_ROLE_COLOR = {"input": "#1f4e9a", "output": "#1a7f37", "state": "#24292f", "var": "#8250df"}
_PALETTE = ("#fde68a", "#bfdbfe", "#bbf7d0", "#fecaca", "#e9d5ff", "#fed7aa", "#a5f3fc",
            "#f5d0fe", "#d9f99d", "#e5e7eb")


def to_svg(wave: Wave) -> str:
    """The timing diagram as a standalone SVG document (drawn by fsmcheck)."""
    n = wave.reactions
    longest = max((len(str(v)) for r in wave.rows if r.kind == "data" for v in r.values),
                  default=1)
    col = max(34.0, longest * _CHAR + 16)
    left = 18 + max((len(r.name) for r in wave.rows), default=5) * _CHAR + 24
    top = 34
    width = left + (n + 1) * col + 16
    height = top + len(wave.rows) * _ROW + 40
    x = [left + i * col for i in range(n + 2)]

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{_num(width)}" '
           f'height="{_num(height)}" viewBox="0 0 {_num(width)} {_num(height)}" '
           f'font-family="{_FONT}" font-size="12">',
           f"<title>{escape(wave.title)}: timing diagram</title>",
           '<rect width="100%" height="100%" fill="white"/>',
           f'<text x="{_num(left)}" y="20" font-size="14" font-weight="bold">'
           f"{escape(wave.title)}</text>"]
    # Grid: a dashed line at every reaction boundary; the final column is shaded.
    bottom = top + len(wave.rows) * _ROW
    out.append(f'<rect x="{_num(x[n])}" y="{top}" width="{_num(col)}" '
               f'height="{len(wave.rows) * _ROW}" fill="#f6f8fa"/>')
    for i in range(n + 2):
        out.append(f'<line x1="{_num(x[i])}" y1="{top}" x2="{_num(x[i])}" y2="{bottom}" '
                   f'stroke="#d0d7de" stroke-dasharray="3,3"/>')
    colors: dict[str, str] = {}
    for k, row in enumerate(wave.rows):
        y0 = top + k * _ROW
        color = _ROLE_COLOR.get(row.role, "#24292f")
        out.append(f'<g class="row {row.role}" data-name={quoteattr(row.name)}>')
        out.append(f'<text x="{_num(left - 12)}" y="{y0 + 19}" text-anchor="end" '
                   f'fill="{color}">{escape(row.name)}</text>')
        if row.kind == "bit":
            out.extend(_bit_row(row.values, x, y0, color))
        else:
            out.extend(_data_row(row.values, x, y0, colors,
                                 absent_low=row.role in ("input", "output")))
        out.append("</g>")
    # The reaction axis.
    out.append(f'<line x1="{_num(left)}" y1="{bottom + 6}" x2="{_num(x[n + 1])}" '
               f'y2="{bottom + 6}" stroke="#57606a"/>')
    for i in range(n + 1):
        cx = (x[i] + x[i + 1]) / 2
        label = str(i) if i < n else "final"
        out.append(f'<line x1="{_num(cx)}" y1="{bottom + 3}" x2="{_num(cx)}" '
                   f'y2="{bottom + 9}" stroke="#57606a"/>')
        out.append(f'<text x="{_num(cx)}" y="{bottom + 23}" text-anchor="middle" '
                   f'fill="#57606a">{label}</text>')
    out.append(f'<text x="{_num(left - 12)}" y="{bottom + 23}" text-anchor="end" '
               f'fill="#57606a">reaction</text>')
    out.append("</svg>")
    return visible("\n".join(out)) + "\n"  # XML cannot hold control characters


def _bit_row(values: tuple[Any, ...], x: list[float], y0: int, color: str) -> list[str]:
    if not values:
        return []
    pts: list[tuple[float, int]] = []
    for i, v in enumerate(values):
        y = y0 + (_HIGH if v else _LOW)
        if pts and pts[-1][1] != y:
            pts.append((x[i], y))
        elif not pts:
            pts.append((x[0], y))
        pts.append((x[i + 1], y))
    d = " ".join(f"{_num(px)},{py}" for px, py in pts)
    fills = []
    for i, v in enumerate(values):
        if v:  # shade the reactions in which the signal is present
            fills.append(f'<rect x="{_num(x[i])}" y="{y0 + _HIGH}" width="{_num(x[i + 1] - x[i])}" '
                         f'height="{_LOW - _HIGH}" fill="{color}" fill-opacity="0.12"/>')
    return [*fills, f'<polyline points="{d}" fill="none" stroke="{color}" stroke-width="2"/>']


def _data_row(values: tuple[Any, ...], x: list[float], y0: int,
              colors: dict[str, str], absent_low: bool = False) -> list[str]:
    out = []
    i = 0
    while i < len(values):
        j = i
        while j + 1 < len(values) and values[j + 1] == values[i]:
            j += 1
        v = str(values[i])
        a, b = x[i] + 1, x[j + 1] - 1
        ya, ym, yb = y0 + 5, y0 + 15, y0 + 25
        if v == "" and absent_low:  # an enumerated signal while absent: a low line
            out.append(f'<line x1="{_num(x[i])}" y1="{y0 + _LOW}" x2="{_num(x[j + 1])}" '
                       f'y2="{y0 + _LOW}" stroke="#57606a" stroke-width="2"/>')
            i = j + 1
            continue
        fill = colors.setdefault(v, _PALETTE[len(colors) % len(_PALETTE)])
        pts = [(a, ym), (a + 5, ya), (b - 5, ya), (b, ym), (b - 5, yb), (a + 5, yb)]
        poly = " ".join(f"{_num(px)},{py}" for px, py in pts)
        dashed = ' stroke-dasharray="4,2"' if j == len(values) - 1 and j >= 1 and i == j else ""
        out.append(f'<polygon points="{poly}" fill="{fill}" stroke="#57606a"{dashed}/>')
        out.append(f'<text x="{_num((a + b) / 2)}" y="{y0 + 19}" text-anchor="middle">'
                   f"{escape(v)}</text>")
        i = j + 1
    return out


def _num(v: float) -> str:
    return f"{v:.1f}".rstrip("0").rstrip(".")
