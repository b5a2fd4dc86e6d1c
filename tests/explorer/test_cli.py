"""``fsmcheck explore``: what it writes, which subject it picks, and one-line errors
(exit 2) for bad input."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from ..cli.console import fsmcheck
from ..compose.helpers import BROKEN_PEDESTRIAN
from ..conftest import SPECS


def data_of(page: Path) -> dict[str, object]:
    text = page.read_text(encoding="utf-8")
    marker = '<script type="application/json" id="fsm-data">'
    start = text.index(marker) + len(marker)
    loaded: dict[str, object] = json.loads(text[start:text.index("</script>", start)])
    return loaded


def broken(tmp_path: Path) -> Path:
    for name in ("traffic_light.fsm", "environment.fsm"):
        (tmp_path / name).write_text((SPECS / name).read_text())
    f = tmp_path / "broken.fsm"
    f.write_text('import "traffic_light.fsm"\nimport "environment.fsm"\n' + BROKEN_PEDESTRIAN)
    return f


def test_explore_writes_one_self_contained_page(tmp_path: Path) -> None:
    out = tmp_path / "x.html"
    p = fsmcheck("explore", str(SPECS / "intersection.fsm"), "-o", str(out))
    assert p.returncode == 0, p.stderr
    assert p.stderr == f"wrote {out} (Intersection, 0 traces)\n"
    page = out.read_text(encoding="utf-8")
    for external in ("<script src", "<link", "http://", "https://", "@import", "url("):
        # The SVG namespace is a name, not an address the page fetches.
        assert external not in page.replace("http://www.w3.org/2000/svg", "")
    d = data_of(out)
    assert d["subject"] == "Intersection" and d["system"] is True
    assert page.count('<figure class="diagram"') == 4  # one diagram per member


def test_all_failures_embeds_the_counterexamples_and_exits_1(tmp_path: Path) -> None:
    f = broken(tmp_path)
    out = tmp_path / "b.html"
    p = fsmcheck("explore", str(f), "--all-failures", "-o", str(out))
    assert p.returncode == 1, p.stderr
    (t,) = data_of(out)["traces"]  # type: ignore[misc]
    assert t["name"].endswith("broken.fsm:15: check never sigG && pedG")
    assert t["watch"][0][0] == "sigG && pedG" and len(t["steps"]) == 4


def test_a_check_that_holds_embeds_its_witness(tmp_path: Path) -> None:
    out = tmp_path / "w.html"
    line = next(i for i, text in enumerate((SPECS / "intersection.fsm").read_text()
                                           .splitlines(), 1) if "reachable CycleMonitor" in text)
    p = fsmcheck("explore", str(SPECS / "intersection.fsm"), "--check", str(line), "-o", str(out))
    assert p.returncode == 0, p.stderr
    (t,) = data_of(out)["traces"]  # type: ignore[misc]
    assert t["name"].startswith("witness: ")


@pytest.mark.parametrize(("args", "message"), [
    (["traffic_light.fsm", "-o", "x.svg"], "-o x.svg: the explorer is an .html file"),
    (["traffic_light.fsm", "Nope", "-o", "x.html"], "no machine 'Nope'"),
    (["intersection.fsm", "TrafficLight", "--check", "3", "-o", "x.html"],
     "--check 3: there is no check on line 3"),
    (["traffic_light.fsm", "--trace", "missing.json", "-o", "x.html"],
     "--trace missing.json: no such file"),
    (["traffic_light.fsm", "--trace", "traffic_light.fsm", "-o", "x.html"],
     "--trace traffic_light.fsm: not JSON"),
    (["traffic_light.fsm", "--trace", "list.json", "-o", "x.html"], "not a trace"),
    (["traffic_light.fsm", "--trace", "other.json", "-o", "x.html"],
     "trace: other.json: step 0: no reaction of TrafficLight"),
    (["traffic_light.fsm", "--max-states", "0", "-o", "x.html"], "at least 1"),
    (["refinement.fsm", "-o", "x.html"], "SkippedYellow, WrongOutput: name the one to explore"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], message: str) -> None:
    for f in SPECS.glob("*.fsm"):
        (tmp_path / f.name).write_text(f.read_text())
    (tmp_path / "list.json").write_text("[1, 2]")
    (tmp_path / "other.json").write_text(json.dumps(
        {"steps": [{"state": "red", "input": [], "output": ["sigY"], "vars": {}}],
         "final": "red", "loop_start": None}))
    p = fsmcheck("explore", *args, cwd=tmp_path)
    assert p.returncode == 2, p.stdout + p.stderr
    assert message in p.stderr
    assert not (tmp_path / "x.html").exists()


COUNTER = """machine Counter {
    input up
    output top
    var n : 0..1000000 = 0
    initial s
    s -> s when up && n < 1000000 do n := n + 1
    s -> s when up && n == 1000000 / top do n := 0
    s -> s when !up
}"""


@pytest.mark.parametrize(("limit", "option"), [
    (["--max-states", "50"], "the state limit (--max-states)"),
    (["--max-states", "100000000", "--timeout", "0.3"], "the time limit (--timeout)"),
    (["--max-states", "100000000", "--max-memory", "1M"], "the memory limit (--max-memory)"),
])
def test_the_limits_end_the_exploration_with_exit_3(tmp_path: Path, limit: list[str],
                                                    option: str) -> None:
    spec = tmp_path / "c.fsm"
    spec.write_text(COUNTER)
    out = tmp_path / "c.html"
    p = fsmcheck("explore", str(spec), *limit, "-o", str(out))
    assert p.returncode == 3, p.stderr
    stats = re.search(rf"stopped at {re.escape(option)}: ([\d,]+) states explored, "
                      r"([\d,]+) found", p.stderr)
    assert stats is not None, p.stderr
    bound = data_of(out)["bound"]
    assert bound["complete"] is False  # type: ignore[index]
    assert (f"{bound['explored']:,}", f"{bound['found']:,}") == stats.groups()  # type: ignore[index]
    assert data_of(out)["stopped"] == option
    if limit[1] == "50":  # the bound: exactly 50 states expanded (a chain: 51 found)
        assert (bound["explored"], bound["found"]) == (50, 51)  # type: ignore[index]


def test_a_failing_check_is_exit_1_even_when_the_page_is_cut(tmp_path: Path) -> None:
    f = broken(tmp_path)
    p = fsmcheck("explore", str(f), "--all-failures", "--max-states", "2",
                 "-o", str(tmp_path / "b.html"))
    assert p.returncode == 1, p.stderr
    assert "stopped at the state limit (--max-states): 2 states explored" in p.stderr
