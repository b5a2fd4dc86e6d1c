"""Exit codes, the same for every sub-command (docs/cli.md)."""

OK = 0  # done, and every check asked for holds
FAILS = 1  # done, and some check fails (a counterexample was printed)
ERROR = 2  # usage error, unreadable file, syntax or semantic error
INCONCLUSIVE = 3  # a state, depth or time limit was reached before an answer
NOTHING_CHECKED = 4  # check: the paths hold no check line (a CI step must not go green)
