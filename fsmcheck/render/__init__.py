"""Pictures: state diagrams (DOT/SVG/PNG/PDF), computation trees and timing diagrams.

:mod:`.diagram` is the only module that talks to Graphviz (the ``graphviz`` package writes
the DOT text; the ``dot`` program, or ``graphviz-pure``, lays it out). :mod:`.tree` draws
computation trees, :mod:`.wave` timing diagrams (its SVG is drawn by fsmcheck itself, its
VCD written with pyvcd).
"""
