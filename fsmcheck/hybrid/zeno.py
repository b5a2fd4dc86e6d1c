"""Zeno behaviour: infinitely many jumps in finite time, and what regularisation does.

For a constant-rate automaton the run is simulated exactly and its tail is examined: a
cycle of modes that repeats, the ratio of consecutive dwell times, and the cycle's map
on the variables. When each jump of the cycle is taken at the threshold of one
comparison, that map is affine, ``x -> M x + m``, and the cycle's total dwell time is
affine too, ``D(x) = g·x + h``. If ``M``'s spectral radius is below 1 (shown exactly: some
power of ``M`` has a norm below 1) and the dwell time vanishes at the fixed point
``x* = (I - M)^-1 m``, the dwell times sum to ``g·(I - M)^-1 (x - x*)``: the Zeno time is
exact. For linear flows the same tail is read off the numerical dwell times, and the
report says that the figures are numerical.

A regularised automaton (``regularize EPS``) is non-Zeno by construction: every mode
lasts at least EPS, so at most ``T/EPS + 1`` jumps happen by any time T. Its report says
how far below their thresholds the levels fall up to a horizon.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction

from ..model.hybrid import Affine, Compare, HybridAutomaton, comparisons, number_text
from ..results import CheckResult, Status
from .simulate import HybridRun, Segment, simulate, time_text

Matrix = list[list[Fraction]]

EXACT_JUMPS = 64  # jumps simulated in closed form before the tail is read
NUMERICAL_JUMPS = 30  # beyond, dwell times near the solver's tolerances
HORIZON = Fraction(1000)


@dataclass(frozen=True, slots=True)
class ZenoReport:
    """``zeno`` is True (accumulation shown), False (non-Zeno shown) or None (not
    decided); ``lines`` are the reasoning, for people."""

    zeno: bool | None
    lines: tuple[str, ...]
    cycle: tuple[str, ...] = ()
    ratio: Fraction | float | None = None  # of consecutive dwell times
    zeno_time: Fraction | float | None = None
    exact: bool = True
    run: HybridRun | None = None


def analyse_zeno(a: HybridAutomaton, horizon: Fraction | None = None) -> ZenoReport:
    """Whether the run of ``a`` from its initial state is Zeno, with the reasoning."""
    if a.min_dwell is not None:
        return _regularised(a, horizon)
    exact = a.constant_rate
    run = simulate(a, horizon or HORIZON, EXACT_JUMPS if exact else NUMERICAL_JUMPS)
    if run.stop != "jumps":
        how = {"time": f"{run.jumps} jumps up to the time bound t = {time_text(run.end, exact)}"
                       " and no accumulation; not a proof beyond it",
               "blocked": f"the run ends after {run.jumps} jumps: {run.reason}",
               "no first instant": f"the run ends after {run.jumps} jumps: {run.reason}"}
        return ZenoReport(None if run.stop == "time" else False, (how[run.stop],),
                          exact=exact, run=run)
    cycle = _cycle([s.mode for s in run.segments if s.jump is not None])
    if cycle is None:
        return ZenoReport(None, (f"{run.jumps} jumps by t = {time_text(run.end, exact)}, "
                                 "with no repeating cycle of modes",), exact=exact, run=run)
    return _exact_tail(a, run, cycle) if exact else _numerical_tail(run, cycle)


def _cycle(modes: list[str]) -> tuple[str, ...] | None:
    """The shortest cycle of modes that the second half of ``modes`` repeats."""
    tail = modes[len(modes) // 2:]
    for p in range(1, len(tail) // 3 + 1):
        if all(tail[i] == tail[i - p] for i in range(p, len(tail))):
            last = tail[-p:]
            start = min(range(p), key=lambda k: last[k:] + last[:k])
            return tuple(last[start:] + last[:start])
    return None


def _cycle_start(jumped: list[Segment], cycle: tuple[str, ...]) -> int:
    """The first visit from which on the run only goes round ``cycle``."""
    p = len(cycle)
    start = max(i for i in range(len(jumped) - p + 1)
                if tuple(s.mode for s in jumped[i:i + p]) == cycle)
    while start >= p and tuple(s.mode for s in jumped[start - p:start]) == cycle:
        start -= p
    return start


def _cycle_text(cycle: tuple[str, ...]) -> str:
    return ", ".join(cycle)


def _exact_tail(a: HybridAutomaton, run: HybridRun, cycle: tuple[str, ...]) -> ZenoReport:
    jumped = [s for s in run.segments if s.jump is not None]
    dwells = [s.dwell for s in jumped]
    tail = dwells[len(dwells) // 2:]
    ratios = [b / c for c, b in itertools.pairwise(tail) if c != 0]
    ratio: Fraction | None = ratios[0] if ratios and all(r == ratios[0] for r in ratios) \
        else None
    p = len(cycle)
    start = _cycle_start(jumped, cycle)
    entry = jumped[start]
    lines = [f"mode cycle {_cycle_text(cycle)}, repeated by the exact simulation "
             f"({run.jumps} jumps, the last at t = {time_text(run.end, True)})"]
    shown = ", ".join(number_text(d) for d in dwells[:6])
    if ratio is not None:
        lines.append(f"dwell times {shown}, ...: ratio {ratio_text(ratio)} from each "
                     f"jump to the next (exact, over the last {len(tail)} jumps)")
    closed = _closed_form(a, jumped[start:start + p])
    zeno_time: Fraction | None = None
    if closed is not None:
        remaining, text = closed
        zeno_time = entry.start + remaining(entry.entry)
        lines += text
        lines.append(f"from the cycle's entry at t = {number_text(entry.start)} the dwell "
                     f"times sum to {number_text(zeno_time - entry.start)}: the jumps "
                     f"accumulate at t = {number_text(zeno_time)} (closed form, exact)")
        lines += _why(a, run, cycle, zeno_time)
    elif ratio is not None and ratio < 1:
        last = jumped[-1]
        zeno_time = last.end + last.dwell * ratio / (1 - ratio)
        lines.append(f"the geometric series of the dwell times sums to t = "
                     f"{number_text(zeno_time)} (exact ratio observed, not proved for every "
                     "later jump)")
    else:
        return ZenoReport(None, (*lines, "the dwell times do not decrease geometrically; "
                                 "not decided"), cycle, None, None, True, run)
    if ratio is None:
        ratio = _cycle_ratio(dwells, p)
    head = f"Zeno: infinitely many jumps accumulate at t = {number_text(zeno_time)}"
    return ZenoReport(True, (head, *lines), cycle, ratio, zeno_time, True, run)


def _cycle_ratio(dwells: list[Fraction], p: int) -> Fraction | None:
    sums = [sum(dwells[i:i + p], Fraction(0)) for i in range(len(dwells) - 2 * p,
                                                             len(dwells) - p + 1, p)]
    return sums[-1] / sums[-2] if len(sums) >= 2 and sums[-2] else None


def _closed_form(a: HybridAutomaton, visits: list[Segment]
                 ) -> tuple[Callable[[tuple[Fraction, ...]], Fraction], list[str]] | None:
    """The cycle's affine map on the variables and the remaining time as a function of
    the state at the cycle's entry, when every jump is at one comparison's threshold."""
    names = a.variables
    state = {v: Affine.variable(v) for v in names}  # the values, as forms of the entry
    total = Affine()
    for seg in visits:
        assert seg.jump is not None
        atoms = comparisons(seg.jump.guard)
        if len(atoms) != 1 or atoms[0].op not in ("<=", ">=", "=="):
            return None
        atom: Compare = atoms[0]
        mode = a.mode(seg.mode)
        slope = sum((c * mode.rate(v).const for v, c in atom.lhs.coeffs), Fraction(0))
        if slope == 0:
            return None
        # the guard's value along the flow is g(x) + slope·s: it is 0 at s = -g(x)/slope
        dwell = atom.lhs.substitute(state).scale(-1 / slope)
        total = total.plus(dwell)
        state = {v: state[v].plus(dwell.scale(mode.rate(v).const)) for v in names}
        resets = dict(seg.jump.resets)
        state = {v: resets[v].substitute(state) if v in resets else state[v] for v in names}
    total = Affine(tuple((v, total.coeff(v)) for v in names if total.coeff(v)), total.const)
    matrix = [[state[v].coeff(w) for w in names] for v in names]
    offset = [state[v].const for v in names]
    n = len(names)
    identity_minus = [[(Fraction(1) if i == j else Fraction(0)) - matrix[i][j]
                       for j in range(n)] for i in range(n)]
    inverse = _inverse(identity_minus)
    if inverse is None or not _contracting(matrix):
        return None
    fixed = [sum((inverse[i][j] * offset[j] for j in range(n)), Fraction(0)) for i in range(n)]
    if total.value(dict(zip(names, fixed, strict=True))) != 0:
        return None
    g = [total.coeff(v) for v in names]
    weights = [sum((g[i] * inverse[i][j] for i in range(n)), Fraction(0)) for j in range(n)]

    def remaining(x: tuple[Fraction, ...]) -> Fraction:
        return sum((weights[j] * (x[j] - fixed[j]) for j in range(n)), Fraction(0))

    vec = "(" + ", ".join(names) + ")"
    rows = "[" + ", ".join("[" + ", ".join(number_text(c) for c in r) + "]"
                           for r in matrix) + "]"
    text = [f"closed form: one cycle maps {vec} to M·{vec} + m with M = {rows}, "
            f"m = ({', '.join(number_text(c) for c in offset)}); M's spectral radius is "
            "below 1 (a power of M has norm < 1)",
            f"the cycle's dwell time is {total} at its entry; it vanishes at the fixed "
            f"point {vec}* = ({', '.join(number_text(c) for c in fixed)}), so the dwell "
            f"times sum to g·(I - M)^-1·({vec} - {vec}*) with g = "
            f"({', '.join(number_text(c) for c in g)})"]
    return remaining, text


def _why(a: HybridAutomaton, run: HybridRun, cycle: tuple[str, ...],
         zeno_time: Fraction) -> list[str]:
    """A conserved rate, when there is one: the sum of the variables changes at the same
    rate in every mode of the cycle (the tanks' total water)."""
    rates = {sum((a.mode(m).rate(v).const for v in a.variables), Fraction(0)) for m in cycle}
    if len(rates) != 1 or not a.constant_rate:
        return []
    rate = rates.pop()
    if rate >= 0:
        return []
    total = " + ".join(a.variables)
    first = run.segments[0]
    at_start = sum(first.entry, Fraction(0))
    at_zeno = at_start + rate * zeno_time
    return [f"why: {total} changes at {number_text(rate)} in every mode of the cycle, "
            f"from {number_text(at_start)} at t = 0 to {number_text(at_zeno)} at "
            f"t = {number_text(zeno_time)}; each switch comes when one variable reaches "
            "its threshold, and as the total runs down the time between switches shrinks "
            "geometrically"]


def _drain(a: HybridAutomaton) -> list[str]:
    """For constant rates whose sum is the same negative number in every mode: after
    when the total is below the sum of the thresholds, whatever the switching."""
    if not a.constant_rate:
        return []
    rates = {sum((m.rate(v).const for v in a.variables), Fraction(0)) for m in a.modes}
    thresholds = []
    for v in a.variables:
        found = {-c.lhs.const for j in a.jumps for c in comparisons(j.guard)
                 if c.lhs.coeffs == ((v, Fraction(1)),) and c.op in ("<=", "<")}
        if len(found) != 1:
            return []
        thresholds.append(found.pop())
    if len(rates) != 1 or (rate := rates.pop()) >= 0:
        return []
    total = sum(a.initial_values, Fraction(0))
    when = (sum(thresholds, Fraction(0)) - total) / rate
    return [f"whatever the switching, {' + '.join(a.variables)} changes at "
            f"{number_text(rate)} in every mode: from t = {number_text(when)} on it is below "
            "the sum of the thresholds, so no controller keeps every level above its "
            "threshold after then, and the levels fall further the longer the run"]


def _numerical_tail(run: HybridRun, cycle: tuple[str, ...]) -> ZenoReport:
    dwells = [float(d) for d in run.dwell_times()]
    p = len(cycle)
    sums = [sum(dwells[i:i + p]) for i in range(len(dwells) % p, len(dwells) - p + 1, p)]
    ratios = [b / c for c, b in zip(sums[-6:], sums[-5:], strict=False) if c > 0]
    jump_ratios = [b / c for c, b in zip(dwells[-6:], dwells[-5:], strict=False) if c > 0]
    lines = [f"mode cycle {_cycle_text(cycle)}, repeated by the numerical simulation "
             f"({run.jumps} jumps, the last at t = {float(run.end):.12g})"]
    if not ratios or max(ratios) >= 1 or max(ratios) - min(ratios) > 1e-3 * max(ratios):
        return ZenoReport(None, (*lines, "the cycle's dwell times do not decrease at a "
                                 "steady ratio; not decided (numerical)"), cycle,
                          exact=False, run=run)
    rho = sum(ratios) / len(ratios)
    zeno_time = float(run.end) + sums[-1] * rho / (1 - rho)
    per_jump = sum(jump_ratios) / len(jump_ratios)
    lines.append(f"dwell times shrink by {per_jump:.9g} per jump, {rho:.9g} per cycle "
                 f"(numerical: from the last {len(ratios) + 1} cycles of solve_ivp's event "
                 "times)")
    lines.append(f"the geometric series sums to t ≈ {zeno_time:.12g} (numerical)")
    head = f"Zeno (numerical): the jumps accumulate at t ≈ {zeno_time:.12g}"
    return ZenoReport(True, (head, *lines), cycle, per_jump, zeno_time, False, run)


def _regularised(a: HybridAutomaton, horizon: Fraction | None) -> ZenoReport:
    eps = a.min_dwell
    assert eps is not None
    plain = analyse_zeno(a.regularized(None), horizon) if horizon is None else None
    until = horizon or (Fraction(plain.zeno_time) if plain is not None and plain.zeno
                        and isinstance(plain.zeno_time, Fraction) else Fraction(10))
    run = simulate(a, until, max_jumps=int(until / eps) + 2)
    lines = [f"non-Zeno: regularised with a minimum dwell time of {number_text(eps)}, every "
             f"mode lasts at least {number_text(eps)}, so at most T/{number_text(eps)} + 1 "
             "jumps happen by any time T"]
    if plain is not None and plain.zeno:
        lines.append(f"(without it the jumps accumulate at t = {number_text(until)})")
    lines.append(f"up to t = {time_text(until, run.exact)}: {run.jumps} jumps; "
                 f"{run.reason if run.stop != 'time' else 'the run reaches the bound'}")
    lines += level_bounds(a, run)
    lines += _drain(a)
    return ZenoReport(False, tuple(lines), exact=run.exact, run=run)


def level_bounds(a: HybridAutomaton, run: HybridRun) -> list[str]:
    """How far each variable compared with a threshold in a guard (``x1 <= r1``) falls
    below it during ``run``: the lowest value at a visit's ends (a constant-rate flow is a
    straight line) or at the solver's samples inside it."""
    out = []
    for v in a.variables:
        thresholds = {-c.lhs.const for j in a.jumps for c in comparisons(j.guard)
                      if c.lhs.coeffs == ((v, Fraction(1)),) and c.op in ("<=", "<")}
        if len(thresholds) != 1:
            continue
        r = thresholds.pop()
        i = a.variables.index(v)
        lowest = min(min(s.entry[i], s.exit[i], *(Fraction(p[1][i]) for p in s.samples))
                     for s in run.segments)
        name = _threshold_name(a, v, r)
        below = r - lowest
        if below > 0:
            out.append(f"{v} falls to {time_text(lowest, run.exact)}, "
                       f"{time_text(below, run.exact)} below its threshold {name} = "
                       f"{number_text(r)}")
        else:
            out.append(f"{v} stays at or above its threshold {name} = {number_text(r)}")
    return out


def _threshold_name(a: HybridAutomaton, v: str, r: Fraction) -> str:
    """The parameter that a guard compares ``v`` with (``x1 <= r1``), or the number."""
    for j in a.jumps:
        m = re.search(rf"\b{re.escape(v)}\s*<=?\s*([A-Za-z_]\w*)", j.text)
        if m and dict(a.params).get(m.group(1)) == r:
            return m.group(1)
    return number_text(r)


def _inverse(m: Matrix) -> Matrix | None:
    n = len(m)
    aug = [row[:] + [Fraction(int(i == j)) for j in range(n)] for i, row in enumerate(m)]
    for col in range(n):
        pivot = next((r for r in range(col, n) if aug[r][col] != 0), None)
        if pivot is None:
            return None
        aug[col], aug[pivot] = aug[pivot], aug[col]
        lead = aug[col][col]
        aug[col] = [x / lead for x in aug[col]]
        for r in range(n):
            if r != col and aug[r][col] != 0:
                k = aug[r][col]
                aug[r] = [x - k * y for x, y in zip(aug[r], aug[col], strict=True)]
    return [row[n:] for row in aug]


def _contracting(m: Matrix) -> bool:
    """Whether some power of ``m`` up to the 4n-th has an infinity norm below 1 (then its
    spectral radius is below 1)."""
    n = len(m)
    power = m
    for _ in range(4 * n):
        if max((sum((abs(x) for x in row), Fraction(0)) for row in power),
               default=Fraction(0)) < 1:
            return True
        power = [[sum((power[i][k] * m[k][j] for k in range(n)), Fraction(0))
                  for j in range(n)] for i in range(n)]
    return False


def ratio_text(r: Fraction | float) -> str:
    """A ratio as ``1/2`` (exact) or a decimal (numerical)."""
    return f"{r.numerator}/{r.denominator}" if isinstance(r, Fraction) else f"{r:.9g}"


def check_zeno(a: HybridAutomaton) -> CheckResult:
    """The verdict on ``check zeno``: holds when the jumps are shown to accumulate at a
    finite time, fails when the automaton is shown non-Zeno, unknown otherwise; the
    report's lines are the details."""
    report = analyse_zeno(a)
    verdicts: dict[bool | None, Status] = {True: "holds", False: "fails", None: "unknown"}
    status = verdicts[report.zeno]
    if report.zeno:
        assert report.zeno_time is not None and report.ratio is not None
        when = (f"= {number_text(report.zeno_time)}" if isinstance(report.zeno_time, Fraction)
                else f"≈ {report.zeno_time:.12g}")
        message = (f"Zeno: jumps accumulate at t {when}, mode cycle "
                   f"{_cycle_text(report.cycle)}, dwell-time ratio {ratio_text(report.ratio)}"
                   + ("" if report.exact else " (numerical)"))
    elif report.zeno is False:
        message = report.lines[0]
    else:
        message = "not decided whether it is Zeno: " + report.lines[0]
    return CheckResult(status, message, details=report.lines[1:])
