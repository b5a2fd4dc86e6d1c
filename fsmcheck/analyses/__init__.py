"""Analyses: each returns a value (a trace, a :class:`~fsmcheck.results.CheckResult`)."""
