"""Bad hybrid automata: the exact diagnostics (golden files beside the bad files).

``tests/data/bad_hybrid/NAME.fsm`` is checked against ``NAME.expected``;
``FSMCHECK_REGEN=1`` rewrites the golden files instead (review the diff).
"""

from __future__ import annotations

import os

import pytest

from fsmcheck.cli.main import main

from ..conftest import DATA
from ..lang.golden import assert_well_formed

BAD = DATA / "bad_hybrid"
NAMES = sorted(p.name for p in BAD.glob("*.fsm"))


@pytest.mark.parametrize("name", NAMES)
def test_golden_diagnostic(name: str, capsys: pytest.CaptureFixture[str],
                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(BAD)
    capsys.readouterr()
    assert main(["check", name]) == 2
    stderr = capsys.readouterr().err
    assert_well_formed(stderr)
    expected = BAD / name.replace(".fsm", ".expected")
    if os.environ.get("FSMCHECK_REGEN") == "1":
        expected.write_text(stderr, encoding="utf-8")
    assert stderr == expected.read_text(encoding="utf-8")


def test_every_bad_file_has_its_golden_file() -> None:
    assert NAMES and {p.stem for p in BAD.glob("*.expected")} == {n[:-4] for n in NAMES}


def test_a_hybrid_automaton_is_not_a_machine(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", str(DATA.parent.parent / "specs" / "water_tanks.fsm"), "WaterTanks",
                 "--inputs", "absent"])
    assert code == 2
    err = capsys.readouterr().err
    assert "'WaterTanks' is a hybrid automaton, not a finite-state machine" in err
    assert "Traceback" not in err


def test_simulate_writes_csv_and_a_plot(tmp_path: object, capsys: pytest.CaptureFixture[str]
                                        ) -> None:
    from pathlib import Path

    out = Path(str(tmp_path))
    spec = str(DATA.parent.parent / "specs" / "water_tanks.fsm")
    assert main(["simulate", spec, "WaterTanks", "--until", "5", "--max-jumps", "4",
                 "-o", str(out / "run.csv")]) == 0
    text = capsys.readouterr().out
    assert text.splitlines()[0] == "WaterTanks: exact (closed form), 4 jumps; stopped after " \
                                   "4 jumps at t = 3.75"
    rows = (out / "run.csv").read_text().splitlines()
    assert rows[0] == "t,mode,x1,x2" and rows[1] == "0.0,q1,0.0,1.0"
    assert "2.0,q1,0.5,0.0" in rows and "2.0,q2,0.5,0.0" in rows
    assert main(["simulate", spec, "WaterTanks", "--until", "5", "--regularize", "0.1",
                 "-o", str(out / "run.svg")]) == 0
    assert (out / "run.svg").read_text().startswith("<?xml")
    capsys.readouterr()
    assert main(["simulate", spec, "WaterTank", "--until", "1"]) == 2
    assert "did you mean 'WaterTanks'?" in capsys.readouterr().err


def test_render_draws_flows_and_invariants_inside_the_modes(
        capsys: pytest.CaptureFixture[str]) -> None:
    spec = str(DATA.parent.parent / "specs" / "water_tanks.fsm")
    assert main(["render", spec, "WaterTanks"]) == 0
    dot = capsys.readouterr().out
    # Figure 1.12: each mode holds its name, its flows and its invariant
    assert "q1\\lx1' = w - v1\\lx2' = -v2\\lx2 >= r2\\l" in dot
    assert "x2 <= r2\\lx2 := x2\\l" in dot
    assert 'label="x1 := 0, x2 := 1"' in dot


def test_composing_a_hybrid_automaton_is_refused(tmp_path: object,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    f = Path(str(tmp_path)) / "plant.fsm"
    f.write_text("hybrid H {\n cont x : real = 0\n initial a\n mode a {\n  flow x' = 1\n }\n}\n"
                 "machine M {\n initial s\n s -> s\n}\nsystem S {\n compose M, H\n}\n")
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "13:13: error: 'H' is a hybrid automaton: composing it with machines is not " \
           "supported yet" in err


def test_bounded_verification_of_linear_flows_is_an_error_at_the_line(
        tmp_path: object, capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    f = Path(str(tmp_path)) / "lin.fsm"
    f.write_text("hybrid L {\n cont x : real = 1\n initial a\n mode a {\n  flow x' = -x\n }\n"
                 " check always x >= 0\n}\n")
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "7:2: error: bounded verification of L needs constant rates" in err
