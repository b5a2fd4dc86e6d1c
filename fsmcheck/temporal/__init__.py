"""Temporal logic: LTL and CTL formulas, their model checking, and fairness.

:mod:`fsmcheck.lang.formula` is the formula syntax (tree, parser, printer) shared by
both logics; :mod:`.ltl` translates LTL to generalised Büchi automata and checks the product with a
state space; :mod:`.ctl` labels the reachable reaction graph by fixpoints;
:mod:`.fairness` holds what both need to restrict runs to the fair ones.
"""
