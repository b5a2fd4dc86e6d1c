"""The explicit state-space engine: on the fly, breadth first, integer-encoded states.

:mod:`.component` packs one machine's (mode, valuation) into an integer and builds its
successor table (reactions per input cube) once per local state; :mod:`.model` composes
components into system reactions; :mod:`.search` explores breadth first with parent
links, limits and progress. Analyses use it; it knows nothing of properties.
"""
