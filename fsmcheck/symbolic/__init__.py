"""The symbolic engine: invariants decided with z3 instead of by enumeration.

Bounded model checking (BMC) finds a shortest violation up to a depth; k-induction and
PDR (IC3 over z3, with localization abstraction) prove invariants of state spaces far too
large to enumerate. :mod:`.engines` holds all three and the ``auto`` choice; the
encoding of models lives in :mod:`fsmcheck.compile.z3system`.
"""
