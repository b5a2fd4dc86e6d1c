"""Compiled views of a machine: z3 formulas (``z3guards``) and graphs (``graph``).

Only these modules import z3 and networkx; both are loaded lazily so that the command
line starts fast.
"""
