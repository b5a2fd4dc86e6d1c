"""The simulator against independent computations: the closed form of a two-tank
automaton with random rates (exact rationals, every event), and a linear thermostat
against the exponential solution and against solve_ivp run here at tight tolerances."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from fsmcheck.hybrid.simulate import simulate
from fsmcheck.lang.loader import load_text

TANKS = """
hybrid Tanks {{
    param w = {w}, v1 = {v1}, v2 = {v2}, r1 = {r1}, r2 = {r2}
    cont x1 : real = {x1}
    cont x2 : real = {x2}
    initial q1
    mode q1 {{
        flow x1' = w - v1, x2' = -v2
        inv x2 >= r2
    }}
    mode q2 {{
        flow x1' = -v1, x2' = w - v2
        inv x1 >= r1
    }}
    q1 -> q2 when x2 <= r2
    q2 -> q1 when x1 <= r1
}}
"""

rates = st.fractions(min_value=Fraction(1, 20), max_value=Fraction(3), max_denominator=20)
levels = st.fractions(min_value=Fraction(0), max_value=Fraction(2), max_denominator=16)


def _decimal(q: Fraction) -> str:
    """``q`` as a decimal literal (the language has no division): exact for these."""
    digits = 0
    while (q * 10**digits).denominator != 1:
        digits += 1
    scaled = q.numerator * 10**digits // q.denominator
    if digits == 0:
        return str(scaled)
    return f"{scaled // 10**digits}.{scaled % 10**digits:0{digits}d}"


def _dec(q: Fraction) -> Fraction:
    """The nearest value with a terminating decimal (denominator 2^a 5^b)."""
    return Fraction(round(q * 1000), 1000)


@settings(max_examples=40, deadline=None)
@given(w=rates, v1=rates, v2=rates, r1=levels, r2=levels, d1=levels, d2=levels)
def test_constant_rates_match_the_closed_form_at_every_event(
        w: Fraction, v1: Fraction, v2: Fraction, r1: Fraction, r2: Fraction,
        d1: Fraction, d2: Fraction) -> None:
    w, v1, v2, r1, r2, d1, d2 = map(_dec, (w, v1, v2, r1, r2, d1, d2))
    x1, x2 = r1 + d1, r2 + d2 + Fraction(1, 10)
    text = TANKS.format(w=_decimal(w), v1=_decimal(v1), v2=_decimal(v2), r1=_decimal(r1),
                        r2=_decimal(r2), x1=_decimal(x1), x2=_decimal(x2))
    automaton = load_text(text).hybrids["Tanks"]
    run = simulate(automaton, Fraction(50), max_jumps=12)
    # The reference: in q1 tank 2 drains at v2 until it reaches r2 (tank 1 changes at
    # w - v1); in q2 the roles swap. A tank that does not drain never switches.
    t, mode, a, b = Fraction(0), "q1", x1, x2
    for seg in run.segments:
        assert (seg.mode, seg.start, seg.entry) == (mode, t, (a, b))
        if seg.jump is None:
            break
        if mode == "q1":
            dwell = max(Fraction(0), (b - r2) / v2)  # 0: the guard holds at entry
            a, b, mode = a + (w - v1) * dwell, r2, "q2"
        else:
            dwell = max(Fraction(0), (a - r1) / v1)
            a, b, mode = r1, b + (w - v2) * dwell, "q1"
        t += dwell
        assert (seg.end, seg.exit) == (t, (a, b))
    assert run.stop in ("jumps", "time", "blocked", "instant loop")
    if run.stop == "jumps":
        assert run.jumps == 12
    if run.stop == "instant loop":  # both at their thresholds: switching without end
        last = run.segments[-1]
        assert any((s.mode, s.entry, s.start) == (last.mode, last.entry, last.start)
                   for s in run.segments[:-1])


THERMOSTAT = """
hybrid Thermostat {
    param k = 0.5, heat = 15, low = 18, high = 22
    cont x : real = 20
    initial on
    mode on {
        flow x' = -k * x + heat
        inv x <= high
    }
    mode off {
        flow x' = -k * x
        inv x >= low
    }
    on -> off when x >= high
    off -> on when x <= low
}
"""


def test_linear_flows_match_the_exponential_solution_and_solve_ivp() -> None:
    automaton = load_text(THERMOSTAT).hybrids["Thermostat"]
    assert not automaton.constant_rate
    run = simulate(automaton, Fraction(12), max_jumps=50)
    assert run.stop == "time" and not run.exact and run.jumps >= 3
    k = 0.5
    # x' = -k x + c has x(t) = c/k + (x0 - c/k) e^{-kt}: the threshold is reached at
    # t = ln((x0 - c/k) / (th - c/k)) / k.
    x, t, mode = 20.0, 0.0, "on"
    for seg in run.segments[:-1]:
        c, th = (15.0, 22.0) if mode == "on" else (0.0, 18.0)
        dwell = math.log((x - c / k) / (th - c / k)) / k
        t += dwell
        x = th
        assert abs(float(seg.end) - t) < 1e-8
        assert abs(float(seg.exit[0]) - th) < 1e-8
        # solve_ivp, here, from the segment's own entry to its exit event
        sol = solve_ivp(lambda _t, y, c=c: -k * y + c, (float(seg.start), float(seg.start) + 20),
                        np.array([float(seg.entry[0])]), method="DOP853", rtol=1e-12,
                        atol=1e-12, events=lambda _t, y, th=th: y[0] - th)
        assert abs(sol.t_events[0][0] - float(seg.end)) < 1e-8
        mode = "off" if mode == "on" else "on"


def test_a_run_says_why_it_stopped() -> None:
    tanks = load_text(TANKS.format(w="0.75", v1="0.5", v2="0.5", r1="0", r2="0", x1="0",
                                   x2="1")).hybrids["Tanks"]
    assert simulate(tanks, Fraction(3, 2)).reason == "reached the time bound t = 1.5"
    jumps = simulate(tanks, Fraction(10), max_jumps=3)
    assert jumps.stop == "jumps" and jumps.reason == "stopped after 3 jumps at t = 3.5"
    blocked = load_text("""
hybrid B {
    cont x : real = 0
    initial a
    mode a {
        flow x' = 1
        inv x <= 1
    }
}""").hybrids["B"]
    run = simulate(blocked, Fraction(5))
    assert run.stop == "blocked" and run.end == 1
    assert "invariant x <= 1 of mode a stops holding" in run.reason
