"""The figures of docs/hybrid.md: the seed's water tanks (Figure 1.12) and their runs up
to t = 5, without and with regularisation (``python docs/make_hybrid_figures.py``)."""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fsmcheck.hybrid.simulate import simulate  # noqa: E402
from fsmcheck.hybrid.zeno import analyse_zeno  # noqa: E402
from fsmcheck.lang.loader import load_file  # noqa: E402
from fsmcheck.render.diagram import render_dot  # noqa: E402
from fsmcheck.render.hybrid_diagram import hybrid_dot  # noqa: E402
from fsmcheck.render.hybrid_plot import plot_run  # noqa: E402


def main() -> None:
    spec = load_file(ROOT / "specs" / "water_tanks.fsm")
    out = ROOT / "docs" / "figures"
    tanks = spec.hybrids["WaterTanks"]
    (out / "water_tanks.svg").write_bytes(render_dot(hybrid_dot(tanks), "svg"))
    zeno = analyse_zeno(tanks).zeno_time
    run = simulate(tanks, Fraction(5), 200)  # beyond, the switches are finer than a pixel
    (out / "water_tanks_zeno.svg").write_bytes(
        plot_run(run, "svg", zeno, "WaterTanks: the switches accumulate at t = 4 (Zeno)"))
    reg = spec.hybrids["WaterTanksRegularized"]
    run = simulate(reg, Fraction(5), 1000)
    (out / "water_tanks_regularized.svg").write_bytes(
        plot_run(run, "svg", None, "WaterTanksRegularized: every mode lasts at least 0.1"))


if __name__ == "__main__":
    main()
