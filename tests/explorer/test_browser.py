"""The explorer in a real headless Chromium: clicking through it gives what the command
line gives (Example 1.10, the broken pedestrian light's counterexample), names stay
text, and the page logs no error (the ``page`` fixture checks that after every test)."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

from fsmcheck.analyses.simulate import reactions
from fsmcheck.explorer import explorer_html
from fsmcheck.lang.loader import load_file
from fsmcheck.model.expr import Not, Signal, holds
from fsmcheck.model.machine import Machine
from fsmcheck.model.trace import Trace, format_symbol
from fsmcheck.render.wave import wave_of_trace, write_vcd

from ..cli.console import fsmcheck
from ..compose.helpers import BROKEN_PEDESTRIAN, broken
from ..conftest import SPECS
from .browser import Page

EXAMPLE_1_10 = ["timeR", "timeR isCar", "absent", "timeG", "timeY", "absent"]
TRAFFIC_INPUTS = ["timeR", "timeG", "timeY", "isCar"]


def explore(tmp_path: Path, *args: str, cwd: Path | None = None,
            codes: tuple[int, ...] = (0, 1)) -> Path:
    out = tmp_path / "explorer.html"
    p = fsmcheck("explore", *args, "-o", str(out), cwd=cwd or tmp_path)
    assert p.returncode in codes, p.stderr
    return out


def cells(page: Page, row: str) -> list[str]:
    texts: list[str] = page.page.locator(f"{row} td").all_inner_texts()
    return texts


def download(page: Page, action: str) -> str:
    with page.page.expect_download() as d:
        page.click(f'[data-action="{action}"]')
    return Path(d.value.path()).read_text(encoding="utf-8")


def test_replaying_example_1_10_by_clicking_gives_what_run_gives(page: Page,
                                                                 tmp_path: Path) -> None:
    spec = str(SPECS / "traffic_light.fsm")
    expected = json.loads(fsmcheck("run", spec, "TrafficLight", "--inputs",
                                   "; ".join(EXAMPLE_1_10), "--format", "json").stdout)
    page.open(explore(tmp_path, spec, "TrafficLight"))
    assert page.text("[data-current-state]") == "red"
    for reaction in EXAMPLE_1_10:
        for s in TRAFFIC_INPUTS:
            page.page.set_checked(f'[data-signal="{s}"]', s in reaction.split())
        page.click('[data-action="react"]')
    machine = load_file(spec).machine("TrafficLight")
    assert page.page.locator("tr[data-step]").count() == 6
    for i, step in enumerate(expected["steps"]):
        row = cells(page, f'tr[data-step="{i}"]')
        assert row[:4] == [str(i), step["state"],
                           format_symbol(frozenset(step["input"]), machine.inputs),
                           format_symbol(frozenset(step["output"]), machine.outputs)]
    assert page.text("[data-current-state]") == expected["final"] == "red"
    # The marked edge is the reaction just taken: red -> red (else / sigR).
    assert page.page.locator('figure g.edge.taken text').all_text_contents() == ["else / sigR"]

    exported = json.loads(download(page, "export-json"))
    assert exported == expected
    (tmp_path / "exported.json").write_text(json.dumps(exported))
    (tmp_path / "inputs.txt").write_text(download(page, "export-inputs"))
    again = fsmcheck("run", spec, "TrafficLight", "--inputs-file",
                     str(tmp_path / "inputs.txt"), "--format", "json")
    assert json.loads(again.stdout) == expected

    page.click('[data-action="back"]')
    page.click('[data-action="back"]')
    assert page.text("[data-current-state]") == expected["steps"][4]["state"] == "yellow"
    assert page.page.locator("tr.cursor").get_attribute("data-step") == "4"
    page.click('[data-action="forward"]')
    assert page.text("[data-current-state]") == "red"
    page.page.fill("[data-jump]", "2")
    page.click('[data-action="jump"]')
    assert page.text("[data-current-state]") == "green"

    # The exported trace loads back into the explorer as a trace to replay.
    page.open(explore(tmp_path, spec, "TrafficLight", "--trace", "exported.json"))
    assert page.page.locator("tr[data-step]").count() == 6
    assert page.text("[data-current-state]") == "red"


def test_the_broken_pedestrian_light_counterexample_replays_to_the_violation(
        page: Page, tmp_path: Path) -> None:
    for name in ("traffic_light.fsm", "environment.fsm"):
        (tmp_path / name).write_text((SPECS / name).read_text())
    (tmp_path / "broken.fsm").write_text(
        'import "traffic_light.fsm"\nimport "environment.fsm"\n' + BROKEN_PEDESTRIAN)
    result = fsmcheck("check", "broken.fsm", "--format", "json", cwd=tmp_path)
    assert result.returncode == 1
    (tmp_path / "result.json").write_text(result.stdout)
    (r,) = json.loads(result.stdout)["results"]
    trace = Trace.from_json(r["counterexample"])

    page.open(explore(tmp_path, "broken.fsm", "--trace", "result.json"))
    names = [s.state for s in trace.steps] + [trace.final]
    shown = [page.text("[data-current-state]")]
    while page.page.locator('[data-action="forward"]').is_enabled():
        page.click('[data-action="forward"]')
        shown.append(page.text("[data-current-state]"))
    assert shown == ["{" + ", ".join(f"{m}: {s}" for m, s in n.parts) + "}"  # type: ignore[attr-defined]
                     for n in names]
    # The check's guard is watched; it first holds at the last reaction, as check said.
    assert page.page.locator("#trace-head th").all_inner_texts()[-1] == "sigG && pedG"
    guard = (Signal("sigG"), Signal("pedG"))
    watched = [cells(page, f'tr[data-step="{i}"]')[-1] for i in range(len(trace.steps))]
    assert watched == [str(all(holds(g, s.input | s.output) for g in guard)).lower()
                       for s in trace.steps] == ["false", "false", "false", "true"]
    assert "holds at reaction 3" in page.text("#trace-note")

    # --check LINE embeds the same counterexample, found by the explorer's own run.
    page.open(explore(tmp_path, "broken.fsm", "--check", str(r["line"])))
    assert page.page.locator("tr[data-step]").count() == len(trace.steps)
    assert page.page.evaluate("fsmExplorer.traceJson()") == r["counterexample"]


def test_at_the_violating_step_table_watch_diagrams_and_step_box_agree(
        page: Page, tmp_path: Path) -> None:
    result = fsmcheck("check", str(broken(tmp_path).path), "--format", "json", cwd=tmp_path)
    (tmp_path / "result.json").write_text(result.stdout)
    (r,) = json.loads(result.stdout)["results"]
    trace = Trace.from_json(r["counterexample"])
    parts = [dict(s.parts) for s in trace.states]  # type: ignore[attr-defined]
    members = list(parts[0])
    page.open(explore(tmp_path, "broken.fsm", "--trace", "result.json"))
    violating = len(trace.steps) - 1  # `never sigG && pedG` fails at the last reaction
    page.page.fill("[data-jump]", str(violating))
    page.click('[data-action="jump"]')
    for step in (violating, 0, len(trace.steps)):
        if step != violating:
            page.click(f'tr[data-step="{step}"]' if step < len(trace.steps)
                       else "tr[data-final]")
        # The step box follows the cursor (clicking a row, jumping).
        assert page.page.input_value("[data-jump]") == str(step)
        assert page.page.locator("tr.cursor td").first.inner_text() == (
            str(step) if step < len(trace.steps) else "final")
        # Each member's diagram marks its state at this step and the transition of the
        # reaction the row shows (after the last one, the reaction that led there).
        shown = min(step, len(trace.steps) - 1)
        for k, name in enumerate(members):
            fig = f'figure[data-member="{k}"]'
            assert page.page.locator(f"{fig} g.node.current > title").all_text_contents() \
                == [parts[step][name]]
            assert page.page.locator(f"{fig} g.edge.taken > title").all_text_contents() \
                == [f"{parts[shown][name]}->{parts[shown + 1][name]}"]
    page.click(f'tr[data-step="{violating}"]')
    assert page.text("[data-watch-value=\"0\"]") == "true"  # the guard holds here
    assert cells(page, "tr.cursor")[-1] == "true"


def test_names_with_markup_are_shown_as_text(page: Page, tmp_path: Path) -> None:
    evil = "<img src=x onerror=alert(1)>"
    sig = '"><script>alert(2)</script>'
    m = Machine.build("M<b>", inputs=[sig], outputs=["o"], states=[evil, "b"],
                      initial=[evil], transitions=[(evil, "b", Signal(sig), ["o"]),
                                                   (evil, evil, Not(Signal(sig)), []),
                                                   ("b", evil, None, [])])
    out = tmp_path / "evil.html"
    out.write_text(explorer_html(m), encoding="utf-8")
    page.open(out)
    assert page.text("[data-current-state]") == evil
    assert page.page.locator("img").count() == 0
    assert page.page.locator("main script").count() == 0
    assert evil in page.page.locator("figure svg").text_content()
    assert page.page.locator(f'label:has-text("{sig[2:8]}")').count() == 1
    page.page.set_checked("[data-signal]", True)
    page.click('[data-action="react"]')
    assert page.text("[data-current-state]") == "b"
    assert page.page.title() == "M<b> — fsmcheck explorer"


def test_non_deterministic_choices_are_the_simulators(page: Page, tmp_path: Path) -> None:
    spec = SPECS / "cars.fsm"
    machine = load_file(spec).machine("Cars")
    page.open(explore(tmp_path, str(spec), "Cars"))
    assert page.page.locator("[data-initial]").count() == 2
    page.click('[data-initial="1"]')
    assert page.text("[data-current-state]") == "car"
    choices = page.page.locator("[data-choice]").all_inner_texts()
    expected = [f"→ {r.target} / {format_symbol(r.output)}"
                for r in reactions(machine, "car", frozenset())]
    assert choices == expected
    assert page.page.locator('[data-action="react"]').is_enabled()
    page.click('[data-action="react"]')  # several updates: react asks for a choice
    assert "2 possible updates" in page.text("[data-status]")
    page.click('[data-choice="0"]')
    assert page.text("[data-current-state]") == "noCar"
    page.click('[data-action="random"]')
    assert page.text("[data-current-state]") in ("noCar", "car")
    assert page.page.locator("tr[data-step]").count() == 2


def test_the_watch_box_and_vcd_agree_with_python(page: Page, tmp_path: Path) -> None:
    spec = str(SPECS / "intersection.fsm")
    p = fsmcheck("run", spec, "Intersection", "--inputs", ";" * 9, "--format", "json")
    (tmp_path / "run.json").write_text(p.stdout)
    trace = Trace.from_json(json.loads(p.stdout))
    page.open(explore(tmp_path, spec, "--trace", "run.json"))
    text = "TrafficLight.green || count >= 3 && !pedR"
    page.page.fill("[data-watch-input]", text)
    page.click('[data-action="watch"]')
    assert page.text("[data-watch-error]") == ""
    spec_loaded = load_file(spec)
    guard = next(c.arg for c in load_file(_with_check(tmp_path, text)).checks
                 if c.text == f"always {text}")
    shown = [cells(page, f'tr[data-step="{i}"]')[-1] for i in range(len(trace.steps))]
    python = [str(holds(guard, s.input | s.output, dict(s.vars),  # type: ignore[arg-type]
                        dict(s.state.parts))).lower()  # type: ignore[attr-defined]
              for s in trace.steps]
    assert shown == python and "true" in python and "false" in python
    page.page.fill("[data-watch-input]", "count +")
    page.click('[data-action="watch"]')
    assert "unexpected end of text" in page.text("[data-watch-error]")

    # The VCD says, at every time, what fsmcheck's own VCD writer says.
    mine = io.StringIO()
    write_vcd(wave_of_trace(spec_loaded.machine("Intersection"), trace), mine)
    assert vcd_values(download(page, "export-vcd")) == vcd_values(mine.getvalue())


def _with_check(tmp_path: Path, text: str) -> Path:
    src = (SPECS / "intersection.fsm").read_text()
    for name in ("traffic_light.fsm", "pedestrian_light.fsm", "environment.fsm"):
        (tmp_path / name).write_text((SPECS / name).read_text())
    f = tmp_path / "watched.fsm"
    f.write_text(src.replace("    check deterministic\n",
                             f"    check deterministic\n    check always {text}\n", 1))
    return f


def vcd_values(text: str) -> dict[str, list[str]]:
    """Each variable's value at every time, by its scoped name (identifiers differ)."""
    scope: list[str] = []
    names: dict[str, str] = {}
    changes: dict[str, dict[int, str]] = {}
    t = 0
    end = 0
    for line in text.splitlines():
        words = line.split()
        if not words:
            continue
        if words[0] == "$scope":
            scope.append(words[2])
        elif words[0] == "$upscope":
            scope.pop()
        elif words[0] == "$var":
            names[words[3]] = ".".join([*scope, words[4]])
        elif words[0].startswith("#"):
            t = end = int(words[0][1:])
        elif words[0][0] in "sb" and len(words) == 2:
            changes.setdefault(names[words[1]], {})[t] = words[0][1:]
        elif re.fullmatch(r"[01xz]\S+", words[0]):
            changes.setdefault(names[words[0][1:]], {})[t] = words[0][0]
    out = {}
    for name, by_time in changes.items():
        value, series = "", []
        for time in range(end + 1):
            value = by_time.get(time, value)
            series.append(str(int(value, 2)) if value.isdigit() and name.endswith("count")
                          else value)
        out[name] = series
    return out


def test_the_page_says_when_the_bound_was_reached(page: Page, tmp_path: Path) -> None:
    page.open(explore(tmp_path, str(SPECS / "intersection.fsm"), "--max-states", "3",
                      codes=(3,)))
    assert "Bound reached: 3 states explored" in page.text("#bound")
    for _ in range(3):
        page.click('[data-action="react"]')
    assert "beyond the bound of 3 explored states" in page.text("[data-status]")
    assert not page.page.locator('[data-action="react"]').is_enabled()


def test_a_lassos_loop_is_marked_and_exported(page: Page, tmp_path: Path) -> None:
    lasso = {"steps": [{"state": "red", "input": ["isCar", "timeR"], "output": ["sigG"],
                        "vars": {}},
                       {"state": "green", "input": ["timeG"], "output": ["sigY"], "vars": {}},
                       {"state": "yellow", "input": ["timeY"], "output": ["sigR"], "vars": {}}],
             "final": "red", "loop_start": 0}
    (tmp_path / "lasso.json").write_text(json.dumps(lasso))
    page.open(explore(tmp_path, str(SPECS / "traffic_light.fsm"), "--trace", "lasso.json"))
    assert page.page.locator("tr.loop").count() == 3
    assert cells(page, "tr[data-final]")[0] == "final ↻ 0"
    assert "the loop starts at step 0" in page.text("[data-position]")
    assert page.page.evaluate("fsmExplorer.traceJson()") == lasso
    page.click('[data-action="forward"]')
    page.page.set_checked('[data-signal="timeG"]', False)
    page.click('[data-action="react"]')  # a different future: no longer the lasso
    assert page.page.locator("tr.loop").count() == 0
    assert page.page.evaluate("fsmExplorer.traceJson()")["loop_start"] is None


def test_a_reaction_that_leaves_a_range_is_shown_not_taken(page: Page, tmp_path: Path) -> None:
    (tmp_path / "counter.fsm").write_text("""machine Counter {
    input up
    var n : 0..1 = 0
    initial s
    s -> s when up do n := n + 1
    s -> s else
    check always true
}
""")
    result = fsmcheck("check", "counter.fsm", "--format", "json", cwd=tmp_path)
    assert result.returncode == 1
    (tmp_path / "result.json").write_text(result.stdout)
    page.open(explore(tmp_path, "counter.fsm", "--trace", "result.json"))
    page.page.keyboard.press("ArrowRight")
    assert page.text("[data-current-vars]") == "n=1"
    assert "the trace ends here: n := 2 leaves the range 0..1" in page.text("[data-status]")
    page.page.set_checked('[data-signal="up"]', True)
    page.click('[data-action="react"]')
    assert "leaves a variable's range: n := 2" in page.text("[data-status]")
    assert page.page.locator("tr[data-step]").count() == 1
    page.page.keyboard.press("ArrowLeft")
    assert page.text("[data-current-vars]") == "n=0"


def test_the_values_of_an_enumerated_input_are_exclusive(page: Page, tmp_path: Path) -> None:
    spec = str(SPECS / "signal_head.fsm")
    page.open(explore(tmp_path, spec, "LampDriver"))
    page.page.set_checked('[data-signal="light=red"]', True)
    page.page.set_checked('[data-signal="light=green"]', True)  # clears light=red
    assert not page.page.is_checked('[data-signal="light=red"]')
    page.click('[data-action="react"]')
    machine = load_file(spec).machine("LampDriver")
    [r] = reactions(machine, "on", frozenset({"light=green"}))
    assert cells(page, 'tr[data-step="0"]')[-1] == format_symbol(r.output)
