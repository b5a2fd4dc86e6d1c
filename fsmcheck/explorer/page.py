"""The explorer as one self-contained HTML file.

The template, script and style sheet are package data, inlined into the page; the data
(:func:`~fsmcheck.explorer.data.build_data`) is embedded as JSON in a
``<script type="application/json">`` element with ``<``, ``>`` and ``&`` escaped, so no
name can close the element. A Content-Security-Policy admits only the page's own script
(by its hash) and no network at all, which also keeps any markup that slipped into a
diagram from running.
"""

from __future__ import annotations

import base64
import hashlib
import html
import json
import re
from collections.abc import Sequence
from importlib import resources
from typing import Any

from ..engine.limits import Limits
from ..errors import visible
from .data import DEFAULT_MAX_STATES, Subject, TraceInput, build_data, members_of
from .svg import diagram_svg


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def embed_json(data: Any) -> str:
    """JSON text that is safe inside a ``<script>`` element.

    >>> embed_json({"s": "</script><b>"})
    '{"s":"\\\\u003c/script\\\\u003e\\\\u003cb\\\\u003e"}'
    """
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False)
    return (text.replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e")
            .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029"))


def explorer_html(subject: Subject, *, max_states: int = DEFAULT_MAX_STATES,
                  traces: Sequence[TraceInput] = (), source: str = "",
                  limits: Limits | None = None) -> str:
    """The explorer page for ``subject`` (a machine or a system).

    Parameters
    ----------
    subject
        What to explore.
    max_states
        The bound on reachable states explored; the page says when it is reached.
    traces
        Traces to replay (counterexamples, exported traces).
    source
        The file it came from, shown in the header.
    limits
        The time and memory limits of the exploration (the current ones by default).

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> page = explorer_html(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
    >>> page.startswith("<!DOCTYPE html>"), "data-action=\\"react\\"" in page
    (True, True)
    """
    return page_of(subject, build_data(subject, max_states=max_states, traces=traces,
                                       limits=limits), source)


def page_of(subject: Subject, data: dict[str, Any], source: str = "") -> str:
    """The page showing ``data`` (:func:`~fsmcheck.explorer.data.build_data` of
    ``subject``), from the file ``source``."""
    data = {**data, "source": source}
    diagrams = []
    for k, (name, machine) in enumerate(members_of(subject)):
        svg, why = diagram_svg(machine)
        body = svg if svg is not None else f'<p class="note">{html.escape(why)}</p>'
        diagrams.append(f'<figure class="diagram" data-member="{k}">'
                        f"<figcaption>{html.escape(name)}</figcaption>{body}</figure>")
    script = _asset("explorer.js")
    digest = base64.b64encode(hashlib.sha256(script.encode("utf-8")).digest()).decode()
    csp = ("default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
           f"script-src 'sha256-{digest}'")
    page = _asset("template.html")
    parts = {
        "@CSP@": html.escape(csp),
        "@TITLE@": visible(html.escape(f"{subject.name} — fsmcheck explorer")),
        "@STYLE@": _asset("explorer.css"),
        # control characters as \uXXXX: shown as written in the page, exact in the JSON
        "@DIAGRAMS@": visible("\n".join(diagrams)),
        "@DATA@": visible(embed_json(data)),
        "@SCRIPT@": script,
    }
    # One pass over the template: a marker inside inserted text is left alone.
    return re.sub(r"@[A-Z]+@", lambda m: parts.get(m.group(0), m.group(0)), page)
