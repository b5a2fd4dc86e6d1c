"""Imports read only inside the allowed trees, and an imported file that does not parse
is never quoted (issue 14 item 3)."""

from __future__ import annotations

import io
import json
import os
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

from fsmcheck.cli.main import main
from fsmcheck.errors import FsmError
from fsmcheck.lang.loader import load_file, use_import_roots

LIB = "machine Lib {\n output x\n initial s\n s -> s / x\n}\n"
USER = "machine User {\n output x\n initial s\n s -> s / x\n check refines Lib\n}\n"
# A stand-in for a host file: what must never reach a diagnostic or a report.
SECRET = "root:x:0:0:root:/root:/bin/bash\nSECRET_TOKEN=abc123\n"


def cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def tree(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """``project/specs/user.fsm`` beside ``project/lib/lib.fsm``, a ``host/`` outside the
    project with a secret, and the current directory inside ``project/specs``."""
    (tmp_path / "project" / "specs").mkdir(parents=True)
    (tmp_path / "project" / "lib").mkdir()
    (tmp_path / "project" / "lib" / "lib.fsm").write_text(LIB)
    (tmp_path / "host").mkdir()
    (tmp_path / "host" / "passwd").write_text(SECRET)
    (tmp_path / "host" / "lib.fsm").write_text(LIB)
    monkeypatch.chdir(tmp_path / "project" / "specs")
    return tmp_path


def write_user(tree: Path, *imports: str) -> Path:
    spec = tree / "project" / "specs" / "user.fsm"
    spec.write_text("".join(f'import "{i}"\n' for i in imports) + USER)
    return spec


@pytest.mark.parametrize("target", ["../../host/lib.fsm", "{tree}/host/lib.fsm",
                                    "../../host/missing.fsm"])
def test_an_import_outside_the_trees_is_refused_without_reading(tree: Path,
                                                                target: str) -> None:
    target = target.format(tree=tree)
    write_user(tree, target)
    code, _, err = cli("check", "user.fsm")
    assert code == 2
    # the same message whether the file exists or not: nothing was read
    assert err.startswith(f"user.fsm:1:8: error: cannot import '{target}': it is outside "
                          "the directories imports may read\n")
    assert "--allow-import DIR" in err


def test_a_symbolic_link_out_of_the_tree_is_refused(tree: Path) -> None:
    os.symlink(tree / "host" / "lib.fsm", tree / "project" / "specs" / "link.fsm")
    write_user(tree, "link.fsm")
    code, _, err = cli("check", "user.fsm")
    assert code == 2 and "cannot import 'link.fsm': it is outside" in err


def test_allow_import_and_the_command_line_paths_widen_the_trees(tree: Path) -> None:
    write_user(tree, "../lib/lib.fsm")
    # ../lib is outside specs/ (the file's directory and the current directory) ...
    assert cli("check", "user.fsm")[0] == 2
    # ... inside the project given on the command line, or allowed explicitly
    assert cli("check", "user.fsm", "--allow-import", "../lib")[0] == 0
    assert cli("check", "user.fsm", "--allow-import", "../lib/lib.fsm")[0] == 0
    assert cli("check", "..")[0] == 0
    write_user(tree, "../../host/lib.fsm")
    assert cli("check", "user.fsm", "--allow-import", str(tree / "host"))[0] == 0
    assert cli("refines", "user.fsm", "User", "Lib", "--allow-import", "../../host")[0] == 0
    assert cli("info", "user.fsm", "Lib", "--allow-import", "../../host")[0] == 0


def test_the_api_confines_imports_too(tree: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = write_user(tree, "../../host/lib.fsm")
    monkeypatch.chdir(tree)  # the current directory is a root: chdir away from host
    monkeypatch.chdir(tree / "project")
    with pytest.raises(FsmError, match="outside the directories imports may read"):
        load_file(spec)
    with use_import_roots([tree / "host"]):
        assert "Lib" in load_file(spec).machines


@pytest.mark.parametrize("fmt", ["text", "json", "sarif", "junit", "github"])
def test_an_imported_file_that_does_not_parse_is_never_quoted(tree: Path, fmt: str) -> None:
    write_user(tree, "../../host/passwd", "../../host/passwd.kiss2", "../../host/passwd.dot")
    for suffix in (".kiss2", ".dot"):
        (tree / "host" / f"passwd{suffix}").write_text(SECRET)
    code, out, err = cli("check", "--format", fmt, "user.fsm", "--allow-import", "../../host")
    assert code == 2
    for word in ("root", "bash", "SECRET", "abc123"):
        assert word not in out and word not in err, (fmt, word)
    if fmt == "text":
        assert "../../host/passwd:1:1: error: not valid .fsm text here (an imported file " \
               "that does not parse is not quoted)\nhint: check ../../host/passwd on its own " \
               "to see the error" in err
        assert "passwd.kiss2:1:1: error: not valid KISS2 text here" in err
        assert "passwd.dot:1:17: error: not valid DOT text here" in err


def test_a_proc_file_imported_is_not_quoted(tree: Path) -> None:
    if not Path("/proc/self/status").exists():
        pytest.skip("no /proc")
    write_user(tree, "/proc/self/status")
    code, out, _ = cli("check", "--format", "sarif", "user.fsm", "--allow-import", "/proc")
    assert code == 2
    status = Path("/proc/self/status").read_text().splitlines()
    report = json.dumps(json.loads(out))
    assert not any(line.split(":")[0] in report for line in status if ":" in line)
    assert "/proc/self/status:1:" in report


def test_an_imported_spec_with_semantic_errors_is_still_quoted(tree: Path) -> None:
    # it parsed as .fsm text: its lines are a spec, quoting them helps
    (tree / "project" / "specs" / "bad.fsm").write_text(
        "machine B {\n initial s\n s -> s when nope\n}\n")
    write_user(tree, "bad.fsm")
    code, _, err = cli("check", "user.fsm")
    assert code == 2
    assert "bad.fsm:3:14: error: undeclared signal 'nope' in B\n     s -> s when nope\n" in err


def test_a_link_out_of_a_directory_is_not_read(tree: Path) -> None:
    os.symlink(tree / "host" / "passwd", tree / "project" / "specs" / "evil.fsm")
    code, out, err = cli("check", ".")
    assert code == 2
    assert "evil.fsm: error: a link to a file outside the directories given; not read" in err
    assert "root" not in err and "root" not in out
    assert cli("check", "evil.fsm")[0] == 2  # named on the command line: read, as asked
