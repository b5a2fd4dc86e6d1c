"""The README's tour shows real output: every console session in it is re-run here
(see ``tests/readme_tour.py``; ``python docs/update_readme.py`` refreshes the outputs)."""

from __future__ import annotations

import pytest

from tests.readme_tour import ROOT, compare, run_session, sessions

README = (ROOT / "README.md").read_text("utf-8")
SESSIONS = sessions(README)


def test_readme_has_a_tour_of_every_command() -> None:
    from fsmcheck.cli.main import build_parser

    shown = {c.text.split()[1] for s in SESSIONS for c in s.commands
             if c.text.startswith("fsmcheck ")}
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    missing = set(sub.choices) - shown  # type: ignore[arg-type]
    assert not missing, f"commands with no example in the README: {sorted(missing)}"


@pytest.mark.parametrize("session", SESSIONS, ids=[s.title for s in SESSIONS])
def test_readme_output_is_current(session) -> None:  # type: ignore[no-untyped-def]
    actual = run_session(session)
    for command, out in zip(session.commands, actual, strict=True):
        assert "Traceback" not in "\n".join(out)
        assert compare(command.expected, out), (
            f"$ {command.text}\nexpected:\n" + "\n".join(command.expected) +
            "\nactual:\n" + "\n".join(out) + "\n(run: python docs/update_readme.py)")


def test_readme_shows_the_traffic_light_as_it_is() -> None:
    assert (ROOT / "specs" / "traffic_light.fsm").read_text("utf-8") in README
