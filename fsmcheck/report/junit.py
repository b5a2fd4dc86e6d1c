"""JUnit XML: one ``testsuite`` per file, one ``testcase`` per check line.

A failing check is a ``failure`` whose text is the evidence (witnesses, the trace table);
an undecided check (a limit was reached, or the kind is not implemented) and a file that
does not load are ``error``\\ s, so a CI dashboard never shows them as passing.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence

from .. import __version__
from ..checks import CheckOutcome
from ..errors import visible
from . import FileReport
from .evidence import evidence_text
from .rules import error_rule


def _first_line(err_text: str) -> str:
    return err_text.splitlines()[0] if err_text else ""


def to_junit(reports: Sequence[FileReport]) -> str:
    """The JUnit XML document for ``reports``."""
    root = ET.Element("testsuites", {"name": f"fsmcheck {__version__}"})
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for rep in reports:
        suite = ET.SubElement(root, "testsuite", {"name": rep.path, "file": rep.path})
        counts = {"tests": 0, "failures": 0, "errors": 0}
        for item in rep.items:
            counts["tests"] += 1
            if isinstance(item, CheckOutcome):
                c = item.check
                case = ET.SubElement(suite, "testcase", {
                    "classname": c.subject, "name": f"check {c.text}", "file": c.path,
                    "line": str(c.line)})
                if item.status == "fails":
                    counts["failures"] += 1
                    f = ET.SubElement(case, "failure", {"message": item.message,
                                                        "type": "fails"})
                    f.text = evidence_text(item, rep.spec)
                elif item.status == "unknown":
                    counts["errors"] += 1
                    e = ET.SubElement(case, "error", {"message": item.message,
                                                      "type": "unknown"})
                    e.text = evidence_text(item, rep.spec)
                else:
                    out = ET.SubElement(case, "system-out")
                    out.text = evidence_text(item, rep.spec)
            else:
                counts["errors"] += 1
                d = item.diagnostics[0] if item.diagnostics else None
                span = d.span if d is not None else None
                attrs = {"classname": rep.path, "name": "load", "file": rep.path}
                if span is not None and error_rule(item) == "fsmcheck/not-implemented":
                    attrs["name"] = span.source.line_text(span.line).split("#")[0].strip()
                if span is not None:
                    attrs["line"] = str(span.line)
                case = ET.SubElement(suite, "testcase", attrs)
                text = item.render()
                e = ET.SubElement(case, "error", {"message": _first_line(text),
                                                  "type": error_rule(item)})
                e.text = text
        for k, v in counts.items():
            suite.set(k, str(v))
            totals[k] += v
        suite.set("skipped", "0")
    for k, v in totals.items():
        root.set(k, str(v))
    ET.indent(root, "  ")
    # XML 1.0 cannot hold control characters, not even as references: written \uXXXX
    return ('<?xml version="1.0" encoding="utf-8"?>\n'
            + visible(ET.tostring(root, encoding="unicode")) + "\n")
