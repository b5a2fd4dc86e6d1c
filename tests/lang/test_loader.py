"""Loading files: reading safely, imports relative to the importing file, cycles."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.errors import FsmError, FsmSemanticError, FsmUsageError, read_source
from fsmcheck.lang.loader import load_file

SPEC = "machine Spec {\n output x\n initial s\n s -> s / x\n}\n"


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_imports_are_relative_to_the_importing_file(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path / "lib" / "spec.fsm", SPEC)
    main = write(tmp_path / "models" / "impl.fsm",
                 'import "../lib/spec.fsm"\n\nmachine Impl {\n output x\n initial s\n'
                 ' s -> s / x\n check refines Spec\n}\n')
    monkeypatch.chdir(tmp_path / "lib")  # the working directory does not matter
    spec = load_file(main)
    assert spec.own == ("Impl",)
    assert set(spec.machines) == {"Spec", "Impl"}
    assert [(c.kind, c.arg) for c in spec.checks] == [("refines", "Spec")]


def test_a_diamond_of_imports_and_imports_are_not_transitive(tmp_path: Path) -> None:
    write(tmp_path / "base.fsm", SPEC)
    write(tmp_path / "left.fsm", 'import "base.fsm"\nmachine L {\n initial s\n s -> s\n}\n')
    write(tmp_path / "right.fsm", 'import "base.fsm"\nmachine R {\n initial s\n s -> s\n}\n')
    top = write(tmp_path / "top.fsm", 'import "left.fsm"\nimport "right.fsm"\n')
    # An import makes the machines *defined* in a file visible, not those it imports.
    assert set(load_file(top).machines) == {"L", "R"}
    assert set(load_file(tmp_path / "left.fsm").machines) == {"Spec", "L"}


def test_import_errors(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "a.fsm", 'import "missing.fsm"\nimport "self.fsm"\n')
    write(tmp_path / "self.fsm", 'import "self.fsm"\n')
    with pytest.raises(FsmSemanticError) as info:
        load_file("a.fsm")
    messages = [d.message for d in info.value.diagnostics]
    assert messages[0] == "cannot import 'missing.fsm': no such file"
    assert "import cycle: self.fsm -> self.fsm" in messages


def test_a_machine_defined_twice_across_imports(tmp_path: Path) -> None:
    write(tmp_path / "one.fsm", SPEC)
    write(tmp_path / "two.fsm", SPEC)
    both = write(tmp_path / "both.fsm", 'import "one.fsm"\nimport "two.fsm"\n')
    with pytest.raises(FsmSemanticError, match="machine 'Spec' is defined both in"):
        load_file(both)
    clash = write(tmp_path / "clash.fsm", 'import "one.fsm"\n' + SPEC)
    with pytest.raises(FsmSemanticError, match="machine 'Spec' is also defined in"):
        load_file(clash)


def test_errors_in_an_imported_file_are_shown_with_their_own_position(tmp_path: Path) -> None:
    write(tmp_path / "bad.fsm", "machine B {\n initial s\n s -> t when nope\n}\n")
    top = write(tmp_path / "top.fsm", 'import "bad.fsm"\n')
    with pytest.raises(FsmError) as info:
        load_file(top)
    first, second = info.value.diagnostics
    assert first.message == "imported file 'bad.fsm' has errors"
    assert second.span is not None and second.span.path.endswith("bad.fsm")
    assert (second.span.line, second.span.column) == (3, 14)


def test_read_source(tmp_path: Path) -> None:
    (tmp_path / "bom.fsm").write_bytes(b"\xef\xbb\xbf" + SPEC.encode())
    assert read_source(tmp_path / "bom.fsm").text == SPEC  # the BOM is dropped
    (tmp_path / "nul.fsm").write_bytes(b"machine\x00")
    with pytest.raises(FsmUsageError, match="not a text file"):
        read_source(tmp_path / "nul.fsm")
    with pytest.raises(FsmUsageError, match="is a directory"):
        read_source(tmp_path)
    with pytest.raises(FsmUsageError, match="no such file"):
        read_source(tmp_path / "none.fsm")


def test_unknown_machine_names_the_choices(tmp_path: Path) -> None:
    spec = load_file(write(tmp_path / "s.fsm", SPEC))
    with pytest.raises(FsmUsageError) as info:
        spec.machine("Nope")
    assert info.value.render().endswith("hint: the file defines Spec")
    with pytest.raises(FsmUsageError, match="did you mean 'Spec'"):
        spec.machine("spec")
