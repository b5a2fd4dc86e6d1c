"""Control characters: refused in names and values with a position, and written as
``\\uXXXX`` in every output when they come anyway (issue 14 items 6 and 7)."""

from __future__ import annotations

import io
import json
import re
import xml.dom.minidom
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from fsmcheck.analyses.simulate import run
from fsmcheck.cli.main import main
from fsmcheck.errors import FsmError, FsmUsageError
from fsmcheck.explorer import explorer_html
from fsmcheck.export.mermaid import to_mermaid
from fsmcheck.importers.dot import parse_dot
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model import expr as E
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine
from fsmcheck.render.diagram import find_renderer, machine_dot, render_dot
from fsmcheck.render.wave import to_svg, wave_of_trace

ESC = "\x1b[31mRED\x1b[0m"
# Every character fsmcheck treats as a control: never raw in an output.
CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028-\u202e\u2066-\u2069]")


def strings(value: object) -> list[str]:
    """Every string inside a JSON value."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, dict):
        return [s for k, v in value.items() for s in (k, *strings(v))]
    if isinstance(value, list):
        return [s for v in value for s in strings(v)]
    return []


def cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


# -- refused where they are written ----------------------------------------------------------

@pytest.mark.parametrize("line", [
    ' input x : {a, "b\x1b[31m"}', ' output y : {"\x01"}', ' s -> s when x == "\u202eevil"',
    ' s -> s / y = "q\x07"', ' check ltl G (x == "a\tb")'], ids=repr)
def test_a_control_character_in_a_quoted_string_is_a_positioned_error(line: str) -> None:
    column = 1 + next(k for k, c in enumerate(line) if CONTROL.match(c) or c == "\t")
    text = f"machine M {{\n input x : {{a}}\n initial s\n{line}\n}}\n"
    if line.startswith(" input"):
        text = f"machine M {{\n{line}\n initial s\n}}\n"
    with pytest.raises(FsmError) as info:
        load_text(text, "m.fsm")
    d = info.value.diagnostics[0]
    assert d.span is not None
    where = 2 if line.startswith(" input") else 4
    assert (d.span.line, d.span.column) == (where, column)
    assert re.fullmatch(r"control character U\+[0-9A-F]{4} in a quoted string", d.message)
    assert not CONTROL.search(d.render())  # the quoted line shows U+FFFD for it


def test_the_cli_exits_2_and_writes_no_control_character(tmp_path: Path) -> None:
    spec = tmp_path / "esc.fsm"
    spec.write_text(f'machine M {{\n output y : {{"{ESC}"}}\n initial s\n'
                    f' s -> s / y = "{ESC}"\n}}\n')
    for fmt in ("text", "json", "junit", "sarif", "github"):
        code, out, err = cli("check", "--format", fmt, str(spec))
        assert code == 2
        assert not CONTROL.search(out + err), fmt


def test_an_import_path_with_a_control_character_is_refused() -> None:
    with pytest.raises(FsmError, match="control character U\\+001B"):
        load_text(f'import "lib{ESC}.fsm"\n')


# -- written visibly when they come anyway (an API-built machine, a file name) ----------------

def machine_with_controls() -> Machine:
    return Machine.build("M", inputs=[f"x=a{ESC}", "x=b"], outputs=["y=\x01\u202e", "y=q"],
                         states=[f"s{ESC}", "t"], initial=[f"s{ESC}"],
                         transitions=[(f"s{ESC}", "t", E.Signal(f"x=a{ESC}"), ["y=\x01\u202e"]),
                                      ("t", f"s{ESC}", None, ["y=q"])])


def test_a_file_name_with_an_escape_sequence_is_shown_escaped(tmp_path: Path) -> None:
    bad = tmp_path / f"a{ESC}.fsm"
    bad.write_text("machine M {\n initial s\n s -> s\n check never s\n}\n")
    for fmt in ("text", "json", "junit", "sarif", "github"):
        code, out, err = cli("check", "--format", fmt, str(tmp_path))
        assert code == 1, (fmt, err)
        assert not CONTROL.search(out + err), fmt
        if fmt == "junit":
            xml.dom.minidom.parseString(out)  # well-formed
            assert "a\\u001b[31mRED\\u001b[0m.fsm" in out
        if fmt in ("json", "sarif"):  # the escape reads back: the name exactly
            assert any(str(bad) in v for v in strings(json.loads(out)))


def test_render_and_wave_svg_are_well_formed_xml() -> None:
    m = machine_with_controls()
    if find_renderer() is not None:
        svg = render_dot(machine_dot(m), "svg").decode()
        xml.dom.minidom.parseString(svg)
        assert not CONTROL.search(svg) and "\\u001b[31mRED" in svg
    trace = run(m, [frozenset({f"x=a{ESC}"}), frozenset()])
    wave = to_svg(wave_of_trace(m, trace))
    xml.dom.minidom.parseString(wave)
    assert not CONTROL.search(wave)


def test_the_explorer_page_escapes_them_and_its_data_keeps_them() -> None:
    page = explorer_html(machine_with_controls())
    assert not CONTROL.search(page)
    data = json.loads(re.search(r'<script type="application/json"[^>]*>(.*?)</script>', page,
                                re.S).group(1))  # type: ignore[union-attr]
    assert f"s{ESC}" in strings(data) and "y=\x01\u202e" in strings(data)


# -- Mermaid and .fsm text (item 7) -------------------------------------------------------------

def decode_mermaid(text: str) -> str:
    """Mermaid's reading of entity codes (#59; is ';'), written here independently."""
    return re.sub(r"#(\d+);", lambda m: chr(int(m.group(1))), text)


def test_mermaid_labels_are_one_line_each_and_read_back_as_written() -> None:
    m = Machine.build("T", inputs=["x=a;b", "x=<script>alert(1)</script>", "x=line\nbreak"],
                      outputs=["y=#1", "y=&amp;"], states=["s", 'q"uote'], initial=["s"],
                      transitions=[("s", 's', E.Signal("x=a;b"), ["y=#1"]),
                                   ("s", 'q"uote', E.Signal("x=<script>alert(1)</script>"),
                                    ["y=&amp;"]),
                                   ('q"uote', "s", E.Signal("x=line\nbreak"), [])])
    text = to_mermaid(m)
    lines = text.splitlines()
    edges = [ln.strip() for ln in lines if "-->" in ln and "[*]" not in ln]
    assert len(edges) == 3  # the line break did not start a line
    shown = "".join(re.sub(r"#\d+;", "", ln.split(" : ", 1)[1]) for ln in edges)
    assert not re.search("[;#<>&]", shown)
    labels = [decode_mermaid(ln.split(" : ", 1)[1]) for ln in edges]
    assert labels == [t.label for t in m.transitions]
    [desc] = [ln for ln in lines if ln.strip().startswith("state ")]
    assert decode_mermaid(desc.split('"')[1]) == 'q"uote'


def test_a_dot_label_with_a_line_break_is_refused_at_import(tmp_path: Path) -> None:
    dot = tmp_path / "nl.dot"
    dot.write_text('digraph g {\n __start0 [label="" shape=none]\n __start0 -> s0\n'
                   ' s0 -> s0 [label="a\\nb / x"]\n}\n')
    out = tmp_path / "nl.fsm"
    code, _, err = cli("import", "dot", str(dot), "-o", str(out))
    assert code == 2 and not out.exists()
    assert err.startswith(f"{dot}:4:18: error: the edge's label holds a line break\n")
    dot.write_text(dot.read_text().replace("\\n", "\x01"))
    code, _, err = cli("import", "dot", str(dot), "-o", str(out))
    assert code == 2 and "the edge's label holds the control character U+0001" in err


def test_import_dot_writes_fsm_text_that_reads_back_to_the_same_machine(tmp_path: Path) -> None:
    labels = ["a;b / x#1", 'q\\"uote / \\\\back', "<script> / é ü", "a b / c d"]
    edges = "".join(f' s0 -> s1 [label="{lab}"]\n' for lab in labels)
    dot = tmp_path / "tricky.dot"
    dot.write_text('digraph g {\n __start0 [label="" shape=none]\n __start0 -> s0\n'
                   + edges + "}\n")
    out = tmp_path / "tricky.fsm"
    assert cli("import", "dot", str(dot), "-o", str(out))[0] == 0
    original = parse_dot(dot.read_text(), str(dot))
    again = load_file(out).machine("tricky")
    assert without_lines(again) == without_lines(original)
    assert sorted(again.inputs) == sorted(["i=a;b", 'i=q"uote', "i=<script>", "i=a b"])


def test_fsm_text_refuses_a_value_it_cannot_write() -> None:
    m = Machine.build("T", inputs=["x=line\nbreak"], outputs=[], initial=["s"],
                      transitions=[("s", "s", E.Signal("x=line\nbreak"), [])])
    with pytest.raises(FsmUsageError, match="a value of 'x' holds a line break"):
        to_fsm_text(m)
    ok = Machine.build("T", inputs=['x=a"b\\c', "x=#;", "x=ünï"], outputs=[], initial=["s"],
                       transitions=[("s", "s", E.Signal('x=a"b\\c'), [])])
    assert without_lines(load_text(to_fsm_text(ok)).machine("T")) == without_lines(ok)
