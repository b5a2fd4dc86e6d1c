"""Statechart pictures (fsmcheck/render/statechart.py): refinements as clusters, regions
dashed, an initial mark in every region, history marked H, preemption marked at the
start of its edge; `fsmcheck render` draws hierarchical machines so."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fsmcheck.cli.main import main
from fsmcheck.lang.loader import load_file
from fsmcheck.render.diagram import find_renderer, render_dot
from fsmcheck.render.statechart import statechart_dot

ROOT = Path(__file__).resolve().parents[2]


def _dot(file: str, name: str) -> str:
    flat = load_file(ROOT / "specs" / file).hierarchies[name]
    assert flat.source is not None
    return statechart_dot(flat.source)


def _edge(dot: str, src: str, dst: str) -> str:
    line = next(ln for ln in dot.splitlines() if ln.strip().startswith(f'"{src}" -> "{dst}"'))
    return line


def test_the_maintenance_light_has_clusters_initial_marks_history_and_preemption() -> None:
    dot = _dot("maintenance_light.fsm", "MaintainedLight")
    clusters = re.findall(r'subgraph "cluster ([^"]+)"', dot)
    assert clusters == ["MaintainedLight/cycle", "MaintainedLight/maintenance"]
    # one initial mark per region: the top level and the two refinements
    marks = re.findall(r'"([^"]+)/initial" \[shape=point', dot)
    assert marks == ["MaintainedLight", "cycle", "maintenance"]
    assert '"MaintainedLight/cycle/H" [shape=circle, label="H"' in dot
    back = _edge(dot, "MaintainedLight/maintenance/anchor", "MaintainedLight/cycle/H")
    assert "repaired" in back and "lhead" not in back
    fault = _edge(dot, "MaintainedLight/cycle/anchor", "MaintainedLight/maintenance/anchor")
    assert "arrowtail=odot" in fault and 'lhead="cluster MaintainedLight/maintenance"' in fault
    assert _edge(dot, "cycle/initial", "cycle/r")


def test_the_regions_of_an_and_state_are_dashed_clusters() -> None:
    dot = _dot("intersection_statechart.fsm", "IntersectionChart")
    dashed = re.findall(r'subgraph "cluster ([^"]+)" \{\s*label="[^"]+"; style=dashed;', dot)
    assert dashed == ["Environment", "Traffic", "Ped"]
    assert "timeR ∧ isCar / sigG" in _edge(dot, "Traffic/red", "Traffic/green")


def test_render_draws_the_statechart(tmp_path: Path) -> None:
    out = tmp_path / "light.dot"
    assert main(["render", str(ROOT / "specs" / "maintenance_light.fsm"), "MaintainedLight",
                 "-o", str(out)]) == 0
    assert out.read_text() == _dot("maintenance_light.fsm", "MaintainedLight")


def test_the_statechart_lays_out_as_svg() -> None:
    renderer = find_renderer()
    if renderer is None:
        pytest.skip("no Graphviz renderer")
    svg = render_dot(_dot("maintenance_light.fsm", "MaintainedLight"), "svg", renderer)
    assert b"<svg" in svg and b">H<" in svg
