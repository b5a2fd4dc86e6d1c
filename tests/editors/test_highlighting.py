"""Editor support: the Pygments lexer and the VS Code TextMate grammar, on every spec."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from pygments.lexers import get_lexer_by_name, get_lexer_for_filename
from pygments.token import Error, Keyword, Name

from fsmcheck.pygments_lexer import FsmLexer

ROOT = Path(__file__).resolve().parents[2]
# The specs and the examples (tests/data/bad holds deliberately broken bytes, not specs).
SPEC_FILES = sorted([*ROOT.glob("specs/**/*.fsm"), *ROOT.glob("examples/**/*.fsm")])
VSCODE = ROOT / "editors" / "vscode"
GRAMMAR = json.loads((VSCODE / "syntaxes" / "fsm.tmLanguage.json").read_text())

# Every word of the grammar (quoted literals of fsm.lark) is a keyword of the language.
GRAMMAR_WORDS = sorted(set(re.findall(r'"([a-z_]+)"',
                                      (ROOT / "fsmcheck" / "lang" / "fsm.lark").read_text())))


def _ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(ROOT)) for p in paths]


# -- Pygments ---------------------------------------------------------------------------

def test_the_lexer_is_registered_for_fsm_files() -> None:
    assert isinstance(get_lexer_for_filename("traffic_light.fsm"), FsmLexer)
    assert isinstance(get_lexer_by_name("fsm"), FsmLexer)


@pytest.mark.parametrize("path", SPEC_FILES, ids=_ids(SPEC_FILES))
def test_pygments_has_no_error_tokens(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    tokens = list(FsmLexer().get_tokens(text))
    assert [v for t, v in tokens if t in Error] == []


@pytest.mark.parametrize("word", GRAMMAR_WORDS)
def test_pygments_knows_every_keyword(word: str) -> None:
    tokens = [(t, v) for t, v in FsmLexer().get_tokens(word) if v.strip()]
    assert tokens[0][1] == word and tokens[0][0] in Keyword, tokens


def test_pygments_tells_names_from_keywords() -> None:
    tokens = [(t, v) for t, v in FsmLexer().get_tokens("red -> green when timeR && isCar")
              if v.strip()]
    assert tokens == [(Name, "red"), (tokens[1][0], "->"), (Name, "green"),
                      (Keyword, "when"), (Name, "timeR"), (tokens[5][0], "&&"),
                      (Name, "isCar")]


def test_pygments_reports_stray_characters() -> None:
    # The check above can fail: a character outside the language is an error token.
    assert any(t in Error for t, _v in FsmLexer().get_tokens("a -> b when a ? b\n"))


# -- TextMate ---------------------------------------------------------------------------

def _patterns() -> list[tuple[re.Pattern[str], dict[str, object]]]:
    out = []
    for inc in GRAMMAR["patterns"]:
        rule = GRAMMAR["repository"][inc["include"].lstrip("#")]
        out.append((re.compile(rule["match"]), rule))
    return out


PATTERNS = _patterns()


def tokenize(line: str) -> list[tuple[str, str]]:
    """The line's tokens as TextMate assigns them to top-level ``match`` rules: at each
    position the rule whose match starts first wins (ties: the earlier rule)."""
    tokens: list[tuple[str, str]] = []
    pos = 0
    while pos < len(line):
        best: tuple[int, int, re.Match[str], dict[str, object]] | None = None
        for order, (rx, rule) in enumerate(PATTERNS):
            m = rx.search(line, pos)
            if m and m.end() > m.start() and (best is None or (m.start(), order) < best[:2]):
                best = (m.start(), order, m, rule)
        if best is None:
            gap = line[pos:]
            assert not gap.strip(), f"no rule matches {gap!r}"
            break
        start, _order, m, rule = best
        gap = line[pos:start]
        if gap.strip():
            tokens.append(("uncovered", gap))
        scope = rule.get("name")
        if scope is None:
            caps = rule["captures"]
            assert isinstance(caps, dict)
            for k, cap in sorted(caps.items(), key=lambda kv: int(kv[0])):
                if m.group(int(k)):
                    tokens.append((cap["name"], m.group(int(k))))
        else:
            tokens.append((str(scope), m.group()))
        pos = m.end()
    return tokens


def test_the_grammar_and_package_are_valid_json_with_python_regexes() -> None:
    package = json.loads((VSCODE / "package.json").read_text())
    grammar = package["contributes"]["grammars"][0]
    assert grammar["scopeName"] == GRAMMAR["scopeName"] == "source.fsm"
    assert (VSCODE / grammar["path"]).is_file()
    assert package["contributes"]["languages"][0]["extensions"] == [".fsm"]
    json.loads((VSCODE / "language-configuration.json").read_text())
    for name, rule in GRAMMAR["repository"].items():
        assert re.compile(rule["match"]).pattern, name  # Python's re accepts every rule


@pytest.mark.parametrize("path", SPEC_FILES, ids=_ids(SPEC_FILES))
def test_textmate_tokenises_every_spec_without_invalid_tokens(path: Path) -> None:
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        bad = [t for t in tokenize(line) if t[0] in ("uncovered", "invalid.illegal.fsm")]
        assert bad == [], f"{path.name}:{n}: {line!r}"


@pytest.mark.parametrize("word", GRAMMAR_WORDS)
def test_textmate_knows_every_keyword(word: str) -> None:
    scope, text = tokenize(word)[0]
    assert text == word and scope.split(".")[0] in ("keyword", "storage", "constant"), scope


def test_textmate_scopes_a_transition() -> None:
    assert tokenize("machine TrafficLight {") == [
        ("storage.type.block.fsm", "machine"), ("entity.name.type.fsm", "TrafficLight"),
        ("punctuation.separator.fsm", "{")]
    assert tokenize("check ltl G (sigY -> X sigR)  # order") == [
        ("keyword.control.fsm", "check"), ("keyword.other.temporal.fsm", "ltl"),
        ("string.unquoted.formula.fsm", "G (sigY -> X sigR)  "),
        ("comment.line.number-sign.fsm", "# order")]
    assert ("invalid.illegal.fsm", "?") in tokenize("a ? b")
