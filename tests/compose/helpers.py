"""Small systems for the composition tests, written as ``.fsm`` text."""

from __future__ import annotations

from fsmcheck.lang.loader import Spec, load_file, load_text

from ..conftest import SPECS


def intersection() -> Spec:
    return load_file(SPECS / "intersection.fsm")


BROKEN_PEDESTRIAN = """
machine BrokenPed {
    input  sigR, sigG, sigY
    output pedG, pedR
    initial pedRed
    pedRed   -> pedGreen when sigR || sigG / pedG   # wrong: green with the cars
    pedRed   -> pedRed   else              / pedR
    pedGreen -> pedRed   when sigY         / pedR
    pedGreen -> pedGreen else              / pedG
}
system Broken {
    compose Environment, TrafficLight, BrokenPed
    check never sigG && pedG
}
"""


def broken(tmp_path: object) -> Spec:
    """The intersection with a pedestrian light that turns green with the cars."""
    from pathlib import Path

    d = Path(str(tmp_path))
    for name in ("traffic_light.fsm", "environment.fsm"):
        (d / name).write_text((SPECS / name).read_text())
    f = d / "broken.fsm"
    f.write_text('import "traffic_light.fsm"\nimport "environment.fsm"\n' + BROKEN_PEDESTRIAN)
    return load_file(f)


def lights_text(n: int, k: int) -> str:
    """The "lights N K" workload of benchmarks/bench_lights.py, for small N and K."""
    top = k - 1
    light = f"""machine Light {{
    input  isCar
    output sigR, sigG, sigY
    var t : 0..{top} = 0
    initial red
    red    -> green  when t == {top} && isCar  / sigG do t := 0
    red    -> red    when t == {top} && !isCar / sigR
    red    -> red    when t < {top}            / sigR do t := t + 1
    green  -> yellow when t == {top}           / sigY do t := 0
    green  -> green  when t < {top}            / sigG do t := t + 1
    yellow -> red    when t == {top}           / sigR do t := 0
    yellow -> yellow when t < {top}            / sigY do t := t + 1
}}
"""
    members = ", ".join(
        f"l{i} = Light(isCar -> isCar{i}, sigR -> sigR{i}, sigG -> sigG{i}, sigY -> sigY{i})"
        for i in range(1, n + 1))
    return light + f"system Lights {{\n    compose {members}\n}}\n"


def lights(n: int, k: int) -> Spec:
    return load_text(lights_text(n, k))
