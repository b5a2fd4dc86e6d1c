"""Regenerate the seed's figures in docs/figures/ (the pictures the README shows).

    python docs/make_figures.py          # write docs/figures/*
    python docs/make_figures.py --check  # exit 1 if a committed figure is out of date

Each Graphviz figure is committed twice: its DOT source (``NAME.dot``, what fsmcheck
writes: compared exactly) and its SVG, laid out by ``graphviz-pure`` because that
program writes the same bytes on every platform (compared exactly when graphviz-pure is
installed, which ``pip install -e .`` does). The timing diagram is drawn by fsmcheck
itself. No file carries a date or a version, so regenerating an unchanged figure changes
nothing. ``tests/render/test_figures.py`` runs the check.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from fsmcheck.analyses.simulate import run
from fsmcheck.analyses.tree import computation_tree
from fsmcheck.cli.inputs import parse_inputs
from fsmcheck.lang.loader import load_file
from fsmcheck.model.machine import Machine
from fsmcheck.render.diagram import find_renderer, machine_dot, render_dot
from fsmcheck.render.tree import tree_dot
from fsmcheck.render.wave import to_svg, wave_of_trace

ROOT = Path(__file__).resolve().parent.parent
FIGURES = ROOT / "docs" / "figures"
SPECS = ROOT / "specs"

# Example 1.10 (the seed): the traffic light's input sequence.
EXAMPLE_1_10 = "timeR; timeR isCar; absent; timeG; timeY; absent"


@dataclass(frozen=True)
class Figure:
    """One committed figure: its file stem, what it shows, how to make its source."""

    stem: str
    caption: str
    kind: str  # "dot": DOT laid out as SVG; "svg": SVG drawn by fsmcheck
    make: Callable[[], str]


def _machine(file: str, name: str) -> Machine:
    return load_file(SPECS / file).machine(name)


def _diagram(file: str, name: str, trace: str | None = None) -> Callable[[], str]:
    def make() -> str:
        m = _machine(file, name)
        return machine_dot(m, run(m, parse_inputs(trace)) if trace else None)

    return make


def _tree() -> str:
    first_three = parse_inputs(EXAMPLE_1_10)[:3]
    return tree_dot(computation_tree(_machine("light_order.fsm", "LightOrder"), first_three))


def _wave() -> str:
    m = _machine("traffic_light.fsm", "TrafficLight")
    return to_svg(wave_of_trace(m, run(m, parse_inputs(EXAMPLE_1_10))))


def _blocks() -> str:
    # docs/pictures.md: fsmcheck render specs/intersection.fsm Intersection -o x.svg
    from fsmcheck.render.blocks import system_dot

    return system_dot(load_file(SPECS / "intersection.fsm").systems["Intersection"])


def _cycle() -> str:
    # README (systems): fsmcheck wave specs/intersection.fsm Intersection --steps 8
    #     --signals sigR,sigY,sigG,pedG,pedR -o docs/figures/intersection-cycle.svg
    from fsmcheck.analyses.simulate import random_trace
    from fsmcheck.cli.wave_cmd import random_inputs

    m = _machine("intersection.fsm", "Intersection")
    trace = random_trace(m, random_inputs(m, 8, 0), 0)
    return to_svg(wave_of_trace(m, trace, ["sigR", "sigY", "sigG", "pedG", "pedR"]))


def _statechart_cycle() -> str:
    # docs/statecharts.md: fsmcheck wave specs/intersection_statechart.fsm
    #     IntersectionChart --inputs ";;;;;;;;" --signals sigR,sigY,sigG,pedG,pedR
    m = _machine("intersection_statechart.fsm", "IntersectionChart")
    trace = run(m, parse_inputs(";;;;;;;;"))
    return to_svg(wave_of_trace(m, trace, ["sigR", "sigY", "sigG", "pedG", "pedR"]))


def _statechart() -> str:
    # docs/statecharts.md: fsmcheck render specs/maintenance_light.fsm MaintainedLight
    from fsmcheck.render.statechart import statechart_dot

    flat = load_file(SPECS / "maintenance_light.fsm").hierarchies["MaintainedLight"]
    assert flat.source is not None
    return statechart_dot(flat.source)


def _hybrid_diagram() -> str:
    from fsmcheck.render.hybrid_diagram import hybrid_dot

    return hybrid_dot(load_file(SPECS / "water_tanks.fsm").hybrids["WaterTanks"])


def _hybrid_run(name: str, title: str) -> Callable[[], str]:
    """A run of the water tanks up to t = 5 as plotted by ``fsmcheck simulate -o``, with
    the Zeno point marked when there is one (matplotlib)."""
    def make() -> str:
        from fractions import Fraction

        from fsmcheck.hybrid.simulate import simulate
        from fsmcheck.hybrid.zeno import analyse_zeno
        from fsmcheck.render.hybrid_plot import plot_run

        automaton = load_file(SPECS / "water_tanks.fsm").hybrids[name]
        report = analyse_zeno(automaton)
        zeno = report.zeno_time if report.zeno else None
        run_ = simulate(automaton, Fraction(5), 200)  # beyond, finer than a pixel
        return plot_run(run_, "svg", zeno, title).decode("utf-8")

    return make


FIGURE_LIST = (
    Figure("traffic_light", "Figure 1.5: the traffic light controller", "dot",
           _diagram("traffic_light.fsm", "TrafficLight")),
    Figure("cars", "Figure 1.6: cars at a traffic light (non-deterministic)", "dot",
           _diagram("cars.fsm", "Cars")),
    Figure("light_order", "Figure 1.7: the specification of the light order", "dot",
           _diagram("light_order.fsm", "LightOrder")),
    Figure("light_order_tree", "Figure 1.8: the computation tree of Figure 1.7 for the "
           "first three inputs of Example 1.10", "dot", _tree),
    Figure("traffic_light_trace", "Example 1.10's trace highlighted on Figure 1.5", "dot",
           _diagram("traffic_light.fsm", "TrafficLight", EXAMPLE_1_10)),
    Figure("traffic_light_wave", "Example 1.10 as a timing diagram", "svg", _wave),
    Figure("intersection-cycle", "Exercise 5: the intersection over one cycle", "svg",
           _cycle),
    Figure("statechart-cycle", "Exercise 5 as one statechart: one cycle", "svg",
           _statechart_cycle),
    Figure("intersection_blocks", "Exercise 5: the intersection as a block diagram", "dot",
           _blocks),
    Figure("maintenance_light", "A statechart: the light with a maintenance mode", "dot",
           _statechart),
    Figure("water_tanks", "Figure 1.12: the water tanks, flows and invariants in the modes",
           "dot", _hybrid_diagram),
    Figure("water_tanks_zeno", "Exercise 7 (a): x1 and x2 up to the Zeno point", "svg",
           _hybrid_run("WaterTanks", "WaterTanks: the switches accumulate at t = 4 (Zeno)")),
    Figure("water_tanks_regularized", "Exercise 7 (b): regularised with EPS = 0.1", "svg",
           _hybrid_run("WaterTanksRegularized",
                       "WaterTanksRegularized: every mode lasts at least 0.1")),
)


def expected_files() -> dict[str, bytes | None]:
    """File name -> content; None for a Graphviz SVG that cannot be drawn here."""
    renderer = find_renderer(prefer="graphviz-pure")
    if renderer is not None and renderer.name != "graphviz-pure":
        renderer = None  # only graphviz-pure's bytes are the same everywhere
    out: dict[str, bytes | None] = {}
    for fig in FIGURE_LIST:
        text = fig.make()
        if fig.kind == "svg":
            out[f"{fig.stem}.svg"] = text.encode("utf-8")
            continue
        out[f"{fig.stem}.dot"] = text.encode("utf-8")
        out[f"{fig.stem}.svg"] = (render_dot(text, "svg", renderer)
                                  if renderer is not None else None)
    return out


def stale_files() -> tuple[list[str], list[str]]:
    """(figures that differ from what fsmcheck makes now, figures not compared)."""
    stale, unchecked = [], []
    for name, content in expected_files().items():
        path = FIGURES / name
        if content is None:
            unchecked.append(name)
        elif not path.is_file() or path.read_bytes() != content:
            stale.append(name)
    return stale, unchecked


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--check", action="store_true",
                   help="compare instead of writing; exit 1 if a figure is out of date")
    args = p.parse_args(argv)
    if args.check:
        stale, unchecked = stale_files()
        for name in unchecked:
            print(f"not compared (graphviz-pure is not installed): {name}")
        for name in stale:
            print(f"out of date: docs/figures/{name}")
        if stale:
            print("run: python docs/make_figures.py")
        return 1 if stale else 0
    files = expected_files()
    missing = [n for n, c in files.items() if c is None]
    if missing:
        print("graphviz-pure is needed to draw the committed SVGs: pip install graphviz-pure",
              file=sys.stderr)
        return 2
    FIGURES.mkdir(parents=True, exist_ok=True)
    for name, content in files.items():
        assert content is not None
        path = FIGURES / name
        if not path.is_file() or path.read_bytes() != content:
            path.write_bytes(content)
            print(f"wrote docs/figures/{name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
