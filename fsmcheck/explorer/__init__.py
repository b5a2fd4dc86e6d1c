"""The trace explorer: one self-contained HTML page to step through a machine or system.

>>> from fsmcheck.lang.loader import load_file
>>> page = explorer_html(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
>>> "<script src" in page
False
"""

from .data import DEFAULT_MAX_STATES, TraceInput, build_data, expr_json
from .page import explorer_html, page_of

__all__ = ["DEFAULT_MAX_STATES", "TraceInput", "build_data", "explorer_html", "expr_json",
           "page_of"]
