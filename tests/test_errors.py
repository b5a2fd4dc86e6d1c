"""The hint "did you mean": right on short names, and cheap on huge ones (issue 14 item 2)."""

from __future__ import annotations

import difflib
import random
import string
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsmcheck import errors
from fsmcheck.cli.main import main
from fsmcheck.errors import did_you_mean


def osa_distance(a: str, b: str) -> int:
    """The textbook optimal-string-alignment table, every cell computed."""
    d = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i in range(len(a) + 1):
        d[i][0] = i
    for j in range(len(b) + 1):
        d[0][j] = j
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1,
                          d[i - 1][j - 1] + (a[i - 1] != b[j - 1]))
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[-1][-1]


@given(st.text("abc", max_size=8), st.text("abc", max_size=8), st.integers(0, 3))
def test_the_banded_distance_is_the_full_one_up_to_the_bound(a: str, b: str,
                                                              bound: int) -> None:
    assert errors._edit_distance(a, b, bound) == min(osa_distance(a, b), bound + 1)


def long_name(n: int, seed: int) -> str:
    rng = random.Random(seed)
    return "".join(rng.choice(string.ascii_letters) for _ in range(n))


def test_a_long_misspelled_name_is_hinted_without_difflib(
        monkeypatch: pytest.MonkeyPatch) -> None:
    declared = long_name(4000, 1)
    typo = declared[:2000] + "Q" + declared[2001:]

    def refuse(*args: object, **kwargs: object) -> list[str]:
        raise AssertionError("difflib's quadratic ratio on a long name")

    monkeypatch.setattr(difflib, "get_close_matches", refuse)
    assert did_you_mean(typo, [declared, "go", "stop"]) == f"did you mean '{declared}'?"
    assert did_you_mean(typo[:-1], [declared]) == f"did you mean '{declared}'?"  # 2 edits
    assert did_you_mean(typo[:-2], [declared]) is None  # 3 edits
    huge = "x" * 300_000  # beyond the edit distance's budget: only a slip of case
    assert did_you_mean(huge + "y", [huge]) is None
    assert did_you_mean(huge.upper(), [huge]) == f"did you mean '{huge}'?"


def test_the_reproducing_spec_reports_its_hint(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    declared = long_name(4000, 2)
    typo = declared[:2000] + "Q" + declared[2001:]
    spec = tmp_path / "long.fsm"
    spec.write_text(f"machine M {{\n input {declared}\n initial s\n s -> s when {typo}\n}}\n")
    assert main(["check", str(spec)]) == 2
    err = capsys.readouterr().err
    assert f"{spec}:4:14: error: undeclared signal '{typo}' in M" in err
    assert f"hint: did you mean '{declared}'?" in err
