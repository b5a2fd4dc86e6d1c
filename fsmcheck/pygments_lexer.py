"""A Pygments lexer for the ``.fsm`` language (docs' code blocks, ``pygmentize``).

Registered for ``*.fsm`` through the ``pygments.lexers`` entry point, so that
``pygmentize -l fsm`` and Markdown/Sphinx code blocks tagged ``fsm`` use it.

Examples
--------
>>> from pygments.token import Keyword
>>> toks = list(FsmLexer().get_tokens("machine M {\\n  initial a\\n}\\n"))
>>> toks[0]
(Token.Keyword.Declaration, 'machine')
"""

from __future__ import annotations

from typing import ClassVar

from pygments.lexer import RegexLexer, bygroups, words
from pygments.token import (
    Comment,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    String,
    Whitespace,
)

# The language's words (fsmcheck.model.fsm_text.KEYWORDS), grouped by role.
DECLARATIONS = ("machine", "system", "input", "output", "states", "initial", "stutter", "fair",
                "var", "import", "compose", "hide",
                # hybrid automata (docs/hybrid.md): keywords inside a hybrid block only
                "hybrid", "param", "cont", "mode", "flow", "inv", "regularize",
                # hierarchical machines (docs/statecharts.md): inside a refinement only
                "region", "final")
KEYWORDS = ("when", "else", "do", "async", "check", "not",
            "up", "to", "jumps",  # `check always COND up to K jumps` (hybrid automata)
            "history", "preemptive")  # marks of a transition (docs/statecharts.md)
CHECK_KINDS = ("deterministic", "receptive", "never", "always", "reachable", "refines",
               "simulates", "equivalent", "zeno")
TEMPORAL = ("ltl", "ctl")
CONSTANTS = ("true", "false")
TYPES = ("bool", "real")


class FsmLexer(RegexLexer):  # type: ignore[misc]  # pygments ships no type hints
    """Lexer for fsmcheck's ``.fsm`` state-machine specifications."""

    name = "fsm"
    aliases: ClassVar[list[str]] = ["fsm", "fsmcheck"]
    filenames: ClassVar[list[str]] = ["*.fsm"]
    mimetypes: ClassVar[list[str]] = ["text/x-fsmcheck"]
    url = "https://pypi.org/project/fsmcheck/"

    tokens: ClassVar[dict[str, list]] = {  # type: ignore[type-arg]
        "root": [
            (r"[ \t\f]+", Whitespace),
            (r"\r?\n", Whitespace),
            (r"#.*?$", Comment.Single),
            (r'"[^"\n]*"', String.Double),
            # A temporal formula runs to the end of the line (or a comment) as written.
            (r"\b(ltl|ctl)\b([ \t]*)([^\n#]*)", bygroups(Keyword.Reserved, Whitespace,
                                                     String.Other)),
            (words(DECLARATIONS, suffix=r"\b"), Keyword.Declaration),
            (words(CHECK_KINDS, suffix=r"\b"), Keyword.Reserved),
            (words(KEYWORDS, suffix=r"\b"), Keyword),
            (words(CONSTANTS, suffix=r"\b"), Keyword.Constant),
            (words(TYPES, suffix=r"\b"), Keyword.Type),
            (r"[0-9]+\.[0-9]+", Number.Float),
            (r"[0-9]+", Number.Integer),
            (r"[A-Za-z_][A-Za-z0-9_]*", Name),
            (r"->|:=|\.\.|&&|\|\||==|!=|<=|>=|[<>!+\-*/=∧∨¬']", Operator),
            (r"[{}(),.:]", Punctuation),
        ],
    }


__all__ = ["FsmLexer"]
