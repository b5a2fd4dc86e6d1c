"""Write docs/dot-report.md: the Automata Wiki and AALpy DOT models as fsmcheck reads
them (states, transitions, letters, deterministic, receptive), which related models are
equivalent, and distinguishing traces for some that are not.

    python docs/make_dot_report.py           # rewrite the report
    python docs/make_dot_report.py --check   # exit 1 if the committed report is stale

The corpora are ``../shared/corpora/automata-wiki`` and ``../shared/corpora/aalpy-dotmodels``
beside the repository (``--corpora DIR``, the folder holding both).
``tests/importers/test_dot_report.py`` checks that the committed report is current.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from fsmcheck.analyses.determinacy import check_deterministic, check_receptive
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import is_trace, possible_updates
from fsmcheck.importers.dot import DotMachine, common_alphabet, read_dot_machine
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine
from fsmcheck.model.trace import format_symbol
from fsmcheck.results import Witness

ROOT = Path(__file__).resolve().parent.parent
REPORT = ROOT / "docs" / "dot-report.md"
CORPORA = ROOT.parent / "shared" / "corpora"
FAMILIES = ("automata-wiki", "aalpy-dotmodels")

# Related models whose distinguishing traces the report shows.
PAIRS = (
    ("automata-wiki/TCP/TCP_Linux_Client.dot", "automata-wiki/TCP/TCP_FreeBSD_Client.dot"),
    ("automata-wiki/TCP/TCP_Linux_Client.dot", "automata-wiki/TCP/TCP_Windows8_Client.dot"),
    ("automata-wiki/TCP/TCP_Linux_Server.dot", "automata-wiki/TCP/TCP_FreeBSD_Server.dot"),
    ("automata-wiki/SSH/DropBear.dot", "automata-wiki/SSH/OpenSSH.dot"),
    ("automata-wiki/MQTT/emqtt__simple.dot", "automata-wiki/MQTT/ActiveMQ__simple.dot"),
    ("automata-wiki/ToyModels/lee_yannakakis_distinguishable.dot",
     "automata-wiki/ToyModels/lee_yannakakis_non_distinguishable.dot"),
    ("automata-wiki/TLS/GnuTLS_3.3.8_client_regular.dot",
     "automata-wiki/TLS/GnuTLS_3.3.12_client_regular.dot"),
    ("automata-wiki/DTLS/scandium-2.0.0_psk.dot", "automata-wiki/DTLS/scandium_latest_psk.dot"),
)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def edge_nondeterminism(m: Machine) -> list[Witness]:
    """Determinism read off the edges of an imported machine, whose guards are single
    letters: every (state, letter) with several edges, as a witness replayed through
    the simulator, and several initial states."""
    by: dict[tuple[str, str], list[int]] = {}
    for t in m.transitions:
        by.setdefault((t.source, str(t.guard)), []).append(t.line)
    found: list[Witness] = []
    for (state, _g), lines in by.items():
        if len(lines) > 1:
            t = next(t for t in m.transitions if t.source == state and t.line == lines[0])
            assert isinstance(t.guard, E.Signal)
            symbol = frozenset({t.guard.name})
            assert len(possible_updates(m, state, symbol)) >= 2
            found.append(Witness(state, symbol, tuple(lines)))
    if len(m.initial) > 1:
        found.append(Witness(None, frozenset(), initial=m.initial))
    return found


def _deterministic(m: Machine) -> tuple[bool, str]:
    ws = edge_nondeterminism(m)
    r = check_deterministic(m)
    if r.holds != (not ws):
        raise AssertionError(f"{m.name}: check deterministic says {r.holds}, the edges "
                             f"say {not ws}")
    ws = list(r.witnesses)
    if not ws:
        return True, "yes"
    return False, f"no: {_count(len(ws), 'overlap')}; `{ws[0].describe(m.inputs)}`"


def _receptive(m: Machine) -> tuple[bool, str]:
    r = check_receptive(m)
    if r.holds:
        return True, "yes"
    for w in r.witnesses:
        assert w.state is not None and not possible_updates(m, w.state, w.input)
    return False, (f"no: {_count(len(r.witnesses), 'state')} with gaps; "
                   f"`{r.witnesses[0].describe(m.inputs)}`")


def _distinguish(a: Machine, b: Machine) -> tuple[str, str | None]:
    """``("equivalent", None)`` or ``("differ", text)``: the shorter counterexample of
    the two containment checks, on the models' common alphabet."""
    a, b = common_alphabet(a, b)
    best: tuple[int, str] | None = None
    for x, y in ((a, b), (b, a)):
        r = check_containment(x, y)
        if r.holds:
            continue
        assert r.counterexample is not None and is_trace(x, r.counterexample) is None
        steps = r.counterexample.steps
        shown = " ".join(f"{format_symbol(s.input, x.inputs)} / "
                         f"{format_symbol(s.output, x.outputs)}" for s in steps)
        text = (f"{_count(len(steps), 'reaction')}; {x.name} does `{shown}`, {y.name} "
                f"cannot do the last reaction (from its state(s) "
                f"{', '.join(r.states_before)})")
        if best is None or len(steps) < best[0]:
            best = (len(steps), text)
    return ("equivalent", None) if best is None else ("differ", best[1])


def _first_outputs(m: Machine) -> frozenset[tuple[str, frozenset[str]]]:
    """(letter, output) of every first reaction: equal for equivalent machines, so
    machines that differ here need no containment check."""
    return frozenset((str(t.guard), t.outputs) for t in m.transitions
                     if t.source in m.initial)


def _classes(models: Sequence[tuple[str, DotMachine]]) -> list[list[str]]:
    """Equivalence classes of Mealy models with the same input letters (each model is
    compared with one member of each class: equivalence is transitive)."""
    classes: list[list[tuple[str, Machine]]] = []
    for rel, dm in models:
        if dm.kind != "mealy":
            continue
        m = dm.machine
        for cls in classes:
            rep = cls[0][1]
            if (set(rep.inputs) == set(m.inputs) and _first_outputs(rep) == _first_outputs(m)
                    and _distinguish(rep, m)[0] == "equivalent"):
                cls.append((rel, m))
                break
        else:
            classes.append([(rel, m)])
    return [[r for r, _m in c] for c in classes if len(c) > 1]


def render_report(corpora: Path) -> str:
    """The report's Markdown for the ``*.dot`` files under ``corpora``'s two folders."""
    rows: list[str] = []
    models: list[tuple[str, DotMachine]] = []
    n_det = n_rec = 0
    kinds: dict[str, int] = {}
    for family in FAMILIES:
        for path in sorted((corpora / family).rglob("*.dot")):
            rel = f"{family}/{path.relative_to(corpora / family)}"
            dm = read_dot_machine(path)
            m = dm.machine
            models.append((rel, dm))
            kinds[dm.kind] = kinds.get(dm.kind, 0) + 1
            det, det_text = _deterministic(m)
            rec, rec_text = _receptive(m)
            n_det += det
            n_rec += rec
            rows.append(f"| {rel.split('/', 1)[1]} | {m.name} | {dm.kind} | {len(m.states)} | "
                        f"{len(m.transitions)} | {len(m.inputs)} | {len(m.outputs)} | "
                        f"{_cell(det_text)} | {_cell(rec_text)} |")
        if family == FAMILIES[0]:
            rows.append("| **aalpy-dotmodels** | | | | | | | | |")
    by_rel = dict(models)
    pair_rows = []
    for a, b in PAIRS:
        _verdict, text = _distinguish(by_rel[a].machine, by_rel[b].machine)
        pair_rows.append(f"- `{a.split('/', 1)[1]}` vs `{b.split('/', 1)[1]}`: "
                         + ("equivalent" if text is None else _cell(text)))
    families: dict[str, list[tuple[str, DotMachine]]] = {}
    for rel, dm in models:
        families.setdefault(rel.rsplit("/", 1)[0], []).append((rel, dm))
    class_rows = []
    for fam, members in families.items():
        for cls in _classes(members):
            class_rows.append(f"- {fam.split('/', 1)[-1]}: "
                              + " = ".join(f"`{Path(r).stem}`" for r in cls))
    total = len(models)
    kind_text = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))
    head = f"""# The Automata Wiki and AALpy models: what fsmcheck reads

Generated by `python docs/make_dot_report.py` from the {total} Graphviz DOT models in
`../shared/corpora/automata-wiki/` and `../shared/corpora/aalpy-dotmodels/` (see their
READMEs for provenance); do not edit by hand. `tests/importers/test_dot_report.py` fails
when this file is stale.

How the files are read (`fsmcheck/importers/dot.py`; `fsmcheck check FILE.dot`, `fsmcheck
import dot FILE`, or `import "FILE.dot"` in a `.fsm` file): the initial state is the target
of the `__start0 ->` edge. A **Mealy** edge `"in / out"` is the transition `when i == in /
o = out` over the enumerated input `i` and output `o` (the label splits at `" / "`, else
at `"/"`); an ONFSM's several edges for one state and letter are several transitions. A
**Moore** machine (plain edge letters, the output in the node label) emits the output of
the state a reaction enters; a **DFA** (plain letters, `shape=doublecircle` accepting)
emits `accept` when a reaction enters an accepting state. Every machine stutters on the
absent input, so an input-complete machine is receptive. State names are the DOT ids
(made identifiers when they are not). Witnesses are in the seed's notation and point at
the lines of the `.dot` edges; each is replayed through the simulator.

Deterministic is decided by `check deterministic` (guards that name different values of
`i` are disjoint outright, the rest go to z3) and read off the edges independently (a
state with two edges for one letter); the script checks that both readings agree.

**{total}** models load ({kind_text}); **{n_det}** are deterministic, **{n_rec}** are
receptive.

| file | machine | kind | states | transitions | inputs | outputs | deterministic | receptive |
|---|---|---|---|---|---|---|---|---|
| **automata-wiki** | | | | | | | | |
"""
    eq = f"""
## Equivalent models

Language equivalence (each machine's behaviors are the other's: `check_containment` both
ways, on the union of their letters), among the Mealy models of one folder with the same
input letters; classes with more than one member:

{chr(10).join(class_rows)}

## Distinguishing traces

The shortest behavior one model has and the other lacks (the shorter of the two
containment counterexamples), on the union of their letters:

{chr(10).join(pair_rows)}
"""
    return head + "\n".join(rows) + "\n" + eq


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    p.add_argument("--check", action="store_true", help="exit 1 if the report is stale")
    p.add_argument("--corpora", type=Path, default=CORPORA)
    args = p.parse_args(argv)
    if not all((args.corpora / f).is_dir() for f in FAMILIES):
        print(f"no DOT corpora at {args.corpora}", file=sys.stderr)
        return 2
    text = render_report(args.corpora)
    if args.check:
        if REPORT.read_text(encoding="utf-8") != text:
            print(f"{REPORT} is stale: run python docs/make_dot_report.py", file=sys.stderr)
            return 1
        return 0
    REPORT.write_text(text, encoding="utf-8")
    print(f"wrote {REPORT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
