"""Text to syntax tree, with syntax errors the user can act on.

The grammar is ``fsm.lark`` beside this module. lark's exceptions never leave this
module: they become :class:`~fsmcheck.errors.FsmSyntaxError` with a position, a caret
and, for the usual mistakes, a plain-words label from :data:`SYNTAX_CATALOGUE`.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import sys
from pathlib import Path
from typing import Any

from ..errors import (
    MAX_NESTING,
    Diagnostic,
    FsmSyntaxError,
    Source,
    Span,
    did_you_mean,
    first_control,
)
from .ast import (
    CheckAst,
    Decl,
    FileAst,
    HybridAst,
    ImportAst,
    InstanceAst,
    MachineAst,
    Name,
    Node,
    RefinementAst,
    RegionAst,
    SystemAst,
    TransitionAst,
    VarDecl,
)
from .hybrid_parse import build_hybrid
from .lark_import import (
    Lark,
    Token,
    Tree,
    UnexpectedCharacters,
    UnexpectedEOF,
    UnexpectedInput,
    UnexpectedToken,
)


@functools.cache
def _parser() -> Lark:
    grammar = Path(__file__).with_name("fsm.lark").read_text(encoding="utf-8")
    # The LALR tables are kept in the user's cache directory: building them costs more
    # than the rest of a small check's start-up. lark checks the file's hash of the
    # grammar, options and versions before using it, and rebuilds it when they differ.
    return Lark(grammar, parser="lalr", lexer="contextual", propagate_positions=True,
                maybe_placeholders=False, cache=grammar_cache(grammar) or False)


def grammar_cache(grammar: str) -> str | None:
    """Where the compiled grammar is cached: ``$FSMCHECK_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/fsmcheck``, else ``~/.cache/fsmcheck``; a file per grammar (other
    versions of fsmcheck keep theirs). None (no cache) when the directory cannot be
    made, or ``FSMCHECK_CACHE_DIR=none``.

    Not lark's ``cache=True``, which writes to the shared temp directory: the cache is
    a pickle, and a pickle planted there by another user would run their code here.
    """
    chosen = os.environ.get("FSMCHECK_CACHE_DIR")
    if chosen is not None and chosen.strip().lower() in ("", "none"):
        return None
    base = Path(chosen) if chosen else Path(
        os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fsmcheck"
    try:
        base.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError:
        return None
    digest = hashlib.sha256(grammar.encode("utf-8")).hexdigest()[:16]
    return str(base / f"grammar-{digest}-py{sys.version_info[0]}{sys.version_info[1]}.lark")


_FLOW_LABEL = "a flow gives each variable's derivative, written with a prime: x' = RATE"

# Malformed snippets, each mapped to what a person would call the mistake. Every entry
# is tested (tests/lang/test_syntax_errors.py). Order matters: the first label whose
# examples fail in the same parser state wins.
SYNTAX_CATALOGUE: dict[str, list[str]] = {
    "missing '->' between the source and target states": [
        "machine M {\n a b\n}",
        "machine M {\n a b when x\n}",
    ],
    "missing target state after '->'": [
        "machine M {\n a ->\n}",
        "machine M {\n a -> when x\n}",
        "machine M {\n a -> / x\n}",
    ],
    "missing guard after 'when'": [
        "machine M {\n a -> b when\n}",
        "machine M {\n a -> b when / x\n}",
    ],
    "incomplete guard: an operand is missing": [
        "machine M {\n a -> b when x &&\n}",
        "machine M {\n a -> b when x ||\n}",
        "machine M {\n a -> b when !\n}",
        "machine M {\n a -> b when x && / y\n}",
    ],
    "outputs after '/' are separated by commas": [
        "machine M {\n a -> b / x y\n}",
    ],
    "missing machine name after 'machine'": [
        "machine {\n}",
    ],
    "missing '{' after the machine name": [
        "machine M\n a -> b\n}",
        "machine M a -> b\n}",
    ],
    "missing system name after 'system'": [
        "system {\n}",
    ],
    "unknown kind of check; expected deterministic, receptive, never, always, reachable, "
    "refines, simulates, equivalent, ltl or ctl": [
        "machine M {\n check foo\n}",
        "machine M {\n check not foo\n}",
    ],
    "unexpected text at the top level; expected 'machine', 'system' or 'import'": [
        "foo",
        "machine M {\n}\nfoo",
        "input a",
    ],
    "one declaration per line: a new declaration or transition must start on its own line": [
        "machine M {\n input a output b\n}",
        "machine M {\n a -> b b -> a\n}",
        "machine M {\n initial a a -> b\n}",
    ],
    "missing ')' in the guard": [
        "machine M {\n a -> b when (x && y\n}",
    ],
    "expected a name after ','": [
        "machine M {\n input a,\n}",
        "machine M {\n input a, ,b\n}",
    ],
    _FLOW_LABEL: [
        "hybrid H {\n mode a {\n  flow x = 1\n }\n}",
    ],
    "a declaration needs at least one name": [
        "machine M {\n input\n}",
        "machine M {\n initial\n}",
        "machine M {\n states\n}",
    ],
}

def _error_key(err: UnexpectedInput) -> tuple[object, ...]:
    """Where the parser was when it failed: its current LALR state and what it accepted.

    lark's own ``match_examples`` also compares the depth of the parser stack, so an
    example only matches at the same nesting and position in a block; the top state
    alone says what was being parsed, wherever the mistake is.
    """
    state = getattr(err.state, "position", err.state)
    accepts = frozenset(getattr(err, "accepts", None) or getattr(err, "expected", None) or ())
    return (type(err).__name__, state, accepts)


@functools.cache
def _catalogue() -> dict[tuple[object, ...], str]:
    keys: dict[tuple[object, ...], str] = {}
    for label, examples in SYNTAX_CATALOGUE.items():
        for example in examples:
            try:
                _parser().parse(example)
            except UnexpectedInput as err:
                keys.setdefault(_error_key(err), label)
    return keys


def _catalogue_label(err: UnexpectedInput) -> str | None:
    """The catalogue's name for this mistake, if one of its examples fails the same way."""
    try:
        return _catalogue().get(_error_key(err))
    except Exception:  # the catalogue is a nicety; never let it hide the real error
        return None


_TOKEN_NAMES = {
    "NAME": "a name",
    "INT": "a number",
    "STRING": 'a quoted string ("...")',
    "_NL": "end of line",
    "$END": "end of file",
    "LBRACE": "'{'",
    "RBRACE": "'}'",
    "LPAR": "'('",
    "RPAR": "')'",
    "COMMA": "','",
    "SLASH": "'/'",
    "CMP_OP": "a comparison",
    "ADD_OP": "'+' or '-'",
    "MUL_OP": "'*'",
    "_AND": "'&&'",
    "_OR": "'||'",
    "_NOT": "'!'",
    "FORMULA": "a formula",
}


def _token_name(t: str) -> str:
    if t in _TOKEN_NAMES:
        return _TOKEN_NAMES[t]
    pattern = _pattern_of(t)
    return f"'{pattern}'" if pattern else t.lower()


@functools.cache
def _pattern_of(terminal: str) -> str | None:
    for term in _parser().terminals:
        if term.name == terminal and term.pattern.type == "str":
            return str(term.pattern.value)
    return None


def _span_at(source: Source, line: int, column: int, width: int = 1) -> Span:
    return Span(source, line, column, line, column + max(1, width))


def _describe(token: Token) -> str:
    if token.type == "$END":
        return "end of file"
    if token.type == "_NL":
        return "end of line"
    return f"'{token.value}'"


def _unclosed_block(source: Source) -> Diagnostic | None:
    """The innermost ``{`` that no ``}`` closes, for the end-of-file error."""
    stack: list[tuple[int, int, str]] = []
    header = re.compile(r"\b(machine|system|hybrid|mode)\s+([A-Za-z_][A-Za-z0-9_]*)?")
    for lineno, text in enumerate(source.text.split("\n"), start=1):
        code = text.split("#", 1)[0]
        for col, ch in enumerate(code, start=1):
            if ch == "{":
                headers = list(header.finditer(code[: col - 1]))
                m = headers[-1] if headers else None
                what = f"{m.group(1)} '{m.group(2)}'" if m and m.group(2) else "the block"
                stack.append((lineno, col, what))
            elif ch == "}" and stack:
                stack.pop()
    if not stack:
        return None
    line, col, what = stack[-1]
    return Diagnostic(
        f"unterminated block: {what} opened here is never closed",
        _span_at(source, line, col),
        hint="add '}' at the end of the block",
    )


def _syntax_error(source: Source, err: UnexpectedInput) -> FsmSyntaxError:
    if isinstance(err, UnexpectedEOF) or (
        isinstance(err, UnexpectedToken) and err.token.type == "$END"
    ):
        unclosed = _unclosed_block(source)
        if unclosed is not None:
            return FsmSyntaxError(unclosed)
    slip = _keyword_slip(source, err)
    if slip is not None:
        return FsmSyntaxError(slip)
    label = _catalogue_label(err)

    if isinstance(err, UnexpectedToken) and err.token.type == "FORMULA":
        # Outside 'ltl'/'ctl' the catch-all formula terminal only means that no
        # ordinary token starts here: report the word (a keyword out of place) or the
        # character itself.
        line, col = err.token.line or 1, err.token.column or 1
        pos = int(err.token.start_pos or 0)
        word = _WORD.match(source.text, pos)
        if word:
            expected = sorted({_token_name(t) for t in err.accepts or err.expected})
            hint = _WORD_HINTS.get(word.group().lower()) or (
                None if label or not expected else "expected " + _join_or(expected))
            return FsmSyntaxError(Diagnostic(label or f"unexpected '{word.group()}'",
                                             _span_at(source, line, col, len(word.group())),
                                             hint))
        return _bad_character(source, line, col, pos, label)

    if isinstance(err, UnexpectedToken):
        token = err.token
        if token.type == "$END":
            lines = source.text.removesuffix("\n").split("\n")
            line, col = len(lines), len(lines[-1]) + 1
            width = 1
        else:
            line, col = token.line or 1, token.column or 1
            width = len(str(token.value).split("\n", 1)[0]) or 1
        expected = sorted({_token_name(t) for t in err.accepts or err.expected})
        message = label or f"unexpected {_describe(token)}"
        hint = None
        if not label and expected:
            hint = "expected " + _join_or(expected)
        if token.type == "RBRACE" and _brace_depth(source.text, int(token.start_pos or 0)) <= 0:
            message = "unmatched '}': no block is open here"
            hint = "remove it, or look for a '}' too many in the block above"
        if token.type == "NAME" and str(token.value).lower() in _WORD_HINTS:
            hint = _WORD_HINTS[str(token.value).lower()]
        accepted = set(err.accepts or err.expected)
        if "NAME" in accepted and re.fullmatch(r"[A-Za-z_]\w*", str(token.value)):
            hint = f"'{token.value}' is a keyword; it cannot be the name of a signal, state, " \
                   "variable or machine"
        return FsmSyntaxError(Diagnostic(message, _span_at(source, line, col, width), hint))

    if isinstance(err, UnexpectedCharacters):
        return _bad_character(source, err.line, err.column, err.pos_in_stream or 0, label)

    return FsmSyntaxError(Diagnostic(str(err).splitlines()[0], _span_at(source, 1, 1)))


# The words that start a declaration or a block: a misspelled one (`inital red`) reads
# as a state name, and the parser stumbles on the next word.
_LEADING_KEYWORDS = ("machine", "system", "import", "input", "output", "states", "initial",
                     "stutter", "var", "check", "fair", "compose", "hide")

# Words from other languages for a keyword of this one, wherever they are written.
_SYNONYMS = {
    "otherwise": "else", "default": "else", "if": "when", "where": "when",
    "init": "initial", "start": "initial", "inputs": "input", "outputs": "output",
    "state": "states", "signal": "input", "variable": "var", "assert": "check",
}


def _keyword_slip(source: Source, err: UnexpectedInput) -> Diagnostic | None:
    """A misspelled keyword, or another language's word for one, at the error or at the
    start of its line: ``inital red`` (did you mean 'initial'?), ``red -> red
    otherwise`` ('else')."""
    if not isinstance(err, UnexpectedToken) or err.token.type in ("$END", "_NL"):
        return None
    pos = int(err.token.start_pos or 0)
    line, col = err.token.line or 1, err.token.column or 1
    word = _WORD.match(source.text, pos)
    if word is not None:
        meant = _SYNONYMS.get(word.group().lower())
        if meant is None:
            accepted = [k for t in (err.accepts or err.expected)
                        if (k := _pattern_of(t)) and _WORD.fullmatch(k)]
            hint = did_you_mean(word.group(), accepted) if word.group() not in accepted \
                else None
            meant = hint.split("'")[1] if hint else None
        if meant is not None:
            return Diagnostic(f"unknown word '{word.group()}'",
                              _span_at(source, line, col, len(word.group())),
                              f"did you mean '{meant}'?")
    text = source.line_text(line)
    first = re.match(r"[ \t]*([A-Za-z_][A-Za-z0-9_]*)[ \t]+", text)
    if first is None or first.end() != col - 1 or first.group(1) in _LEADING_KEYWORDS:
        return None
    if len(re.findall(rf"\b{first.group(1)}\b", source.text)) > 1:
        return None  # a name used elsewhere too (a state): '->' is what is missing
    hint = did_you_mean(first.group(1), _LEADING_KEYWORDS)
    if hint is None:
        return None
    return Diagnostic(f"unknown keyword '{first.group(1)}'",
                      _span_at(source, line, first.start(1) + 1, len(first.group(1))), hint)


def _bad_character(
    source: Source, line: int, col: int, pos: int, label: str | None
) -> FsmSyntaxError:
    ch = source.text[pos] if pos < len(source.text) else ""
    hint = _CHAR_HINTS.get(ch)
    if ch == "=" and source.text[pos: pos + 2] != "==" and label != _FLOW_LABEL:
        hint = "use '==' to compare, ':=' to assign"
    if source.text[pos: pos + 2] == "=>":
        hint = "a transition is written 'SOURCE -> TARGET'"
    if ch and not ch.isprintable() and ch not in "\t\f":
        # A control character is never what the user meant, whatever the parser was
        # expecting: name the character (the line shows it as U+FFFD).
        message = f"unexpected character U+{ord(ch):04X}"
        hint = "the file contains a control character; is it a text file?"
    elif label:
        message = label
    elif ch:
        message = f"unexpected character {ch!r}"
    else:
        message = "unexpected end of input"
    return FsmSyntaxError(Diagnostic(message, _span_at(source, line, col), hint))


def _join_or(items: list[str]) -> str:
    if len(items) > 8:
        items = [*items[:8], "..."]
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

# Words from other languages that people write for the guard operators.
_WORD_HINTS = {
    "and": "use '&&' (or '∧') for and",
    "or": "use '||' (or '∨') for or",
    "not": "use '!' (or '¬') for not",
}


def _brace_depth(text: str, pos: int) -> int:
    """How many blocks are open at ``pos`` (comments ignored)."""
    depth = 0
    for line in text[:pos].split("\n"):
        code = line.split("#", 1)[0]
        depth += code.count("{") - code.count("}")
    return depth


_CHAR_HINTS = {
    "&": "use '&&' (or '∧') for and",
    "|": "use '||' (or '∨') for or",
    "~": "use '!' (or '¬') for not",
    "'": "file names in import are written in double quotes",
    ";": "declarations end at the end of the line; no ';' is needed",
    "{": "a block opens after 'machine NAME' or 'system NAME'",
}


# -- tree to AST ---------------------------------------------------------------------------


def unquote(token: str) -> str:
    """The text of a ``"..."`` token: ``\\"`` is a quote, ``\\\\`` a backslash; any
    other backslash is itself (so a Windows path needs no doubling)."""
    out: list[str] = []
    body = token[1:-1]
    i = 0
    while i < len(body):
        if body[i] == "\\" and body[i + 1: i + 2] in ('"', "\\"):
            i += 1
        out.append(body[i])
        i += 1
    return "".join(out)


def checked_unquote(token: str, source: Source, line: int, column: int) -> str:
    """:func:`unquote`, and a syntax error at the first control character (an escape
    sequence, a bidirectional override...) of a token written at ``line``:``column``."""
    bad = first_control(token)
    if bad is not None:
        span = Span(source, line, column + bad, line, column + bad + 1)
        raise FsmSyntaxError(Diagnostic(
            f"control character U+{ord(token[bad]):04X} in a quoted string", span,
            "names and values are printable text; remove it"))
    return unquote(token)


class _Builder:
    def __init__(self, source: Source):
        self.source = source

    def span(self, item: Tree[Any] | Token) -> Span:
        if isinstance(item, Token):
            line, col = item.line or 1, item.column or 1
            end_line = item.end_line or line
            end_col = item.end_column or col + len(item.value)
            return Span(self.source, line, col, end_line, end_col)
        meta = item.meta
        if getattr(meta, "empty", True):
            return Span(self.source, 1, 1, 1, 2)
        return Span(self.source, meta.line, meta.column, meta.end_line, meta.end_column)

    def text(self, item: Tree[Any]) -> str:
        meta = item.meta
        return self.source.text[meta.start_pos: meta.end_pos]

    def name(self, tok: Any) -> Name:
        return Name(str(tok), self.span(tok))

    def file(self, tree: Any) -> FileAst:
        imports: list[ImportAst] = []
        machines: list[MachineAst] = []
        systems: list[SystemAst] = []
        hybrids: list[HybridAst] = []
        order: list[str] = []
        for item in tree.children:
            if not isinstance(item, Tree):
                continue
            if item.data == "import_decl":
                tok = item.children[0]
                assert isinstance(tok, Token)
                imports.append(ImportAst(self.quoted(tok), self.span(tok)))
            elif item.data == "machine":
                m = self.machine(item)
                machines.append(m)
                order.append(m.name.text)
            elif item.data == "system":
                s = self.system(item)
                systems.append(s)
                order.append(s.name.text)
            elif item.data == "hybrid":
                h = build_hybrid(self, item)
                hybrids.append(h)
                order.append(h.name.text)
        return FileAst(self.source, tuple(imports), tuple(machines), tuple(systems),
                       tuple(order), tuple(hybrids))

    def machine(self, tree: Any) -> MachineAst:
        name_tok, *members = tree.children
        decls: list[Decl] = []
        variables: list[VarDecl] = []
        transitions: list[TransitionAst] = []
        checks: list[CheckAst] = []
        fairness: list[Node] = []
        refinements: list[RefinementAst] = []
        for m in members:
            if not isinstance(m, Tree):
                continue
            kind = m.data
            if kind == "refinement":
                refinements.append(self.refinement(m))
            elif kind in ("input_decl", "output_decl"):
                sigs = [c for c in m.children if isinstance(c, Tree)]
                names = tuple(self.name(c.children[0]) for c in sigs)
                values = tuple(tuple(self.value(v) for v in c.children[1:]) or None
                               for c in sigs)
                decls.append(Decl(str(kind).removesuffix("_decl"), names, self.span(m),
                                  values))
            elif kind in ("states_decl", "initial_decl"):
                names = tuple(self.name(t) for t in m.children if isinstance(t, Token))
                decls.append(Decl(str(kind).removesuffix("_decl"), names, self.span(m)))
            elif kind == "stutter_decl":
                decls.append(Decl("stutter", (), self.span(m)))
            elif kind == "fair_decl":
                fairness.append(self.expr(m.children[0]))
            elif kind == "var_decl":
                variables.append(self.var_decl(m))
            elif kind == "transition":
                transitions.append(self.transition(m))
            elif kind == "check":
                checks.append(self.check(m))
        return MachineAst(self.name(name_tok), tuple(decls), tuple(variables),
                          tuple(transitions), tuple(checks), self.span(tree), tuple(fairness),
                          tuple(refinements))

    def refinement(self, tree: Any) -> RefinementAst:
        """``STATE { ... }`` (docs/statecharts.md)."""
        name_tok, *members = tree.children
        return RefinementAst(self.name(name_tok), self.region_body(None, members, tree),
                             self.span(tree))

    def region(self, tree: Any) -> RegionAst:
        name_tok, *members = tree.children
        return self.region_body(self.name(name_tok), members, tree)

    def region_body(self, name: Name | None, members: list[Any], tree: Any) -> RegionAst:
        decls: list[Decl] = []
        variables: list[VarDecl] = []
        transitions: list[TransitionAst] = []
        refinements: list[RefinementAst] = []
        regions: list[RegionAst] = []
        for m in members:
            if not isinstance(m, Tree):
                continue
            kind = m.data
            if kind in ("states_decl", "initial_decl", "final_decl"):
                names = tuple(self.name(t) for t in m.children if isinstance(t, Token))
                decls.append(Decl(str(kind).removesuffix("_decl"), names, self.span(m)))
            elif kind == "var_decl":
                variables.append(self.var_decl(m))
            elif kind == "transition":
                transitions.append(self.transition(m))
            elif kind == "refinement":
                refinements.append(self.refinement(m))
            elif kind == "region":
                regions.append(self.region(m))
        return RegionAst(name, tuple(decls), tuple(variables), tuple(transitions),
                         tuple(refinements), tuple(regions), self.span(tree))

    def value(self, tree: Any) -> Name:
        """A value of an enumerated signal: a name, a number or a quoted string."""
        tok = tree.children[0]
        text = self.quoted(tok) if tok.type == "STRING" else str(tok)
        return Name(text, self.span(tok))

    def quoted(self, tok: Token) -> str:
        """The text of a ``"..."`` token, which may hold no control character."""
        return checked_unquote(str(tok), self.source, tok.line or 1, tok.column or 1)

    def var_decl(self, tree: Any) -> VarDecl:
        name_tok, vtype, vinit = tree.children
        if vtype.data == "bool_type":
            is_bool, low, high = True, 0, 1
        else:
            rng = vtype.children[0]
            low, high = self.signed(rng.children[0]), self.signed(rng.children[1])
            is_bool = False
        init: int | bool
        if vinit.data == "init_true":
            init = True
        elif vinit.data == "init_false":
            init = False
        else:
            init = self.signed(vinit.children[0])
        return VarDecl(self.name(name_tok), is_bool, low, high, init, self.span(vinit),
                       self.span(tree))

    def signed(self, tree: Any) -> int:
        value = int(tree.children[0])
        return -value if tree.data == "negative_int" else value

    def transition(self, tree: Any) -> TransitionAst:
        src, dst, *parts = tree.children
        guard: Node | None = None
        is_else = False
        else_span: Span | None = None
        outputs: tuple[Name, ...] = ()
        output_values: tuple[Name | None, ...] = ()
        assignments: list[tuple[Name, Node]] = []
        marks: dict[str, Span] = {}
        for p in parts:
            if p.data == "transition_mark":
                tok = p.children[0]
                marks.setdefault(str(tok.type).lower(), self.span(tok))
            elif p.data == "when":
                guard = self.expr(p.children[0])
            elif p.data == "otherwise":
                is_else = True
                else_span = self.span(p)
            elif p.data == "output_part":
                outputs = tuple(self.name(e.children[0]) for e in p.children)
                output_values = tuple(self.value(e.children[1]) if len(e.children) > 1
                                      else None for e in p.children)
            elif p.data == "do_part":
                for a in p.children:
                    assignments.append((self.name(a.children[0]), self.expr(a.children[1])))
        return TransitionAst(self.name(src), self.name(dst), guard, is_else, outputs,
                             tuple(assignments), self.span(tree), else_span, output_values,
                             marks.get("history"), marks.get("preemptive"))

    def check(self, tree: Any) -> CheckAst:
        children = list(tree.children)
        negated = False
        if isinstance(children[0], Token) and children[0].type == "NOT":
            negated = True
            children = children[1:]
        body = children[0]
        kind = str(body.data).removeprefix("check_")
        arg: Node | Name | str | None = None
        arg_span: Span | None = None
        if body.children:
            a = body.children[0]
            if kind in ("never", "always", "reachable"):
                arg = self.expr(a)
                arg_span = arg.span
            elif kind in ("ltl", "ctl"):
                raw = str(a)
                arg = raw.strip()
                col = (a.column or 1) + len(raw) - len(raw.lstrip())
                arg_span = Span(self.source, a.line or 1, col, a.line or 1, col + len(arg))
            else:
                arg = self.name(a)
                arg_span = arg.span
        text = self.text(tree).split(None, 1)[1].rstrip() if self.text(tree) else ""
        return CheckAst(kind, negated, arg, arg_span, " ".join(text.split()) if kind not in
                        ("ltl", "ctl") else text, self.span(tree))

    def system(self, tree: Any) -> SystemAst:
        name_tok, *members = tree.children
        compose: list[tuple[bool, tuple[InstanceAst, ...], Span]] = []
        hides: list[Name] = []
        checks: list[CheckAst] = []
        fairness: list[Node] = []
        for m in members:
            if not isinstance(m, Tree):
                continue
            if m.data == "compose_decl":
                is_async = any(isinstance(c, Token) and c.type == "ASYNC" for c in m.children)
                instances = tuple(self.instance(c) for c in m.children if isinstance(c, Tree))
                compose.append((is_async, instances, self.span(m)))
            elif m.data == "hide_decl":
                hides.extend(self.name(t) for t in m.children)
            elif m.data == "fair_decl":
                fairness.append(self.expr(m.children[0]))
            elif m.data == "check":
                checks.append(self.check(m))
        return SystemAst(self.name(name_tok), tuple(compose), tuple(hides), tuple(checks),
                         self.span(tree), tuple(fairness))

    def instance(self, tree: Any) -> InstanceAst:
        toks = [c for c in tree.children if isinstance(c, Token)]
        renames = tuple(
            (self.name(r.children[0]), self.name(r.children[1]))
            for r in tree.children if isinstance(r, Tree)
        )
        alias = self.name(toks[0]) if len(toks) == 2 else None
        return InstanceAst(alias, self.name(toks[-1]), renames, self.span(tree))

    def expr(self, item: Any, depth: int = 1) -> Node:
        """The expression of a lark tree whose operator is nested ``depth`` deep."""
        span = self.span(item)
        if isinstance(item, Token):  # pragma: no cover - atoms are always wrapped
            return Node("name", span, (str(item),))
        kind = item.data
        ch = item.children
        if kind == "qualified":
            return Node("name", span, tuple(str(t) for t in ch))
        if kind == "in_state":  # `in(Region.state)` (docs/statecharts.md)
            path = ch[-1]
            return Node("in", span, tuple(str(t) for t in path.children))
        if kind == "int_lit":
            return Node("int", span, int(ch[0]))
        if kind == "str_lit":
            return Node("str", span, self.quoted(ch[0]))
        if kind == "true_":
            return Node("bool", span, True)
        if kind == "false_":
            return Node("bool", span, False)
        self.nested(depth, span)
        if kind == "not_":
            return Node("not", span, None, (self.expr(ch[-1], depth + 1),))
        if kind == "neg":
            return Node("neg", span, None, (self.expr(ch[-1], depth + 1),))
        if kind in ("or_expr", "and_expr"):
            args = tuple(self.expr(c, depth + 1) for c in ch if isinstance(c, Tree))
            return Node("or" if kind == "or_expr" else "and", span, None, args)
        if kind == "cmp_expr":
            left, op, right = ch
            return Node("cmp", span, str(op), (self.expr(left, depth + 1),
                                               self.expr(right, depth + 1)))
        if kind in ("sum", "product"):
            # a + b + c is (a + b) + c: the first operator is the deepest
            ops = len(ch) // 2
            self.nested(depth + ops - 1, self.span(ch[1]))
            node = self.expr(ch[0], depth + ops)
            for i in range(1, len(ch), 2):
                right = self.expr(ch[i + 1], depth + ops - i // 2)
                whole = Span(self.source, node.span.line, node.span.column,
                             right.span.end_line, right.span.end_column)
                node = Node("arith", whole, str(ch[i]), (node, right))
            return node
        raise AssertionError(f"unexpected tree {kind}")  # pragma: no cover

    def nested(self, depth: int, span: Span) -> None:
        if depth > MAX_NESTING:
            raise FsmSyntaxError(Diagnostic(
                f"nested too deeply (limit {MAX_NESTING})",
                Span(self.source, span.line, span.column, span.line, span.column + 1)))


MAX_SYNTAX_ERRORS = 20


def parse_text(text: str, path: str = "<string>") -> FileAst:
    """Parse ``.fsm`` text into a syntax tree.

    After a syntax error the parser looks for more: the offending line is blanked out
    (line numbers stay put) and the text parsed again, so one run reports the mistakes
    of several lines. It stops at a line that opens or closes a block, where going on
    would only report consequences of the first mistake.

    Raises
    ------
    FsmSyntaxError
        With every syntax error found (the first one first).

    Examples
    --------
    >>> ast = parse_text("machine M {\\n initial a\\n a -> a\\n}")
    >>> ast.machines[0].name.text
    'M'
    """
    source = Source(path, text)  # CR and CRLF line ends become LF: lark counts LF only
    try:
        tree = _parser().parse(source.text)
    except UnexpectedInput as err:
        found = _collect_syntax_errors(source, err)
        raise PartialSyntaxError(found.diagnostics, *_rest_of(source, found)) from None
    return _Builder(source).file(tree)


class PartialSyntaxError(FsmSyntaxError):
    """Syntax errors, and the syntax tree of the blocks without any (``partial``: None
    when no block is whole), whose semantic errors the loader reports too; ``dropped``
    names the blocks left out (errors about them elsewhere are consequences)."""

    def __init__(self, diagnostics: tuple[Diagnostic, ...], partial: FileAst | None,
                 dropped: tuple[str, ...]):
        super().__init__(diagnostics)
        self.partial = partial
        self.dropped = dropped


_BLOCK_HEAD = re.compile(r"[ \t]*[A-Za-z_]+[ \t]+([A-Za-z_][A-Za-z0-9_]*)")


def _rest_of(source: Source, err: FsmSyntaxError) -> tuple[FileAst | None, tuple[str, ...]]:
    """The file's syntax tree with every top-level block that holds a syntax error
    blanked out (lines and offsets kept), and the names of those blocks; (None, ()) when the
    braces do not pair up or the rest does not parse either."""
    lines = source.text.split("\n")
    blocks: list[tuple[int, int]] = []  # first and last line (0-based) of each block
    depth, start = 0, 0
    for i, line in enumerate(lines):
        code = re.sub(r'"(?:[^"\\\n]|\\.)*"', "", line.split("#", 1)[0])
        for ch in code:
            if ch == "{":
                depth += 1
                if depth == 1:
                    start = i
            elif ch == "}":
                depth -= 1
                if depth == 0:
                    blocks.append((start, i))
                elif depth < 0:
                    return None, ()
    bad = {d.span.line - 1 for d in err.diagnostics if d.span is not None}
    if depth != 0 or len(bad) < len(err.diagnostics):
        return None, ()
    dropped: list[str] = []
    for first, last in blocks:
        if any(first <= b <= last for b in bad):
            head = _BLOCK_HEAD.match(lines[first])
            dropped.append(head.group(1) if head else "")
            # spaces, not empty lines: the rest keeps every offset, so the builder
            # reads each node's text from the original source at the same place
            lines[first: last + 1] = [" " * len(ln) for ln in lines[first: last + 1]]
            bad -= set(range(first, last + 1))
    if bad:  # an error outside every block
        return None, ()
    rest = Source(source.path, "\n".join(lines))
    try:
        tree = _parser().parse(rest.text)
    except UnexpectedInput:
        return None, ()
    ast = _Builder(source).file(tree)
    return (ast if ast.machines or ast.systems else None), tuple(dropped)


def _collect_syntax_errors(source: Source, first: UnexpectedInput) -> FsmSyntaxError:
    found = list(_syntax_error(source, first).diagnostics)
    lines = source.text.split("\n")
    while len(found) < MAX_SYNTAX_ERRORS:
        span = found[-1].span
        if span is None or not 1 <= span.line <= len(lines):
            break
        bad = lines[span.line - 1].split("#", 1)[0]
        if "{" in bad or "}" in bad or "unterminated" in found[-1].message:
            break
        lines[span.line - 1] = ""
        try:
            _parser().parse("\n".join(lines))
            break
        except UnexpectedInput as err:
            more = _syntax_error(Source(source.path, "\n".join(lines)), err).diagnostics
            nxt = more[0]
            if nxt.span is None or nxt.span.line <= span.line:
                break
            # Quote the line as the user wrote it, not the blanked-out copy.
            found.append(Diagnostic(nxt.message, Span(source, nxt.span.line, nxt.span.column,
                                                      nxt.span.end_line, nxt.span.end_column),
                                    nxt.hint))
    return FsmSyntaxError(found)
