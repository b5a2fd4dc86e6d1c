"""The seed's Exercise 7: Zeno at t = 4 (closed form), the regularised model non-Zeno,
and bounded verification with replayed timed traces."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

from fsmcheck.hybrid.simulate import simulate
from fsmcheck.hybrid.zeno import analyse_zeno
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.hybrid import Affine, AllOf, Compare, holds
from fsmcheck.symbolic.hybrid_bmc import check_bounded_invariant

SPEC = Path(__file__).resolve().parents[2] / "specs" / "water_tanks.fsm"


def test_the_seed_tanks_are_zeno_at_4() -> None:
    tanks = load_file(SPEC).hybrids["WaterTanks"]
    report = analyse_zeno(tanks)
    assert report.zeno is True and report.exact
    # By hand: x1 + x2 = 1 falls at w - v1 - v2 = 1/4, and the dwell times are
    # 2, 1, 1/2, ... (x2 = 1 drains at 1/2; then x1 = 1/2 drains at 1/2; ...): sum 4.
    assert report.zeno_time == 4
    assert abs(float(report.zeno_time) - 4.0) < 1e-9
    assert report.cycle == ("q1", "q2")
    assert report.ratio == Fraction(1, 2)
    dwells = report.run.dwell_times() if report.run else []
    assert dwells[:4] == [2, 1, Fraction(1, 2), Fraction(1, 4)]
    assert any("closed form" in line for line in report.lines)


def test_regularised_tanks_are_not_zeno_and_the_levels_bound_is_stated() -> None:
    reg = load_file(SPEC).hybrids["WaterTanksRegularized"]
    assert reg.min_dwell == Fraction(1, 10)
    report = analyse_zeno(reg)
    assert report.zeno is False
    # Every dwell is at least 0.1; the levels' lowest values up to t = 4 by brute force:
    # the exact run sampled at every event.
    run = simulate(reg, Fraction(4), 1000)
    assert all(s.dwell >= Fraction(1, 10) for s in run.segments if s.jump is not None)
    lowest = min(min(s.entry[0], s.exit[0]) for s in run.segments)
    assert lowest < 0
    text = "\n".join(report.lines)
    assert f"x1 falls to {float(lowest):g}" in text and "below its threshold r1 = 0" in text


def test_an_unregularised_run_that_ends_is_not_zeno() -> None:
    a = load_text("""
hybrid Once {
    cont x : real = 0
    initial a
    mode a {
        flow x' = 1
    }
    mode b {
        flow x' = -1
    }
    a -> b when x >= 1
}""").hybrids["Once"]
    report = analyse_zeno(a, Fraction(20))
    assert report.zeno is None  # one jump, then the time bound: not a proof
    assert "1 jumps up to the time bound" in report.lines[0]


def _level(var: str, at_least: Fraction) -> Compare:
    return Compare(Affine.variable(var).minus(Affine.constant(at_least)), ">=")


def test_bmc_finds_a_too_strong_level_property_with_a_replayed_timed_trace() -> None:
    tanks = load_file(SPEC).hybrids["WaterTanks"]
    prop = AllOf((_level("x1", Fraction(0)), _level("x2", Fraction(1, 20))))
    result = check_bounded_invariant(tanks, prop, 6)
    assert result.status == "fails"
    # x2 = 1 - t/2 falls below 1/20 just after t = 19/10, in the first visit
    assert result.message == "violated from just after t = 1.9 after 0 jumps"
    assert result.details[0] == "timed trace (replayed by the simulator):"
    # a violation after some jumps: x1 >= 1/100 fails at the start (x1 = 0)
    later = check_bounded_invariant(tanks.regularized(Fraction(1, 10)),
                                    _level("x1", Fraction(-1, 100)), 10)
    assert later.status == "fails" and "after 5 jumps" in later.message
    # the reported point, checked here against the exact run (independent of z3)
    # x1 = 1/32 - (t - 31/8)/2 is -1/100 at t = 3.9575: violated just after, and the
    # point shown is inside the violation
    assert later.message == "violated from just after t = 3.9575 after 5 jumps"
    line = later.details[-2]
    shown = Fraction(line.split(":")[0].split("=")[1].strip())
    run = simulate(tanks.regularized(Fraction(1, 10)), Fraction(4), 100)
    seg = run.segments[5]
    assert (seg.mode, seg.start) == ("q2", Fraction(31, 8))
    assert Fraction(39575, 10000) < shown <= seg.end
    x1 = seg.entry[0] - Fraction(1, 2) * (shown - seg.start)
    assert f": in q2, x1 = {float(x1):g}, " in line
    assert not holds(_level("x1", Fraction(-1, 100)), {"x1": x1, "x2": Fraction(0)})


def test_bmc_says_holds_up_to_k_jumps_for_a_true_property() -> None:
    tanks = load_file(SPEC).hybrids["WaterTanks"]
    prop = AllOf((_level("x1", Fraction(0)), _level("x2", Fraction(0))))
    result = check_bounded_invariant(tanks, prop, 8)
    assert result.status == "holds"
    assert result.message.startswith("holds up to 8 jumps (up to t = 3.984375")
    never = check_bounded_invariant(tanks, Compare(Affine.variable("x1").plus(
        Affine.variable("x2")).minus(Affine.constant(Fraction(1))), ">"), 8, never=True)
    assert never.status == "holds"


def test_a_run_with_finitely_many_jumps_is_examined_whole() -> None:
    a = load_text("""
hybrid Once {
    cont x : real = 0
    initial a
    mode a {
        flow x' = 1
    }
    mode b {
        flow x' = 0
    }
    a -> b when x >= 1
}""").hybrids["Once"]
    result = check_bounded_invariant(a, Compare(Affine.variable("x").minus(
        Affine.constant(Fraction(1))), "<="), 5)
    assert result.status == "holds" and "the run makes only 1 jumps" in result.message


def test_a_linear_flow_is_zeno_numerically_where_the_analytic_answer_says() -> None:
    ball = load_file(SPEC.parents[1] / "examples" / "bouncing_ball.fsm").hybrids["Ball"]
    assert not ball.constant_rate
    report = analyse_zeno(ball)
    # By hand: x = 5 - 5t^2 lands at t = 1 with v = -10; a flight at speed u lasts
    # 2u/g, and u halves at every bounce: 1 + (1 + 1/2 + 1/4 + ...) = 3.
    assert report.zeno is True and not report.exact
    assert isinstance(report.zeno_time, float) and abs(report.zeno_time - 3) < 1e-6
    assert isinstance(report.ratio, float) and abs(report.ratio - 0.5) < 1e-5
    assert report.cycle == ("fly",)
    assert any("numerical" in line for line in report.lines)
