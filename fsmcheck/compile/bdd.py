"""A machine or a system as binary decision diagrams: the BDD engine's only view of a
model (``--engine bdd``), on CUDD through ``dd.cudd`` (the pure-Python ``dd.autoref``
where the compiled module is missing).

The view of the model is that of :mod:`fsmcheck.compile.z3system`, written in bits:

- A *state* is, per member, its mode as an unsigned number (the index in
  ``machine.states``) and each variable: a boolean as one bit, an integer ``lo..hi`` as
  the unsigned number ``value - lo`` in as many bits as ``hi - lo`` needs. Every state
  bit has a *next* copy (``name'``) for the transition relation.
- A *position* is a reaction: a state, one bit per system input (the valued names of an
  enumerated input are a group of bits, at most one of them set), and per member the
  number of the transition it takes (its *choice*; one more value for the Lee–Varaiya
  stutter, one more for "does not react" in an interleaving system). The outputs are
  functions of the choices, and an output drives the same-named inputs of the members
  after it in the same reaction (cascade). Given its position, a reaction's next state
  is a function: the relation ``T(s, x, c, s')`` is one conjunct per member
  (:attr:`Encoding.parts`, conjoined lazily: each variable is quantified right after the
  last conjunct that reads it) and the constraints on every reaction (:attr:`Encoding.first`).
- Integer expressions are two's-complement bit vectors whose width comes from the bounds
  of their values (so ``+ - *`` never overflow); a comparison is the sign of a
  difference. An assignment outside its variable's range gives no next state: the
  reaction is a *violation* (:attr:`Encoding.violation`), as for the explicit engine.

Variable order (a heuristic, then CUDD's dynamic reordering by sifting, on by default and
bounded by :data:`REORDER_SWAPS` and :data:`REORDER_VARS` per run):
the members in dependency order (:attr:`System.order`: an emitter before its readers),
and for each member the system inputs it reads that have no place yet, its choice bits,
then its state bits, each bit followed at once by its next copy. Members that talk to
each other stay close, and a bit and its next copy are always neighbours, which keeps
the relation of each member small.

Systems with feedback loops (a constructive fixed point in each reaction) and members
that are systems themselves are not encoded: :class:`Unsupported` says so.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> enc = Encoding(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
>>> enc.count_states(enc.init)
1
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from ..model import expr as E
from ..model.machine import Machine, ProductState
from ..model.signals import groups
from ..model.system import System
from ..model.trace import Step, Valuation

try:  # CUDD's compiled bindings where the wheel has them
    import dd.cudd as _dd

    BACKEND: str | None = "cudd"
except ImportError:  # pragma: no cover - the wheels for this project's machines have CUDD
    try:
        import dd.autoref as _dd

        BACKEND = "autoref"
    except ImportError:
        _dd = None
        BACKEND = None

Bdd = Any  # a node of the manager (dd.cudd.Function or dd.autoref.Function)
CLUSTER_NODES = 20000  # the largest conjunction of members' relations made at once
REORDER_SWAPS = 1000  # CUDD's dynamic reordering: swaps per sifting run
REORDER_VARS = 100  # and the variables sifted


class Unsupported(Exception):
    """A model or property the BDD encoding does not cover (with the reason)."""


def backend_name() -> str:
    """``CUDD (dd.cudd)`` or ``pure Python (dd.autoref)``, for statistics."""
    return {"cudd": "CUDD (dd.cudd)", "autoref": "pure Python (dd.autoref)"}.get(
        BACKEND or "", "none")


def manager(reordering: bool = True) -> Any:
    """A fresh BDD manager, dynamic reordering on (``reordering``)."""
    if _dd is None:
        raise Unsupported("--engine bdd needs the package dd (pip install 'fsmcheck[bdd]')")
    # CUDD's tables start small and grow (a large default cache takes 0.1 s to set up,
    # longer than a small model's whole check); 256 MiB is its target, not a limit.
    if BACKEND != "cudd":
        bdd = _dd.BDD()
        bdd.configure(reordering=reordering)
        return bdd
    bdd = _dd.BDD(memory_estimate=1 << 28, initial_cache_size=1 << 12)
    # Sifting bounded: a full sift of hundreds of variables each time the nodes double
    # costs more than it saves on these models (token lights 32: minutes, against 5 s).
    bdd.configure(reordering=reordering, max_swaps=REORDER_SWAPS, max_vars=REORDER_VARS)
    return bdd


def manager_statistics(bdd: Any) -> dict[str, object]:
    """The figures of manager ``bdd``: live nodes as CUDD keeps count (without the
    garbage collection an exact count costs: seconds on a large manager), peak nodes,
    reorderings, variables, the backend."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        raw = bdd.statistics(exact_node_count=False) if BACKEND == "cudd" else {}
    nodes = int(raw["n_nodes"]) if "n_nodes" in raw else len(bdd)
    return {"backend": BACKEND, "nodes": nodes,
            "peak_nodes": int(raw.get("peak_live_nodes", nodes)),
            "reorderings": int(raw.get("n_reorderings", 0)), "variables": len(bdd.vars)}


def _no_tick(bdd: Any) -> None:
    """No limits while the relation is built."""


def _width(lo: int, hi: int) -> int:
    """Bits of a two's-complement number that holds every value in ``lo..hi``."""
    w = 1
    while not (-(1 << (w - 1)) <= lo and hi < (1 << (w - 1))):
        w += 1
    return w


def _bits_for(n: int) -> int:
    """Bits of an unsigned number that holds ``0..n-1`` (at least one)."""
    return max(1, (n - 1).bit_length())


@dataclass(frozen=True, slots=True)
class Word:
    """An integer-valued function of the variables: two's-complement bits, least
    significant first, and bounds ``lo..hi`` of its values (the width holds them)."""

    bits: tuple[Bdd, ...]
    lo: int
    hi: int


class _Arith:
    """Bit-vector arithmetic on one manager."""

    def __init__(self, bdd: Any):
        self.bdd = bdd

    def const(self, c: int) -> Word:
        t, f = self.bdd.true, self.bdd.false
        return Word(tuple(t if c >> i & 1 else f for i in range(_width(c, c))), c, c)

    def unsigned(self, bits: Iterable[Bdd], offset: int = 0) -> Word:
        """``offset`` plus the unsigned number ``bits``."""
        bs = tuple(bits)
        raw = Word((*bs, self.bdd.false), 0, (1 << len(bs)) - 1)
        return raw if offset == 0 else self.add(raw, self.const(offset))

    def of_bool(self, b: Bdd) -> Word:
        return Word((b, self.bdd.false), 0, 1)

    @staticmethod
    def _extend(a: Word, w: int) -> list[Bdd]:
        """``a`` in ``w`` bits: sign-extended, or cut (arithmetic modulo 2^w keeps the
        low bits exact, and the result's bounds fit in ``w`` bits)."""
        return [*a.bits, *[a.bits[-1]] * (w - len(a.bits))][:w]

    def _sum(self, x: list[Bdd], y: list[Bdd], carry: Bdd) -> tuple[Bdd, ...]:
        out = []
        for p, q in zip(x, y, strict=True):
            half = xor(p, q)
            out.append(xor(half, carry))
            carry = (p & q) | (carry & half)
        return tuple(out)

    def add(self, a: Word, b: Word) -> Word:
        lo, hi = a.lo + b.lo, a.hi + b.hi
        w = _width(lo, hi)
        return Word(self._sum(self._extend(a, w), self._extend(b, w), self.bdd.false), lo, hi)

    def sub(self, a: Word, b: Word) -> Word:
        lo, hi = a.lo - b.hi, a.hi - b.lo
        w = _width(lo, hi)
        return Word(self._sum(self._extend(a, w), [~q for q in self._extend(b, w)],
                              self.bdd.true), lo, hi)

    def mul(self, a: Word, b: Word) -> Word:
        corners = [a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi]
        lo, hi = min(corners), max(corners)
        w = _width(lo, hi)
        x, y = self._extend(a, w), self._extend(b, w)
        f = self.bdd.false
        acc = [f] * w
        for i in range(w):  # modulo 2^w, which holds the exact product
            partial = [f] * i + [x[j - i] & y[i] for j in range(i, w)]
            acc = list(self._sum(acc, partial, f))
        return Word(tuple(acc), lo, hi)

    def negative(self, a: Word) -> Bdd:
        return a.bits[-1]

    def zero(self, a: Word) -> Bdd:
        out = self.bdd.true
        for b in a.bits:
            out &= ~b
        return out

    def compare(self, op: str, a: Word, b: Word) -> Bdd:
        d = self.sub(a, b)
        neg, zero = self.negative(d), self.zero(d)
        return {"==": zero, "!=": ~zero, "<": neg, "<=": neg | zero,
                ">": ~neg & ~zero, ">=": ~neg}[op]


def xor(a: Bdd, b: Bdd) -> Bdd:
    return a.bdd.apply("xor", a, b)


def equal_value(bits: Iterable[Bdd], value: int, bdd: Any) -> Bdd:
    """The unsigned number ``bits`` is ``value``."""
    out = bdd.true
    for i, b in enumerate(bits):
        out &= b if value >> i & 1 else ~b
    return out


def below(bits: Iterable[Bdd], n: int, bdd: Any) -> Bdd:
    """The unsigned number ``bits`` is less than ``n``."""
    bs = list(bits)
    if n >= 1 << len(bs):
        return bdd.true
    out = bdd.false
    for i, b in enumerate(bs):
        out = (~b | out) if n >> i & 1 else (~b & out)
    return out


@dataclass(frozen=True, slots=True)
class Field:
    """The bits of one mode or variable: current names, next names, the offset of the
    value (``lo``; 0 for a mode or a boolean), and how many values are legal."""

    now: tuple[str, ...]
    next: tuple[str, ...]
    offset: int
    size: int
    is_bool: bool = False


class Encoding:
    """The reactions of ``subject`` (a machine, or a synchronous or interleaving system
    without feedback loops) on one BDD manager."""

    def __init__(self, subject: Machine | System, bdd: Any | None = None,
                 tick: Callable[[Any], None] | None = None):
        if isinstance(subject, System):
            if subject.cycles:
                raise Unsupported("systems with feedback loops are not encoded")
            self.names: tuple[str, ...] | None = tuple(m.name for m in subject.members)
            self.machines = tuple(m.machine for m in subject.members)
            self.asynchronous = subject.asynchronous
            hidden = subject.hidden
            order = subject.order or tuple(range(len(self.machines)))
        else:
            self.names = None
            self.machines = (subject,)
            self.asynchronous = False
            hidden = frozenset()
            order = (0,)
        for m in self.machines:
            if any(isinstance(s, ProductState) for s in m.states):
                raise Unsupported("members that are systems themselves are not encoded")
        self.subject = subject
        self.inputs = tuple(subject.inputs)
        self.outputs = tuple(o for m in self.machines for o in m.outputs)
        self.visible = frozenset(o for o in self.outputs if o not in hidden)
        self.bdd = bdd if bdd is not None else manager()
        # called with the manager after each member's relation and each cluster: a
        # limit stops a long construction there (by an exception of the caller's); not
        # kept after it, so that no cycle through the caller holds the manager's nodes
        # past its own end
        self.tick: Callable[[Any], None] = tick or _no_tick
        self.arith = _Arith(self.bdd)
        self._moves: Bdd | None = None
        self._declare(order)
        try:
            self._build()
        finally:
            self.tick = _no_tick

    # -- variables ---------------------------------------------------------------------

    def _declare(self, order: tuple[int, ...]) -> None:
        """Variables in the documented order (module docstring)."""
        declared: list[str] = []
        self.input_var: dict[str, str] = {}
        self.modes: list[Field] = [Field((), (), 0, 0)] * len(self.machines)
        self.variables: list[dict[str, Field]] = [{} for _ in self.machines]
        self.choice: list[tuple[str, ...]] = [()] * len(self.machines)
        self.stutter_code: list[int | None] = [None] * len(self.machines)
        self.idle_code: list[int | None] = [None] * len(self.machines)

        def state_field(tag: str, size: int, offset: int, is_bool: bool = False) -> Field:
            now = tuple(f"{tag}_{i}" for i in range(_bits_for(size)))
            nxt = tuple(f"{n}_n" for n in now)
            for a, b in zip(now, nxt, strict=True):
                declared.extend((a, b))
            return Field(now, nxt, offset, size, is_bool)

        position = {s: k for k, s in enumerate(self.inputs)}
        for j in order:
            m = self.machines[j]
            for s in m.inputs:
                if s in position and s not in self.input_var:
                    self.input_var[s] = f"x{position[s]}"
                    declared.append(self.input_var[s])
            codes = len(m.transitions)
            if m.stutter:
                self.stutter_code[j] = codes
                codes += 1
            if self.asynchronous:
                self.idle_code[j] = codes
                codes += 1
            self.choice[j] = tuple(f"c{j}_{i}" for i in range(_bits_for(codes)))
            declared.extend(self.choice[j])
            self.modes[j] = state_field(f"m{j}", len(m.states), 0)
            for k, v in enumerate(m.variables):
                self.variables[j][v.name] = state_field(
                    f"v{j}_{k}", 2 if v.is_bool else v.high - v.low + 1,
                    0 if v.is_bool else v.low, v.is_bool)
        for s, k in position.items():
            if s not in self.input_var:
                self.input_var[s] = f"x{k}"
                declared.append(self.input_var[s])
        self.bdd.declare(*declared)
        self.choice_codes = [(len(m.transitions) + bool(m.stutter) + self.asynchronous)
                             for m in self.machines]
        fields = [f for j in range(len(self.machines))
                  for f in (self.modes[j], *self.variables[j].values())]
        self.fields = fields
        self.state_vars = tuple(n for f in fields for n in f.now)
        self.next_vars = tuple(n for f in fields for n in f.next)
        self.input_vars = tuple(self.input_var[s] for s in self.inputs)
        self.choice_vars = tuple(n for c in self.choice for n in c)
        self.position_vars = (*self.state_vars, *self.input_vars, *self.choice_vars)
        self.to_next = dict(zip(self.state_vars, self.next_vars, strict=True))
        self.to_now = dict(zip(self.next_vars, self.state_vars, strict=True))
        if BACKEND == "cudd":  # sifting moves a bit and its next copy together
            self.bdd.group(dict.fromkeys(self.state_vars, 2))

    def var(self, name: str) -> Bdd:
        return self.bdd.var(name)

    def freeze_order(self) -> None:
        """Dynamic reordering off, for the fixpoints after reachability: the order has
        settled on the relation and the reachable states by then, and their thousands of
        small steps swing the node count past CUDD's thresholds, each sift costing more
        than it saves (token lights 32: a fifth of the time of a fair CTL check)."""
        self.bdd.configure(reordering=False)

    def _bits(self, names: Iterable[str]) -> list[Bdd]:
        return [self.bdd.var(n) for n in names]

    def value_of_field(self, f: Field, nxt: bool = False) -> Word:
        return self.arith.unsigned(self._bits(f.next if nxt else f.now), f.offset)

    def chose(self, j: int, code: int) -> Bdd:
        """Member ``j`` takes choice ``code`` (a transition's index, stutter or idle)."""
        return equal_value(self._bits(self.choice[j]), code, self.bdd)

    def in_mode(self, j: int, index: int, nxt: bool = False) -> Bdd:
        f = self.modes[j]
        return equal_value(self._bits(f.next if nxt else f.now), index, self.bdd)

    # -- the relation ------------------------------------------------------------------

    def _build(self) -> None:
        bdd = self.bdd
        self.signal: dict[str, Bdd] = {s: bdd.var(v) for s, v in self.input_var.items()}
        for j, m in enumerate(self.machines):
            for o in m.outputs:
                emitted = bdd.false
                for k, t in enumerate(m.transitions):
                    if o in t.outputs:
                        emitted |= self.chose(j, k)
                self.signal[o] = emitted
        valid = bdd.true
        for f in self.fields:
            valid &= below(self._bits(f.now), f.size, bdd)
        self.valid = valid
        init = bdd.true
        for j, m in enumerate(self.machines):
            init &= self._or(self.in_mode(j, m.states.index(q)) for q in m.initial)
            for v in m.variables:
                f = self.variables[j][v.name]
                init &= equal_value(self._bits(f.now), int(v.initial) - f.offset, bdd)
        self.init = init
        exclusive = bdd.true  # one value at most per enumerated input
        for names in groups(self.inputs).values():
            for a in range(len(names)):
                for b in range(a + 1, len(names)):
                    exclusive &= ~(self.signal[names[a]] & self.signal[names[b]])
        reacts = []
        for j in range(len(self.machines)):
            reacts.append(self._reacts(j))
            self.tick(bdd)
        react = bdd.true  # an interleaving system's: one member reacts, the others idle
        if self.asynchronous:
            react = bdd.false
            for j, r in enumerate(reacts):
                idle = bdd.true
                for i in range(len(self.machines)):
                    if i != j:
                        code = self.idle_code[i]
                        assert code is not None
                        idle &= self.chose(i, code)
                react |= r & idle
        self.parts: list[Bdd] = []
        bad = bdd.false
        for j in range(len(self.machines)):
            part, broken = self._next(j)
            self.tick(bdd)
            self.parts.append(part)
            bad |= broken
        # The reactions that leave a range: the conjunction of every member's reactions
        # is one of the largest BDDs of a synchronous system, made only when some
        # assignment can leave its range at all.
        self.violation = bad
        for r in [react] if self.asynchronous else reacts:
            if self.violation == bdd.false:
                break
            self.violation &= r
        self.violation &= exclusive & valid
        # The relation as conjuncts: in a synchronous system each member's reactions and
        # next state together (its choice is read by its readers' guards only); in an
        # interleaving one the reactions first (one member reacts: a disjunction).
        if self.asynchronous:
            self._schedule(react & exclusive & valid, self.parts)
        else:
            self._schedule(exclusive & valid,
                           [r & p for r, p in zip(reacts, self.parts, strict=True)])

    @staticmethod
    def _or(items: Iterable[Bdd]) -> Bdd:
        it = iter(items)
        out = next(it)
        for x in it:
            out |= x
        return out

    def _reacts(self, j: int) -> Bdd:
        """Member ``j`` can take its choice in the state and with the signals (its own
        inputs: system inputs or what the members before it emit)."""
        bdd, m = self.bdd, self.machines[j]
        quiet = bdd.true
        for s in m.inputs:
            quiet &= ~self.signal[s]
        out = bdd.false
        for k, t in enumerate(m.transitions):
            en = self.chose(j, k) & self.in_mode(j, m.states.index(t.source)) \
                & self.boolean(t.guard, j)
            out |= en & ~quiet if m.stutter else en
        if self.stutter_code[j] is not None:
            out |= self.chose(j, self.stutter_code[j] or 0) & quiet
        return out

    def _next(self, j: int) -> tuple[Bdd, Bdd]:
        """Member ``j``'s conjunct of the relation (its next mode and variables, each in
        its range), and its choices whose assignments leave a range."""
        bdd, m = self.bdd, self.machines[j]
        keep_codes = [c for c in (self.stutter_code[j], self.idle_code[j]) if c is not None]
        fields = [self.modes[j], *self.variables[j].values()]
        same = bdd.true
        for f in fields:
            for a, b in zip(f.now, f.next, strict=True):
                same &= bdd.var(a).equiv(bdd.var(b))
        part = bdd.false
        for c in keep_codes:
            part |= self.chose(j, c) & same
        broken = bdd.false
        for k, t in enumerate(m.transitions):
            here = self.in_mode(j, m.states.index(t.target), nxt=True)
            assigned = {a.name: a.expr for a in t.assignments}
            for v in m.variables:
                f = self.variables[j][v.name]
                if v.name not in assigned:
                    for a, b in zip(f.now, f.next, strict=True):
                        here &= bdd.var(a).equiv(bdd.var(b))
                    continue
                if v.is_bool:
                    here &= bdd.var(f.next[0]).equiv(self.boolean(assigned[v.name], j))
                    continue
                value = self.word(assigned[v.name], j)
                target = self.value_of_field(f, nxt=True)
                here &= self.arith.compare("==", target, value)
                lo, hi = self.arith.const(v.low), self.arith.const(v.high)
                broken |= self.chose(j, k) & (self.arith.compare("<", value, lo)
                                              | self.arith.compare(">", value, hi))
            part |= self.chose(j, k) & here
        for f in fields:
            part &= below(self._bits(f.next), f.size, bdd)
        return part, broken

    def _schedule(self, first: Bdd, parts: list[Bdd]) -> None:
        """The members' conjuncts in clusters (consecutive ones conjoined while the
        result has at most :data:`CLUSTER_NODES` nodes: fewer, larger steps), and which
        variables each step of :meth:`post` may quantify: those that no later step reads
        (early quantification)."""
        self.first = first
        self.clusters: list[tuple[Bdd, tuple[str, ...]]] = []
        for j, part in enumerate(parts):
            self.tick(self.bdd)
            fields = [self.modes[j], *self.variables[j].values()]
            nxt = tuple(n for f in fields for n in f.next)
            if self.clusters:
                last, names = self.clusters[-1]
                both = last & part
                if both.dag_size <= CLUSTER_NODES:
                    self.clusters[-1] = (both, (*names, *nxt))
                    continue
            self.clusters.append((part, nxt))
        sup = [set(self.bdd.support(p)) for p in [first, *(c for c, _ in self.clusters)]]
        gone = set(self.position_vars)
        self.post_quantify: list[set[str]] = []
        for i in range(len(sup)):
            later = set().union(*sup[i + 1:])
            here = {v for v in gone if v not in later}
            self.post_quantify.append(here)
            gone -= here

    # -- expressions -------------------------------------------------------------------

    def boolean(self, e: E.Expr, j: int | None) -> Bdd:
        """Guard ``e`` as a BDD: of member ``j`` (its local names), or a property
        (``j`` None: ``Member.name`` in a system, hidden outputs read as absent)."""
        bdd = self.bdd
        if isinstance(e, E.Const):
            return bdd.true if e.value else bdd.false
        if isinstance(e, E.Signal):
            if j is None and e.name not in self.inputs and e.name not in self.visible:
                return bdd.false
            return self.signal.get(e.name, bdd.false)
        if isinstance(e, E.InState):
            k = self._member(e.member) if j is None else j
            if k is None or e.state not in self.machines[k].states:
                return bdd.false
            return self.in_mode(k, self.machines[k].states.index(e.state))
        if isinstance(e, E.Var):
            k, name = (j, e.name) if j is not None else self._variable(e.name)
            f = self.variables[k][name]
            if f.is_bool:
                return bdd.var(f.now[0])
            return ~self.arith.zero(self.value_of_field(f))
        if isinstance(e, E.Not):
            return ~self.boolean(e.arg, j)
        if isinstance(e, (E.And, E.Or)):
            out = bdd.true if isinstance(e, E.And) else bdd.false
            for a in e.args:
                out = out & self.boolean(a, j) if isinstance(e, E.And) \
                    else out | self.boolean(a, j)
            return out
        if isinstance(e, E.Compare):
            return self.arith.compare(e.op, self.word(e.left, j), self.word(e.right, j))
        return ~self.arith.zero(self.word(e, j))  # an integer read as a truth value

    def word(self, e: E.Expr, j: int | None) -> Word:
        """Integer expression ``e`` (a truth value counts 0 or 1, as in Python)."""
        if isinstance(e, E.IntLit):
            return self.arith.const(e.value)
        if isinstance(e, E.Var):
            k, name = (j, e.name) if j is not None else self._variable(e.name)
            f = self.variables[k][name]
            if not f.is_bool:
                return self.value_of_field(f)
        if isinstance(e, E.Neg):
            return self.arith.sub(self.arith.const(0), self.word(e.arg, j))
        if isinstance(e, E.Arith):
            a, b = self.word(e.left, j), self.word(e.right, j)
            return {"+": self.arith.add, "-": self.arith.sub, "*": self.arith.mul}[e.op](a, b)
        return self.arith.of_bool(self.boolean(e, j))

    def _member(self, name: str | None) -> int | None:
        if self.names is None:
            return 0 if name in (None, self.machines[0].name) else None
        return self.names.index(name) if name in self.names else None

    def _variable(self, name: str) -> tuple[int, str]:
        if self.names is None:
            k, local = 0, name
        else:
            member, _, local = name.partition(".")
            found = self._member(member)
            if found is None:
                raise Unsupported(f"'{name}' is not a variable of a member")
            k = found
        if local not in self.variables[k]:
            raise Unsupported(f"'{name}' is not a variable")
        return k, local

    # -- images ------------------------------------------------------------------------

    def and_exists(self, u: Bdd, v: Bdd, names: Iterable[str]) -> Bdd:
        """``exists names. u & v`` (CUDD's relational product where it is there)."""
        qs = set(names)
        if not qs:
            return u & v
        if BACKEND == "cudd":
            return _dd.and_exists(u, v, qs)
        return self.bdd.exist(qs, u & v)

    def exist(self, names: Iterable[str], u: Bdd) -> Bdd:
        qs = set(names)
        return self.bdd.exist(qs, u) if qs else u

    def post(self, positions: Bdd, also: Mapping[str, str] | None = None) -> Bdd:
        """The states the reactions ``positions`` (or the reactions of the states
        ``positions``) lead to; other variables, such as an automaton's, are kept (or
        renamed by ``also`` in the same pass)."""
        u = positions
        steps = [self.first, *(c for c, _ in self.clusters)]
        for part, qs in zip(steps, self.post_quantify, strict=True):
            u = self.and_exists(u, part, qs)
        return self.rename(u, {**self.to_now, **also} if also else self.to_now)

    def rename(self, u: Bdd, names: Mapping[str, str]) -> Bdd:
        """``u`` with the variables renamed (``u`` reads none of the new names)."""
        if BACKEND == "cudd":
            return self.bdd._swap(u, names)  # a swap of neighbours: cheaper than compose
        return self.bdd.let(names, u)

    def pre(self, states: Bdd, also: Mapping[str, str] | None = None) -> Bdd:
        """The reactions that lead into ``states`` (their other variables renamed by
        ``also`` in the same pass)."""
        u = self.rename(states, {**self.to_next, **also} if also else self.to_next)
        for part, nxt in self.clusters:
            u = self.and_exists(u, part, nxt)
        return u & self.first

    def moves(self) -> Bdd:
        """The reactions that have a next state (every variable in its range), computed
        once."""
        if self._moves is None:
            self._moves = self.pre(self.bdd.true)
        return self._moves

    def states_of(self, positions: Bdd) -> Bdd:
        """The states in which the reactions ``positions`` happen."""
        return self.exist([*self.input_vars, *self.choice_vars], positions)

    # -- counting and statistics -------------------------------------------------------

    def count(self, u: Bdd, names: Iterable[str]) -> int:
        """The exact number of assignments to ``names`` that satisfy ``u`` (which reads
        no other variable): CUDD's own count is a float."""
        bdd = self.bdd
        levels = sorted(bdd.level_of_var(n) for n in names)
        rank = {lv: i for i, lv in enumerate(levels)}
        total = len(levels)
        memo: dict[Any, int] = {}

        def go(f: Bdd, at: int) -> int:
            if f == bdd.false:
                return 0
            if f == bdd.true:
                return 1 << (total - at)
            level, low, high = bdd.succ(f)
            if getattr(f, "negated", False):  # CUDD's complement edges
                low, high = ~low, ~high
            r = rank[level]
            n = memo.get(f)
            if n is None:
                n = go(low, r + 1) + go(high, r + 1)
                memo[f] = n
            return n << (r - at)

        try:
            return go(u, 0)
        finally:
            memo.clear()  # the closure outlives the call: let go of the nodes now

    def count_states(self, states: Bdd) -> int:
        return self.count_over(states, self.state_vars)

    def count_over(self, u: Bdd, names: tuple[str, ...]) -> int:
        """:meth:`count`, by CUDD where its double is exact (below 2^52)."""
        if BACKEND == "cudd":
            approx = self.bdd.count(u, nvars=len(names))
            if approx < 2.0 ** 52:
                return int(approx)
        return self.count(u, names)

    def nodes(self) -> int:
        """The live nodes of the manager now (:func:`manager_statistics`)."""
        nodes = self.statistics()["nodes"]
        assert isinstance(nodes, int)
        return nodes

    def statistics(self) -> dict[str, object]:
        """The manager's figures: live and peak nodes, reorderings, the backend."""
        return manager_statistics(self.bdd)

    # -- concrete values ---------------------------------------------------------------

    def pick(self, u: Bdd, names: Iterable[str]) -> dict[str, bool]:
        """One assignment to ``names`` in ``u`` (which must not be false); variables the
        BDD leaves free are false (absent, the first value)."""
        cube = self.bdd.pick(u)
        assert cube is not None, "pick from an empty set"
        return {n: bool(cube.get(n, False)) for n in names}

    def cube(self, values: Mapping[str, bool]) -> Bdd:
        out = self.bdd.true
        for n, v in values.items():
            out &= self.bdd.var(n) if v else ~self.bdd.var(n)
        return out

    def fix(self, u: Bdd, values: Mapping[str, bool]) -> Bdd:
        """``u`` with the variables of ``values`` fixed to them."""
        return u & self.cube(values)

    def _number(self, names: Iterable[str], a: Mapping[str, bool]) -> int:
        return sum(1 << i for i, n in enumerate(names) if a[n])

    def state_of(self, a: Mapping[str, bool]) -> tuple[str, Valuation]:
        """The state of assignment ``a`` (current bits) as the simulator writes it."""
        modes = [m.states[self._number(self.modes[j].now, a)]
                 for j, m in enumerate(self.machines)]
        vals: list[tuple[str, int | bool]] = []
        for j, m in enumerate(self.machines):
            for v in m.variables:
                f = self.variables[j][v.name]
                n = self._number(f.now, a)
                value: int | bool = bool(n) if v.is_bool else n + f.offset
                vals.append((v.name if self.names is None else f"{self.names[j]}.{v.name}",
                             value))
        if self.names is None:
            return modes[0], tuple(vals)
        return ProductState(tuple(zip(self.names, modes, strict=True))), tuple(vals)

    def choices_of(self, a: Mapping[str, bool]) -> list[int]:
        return [self._number(self.choice[j], a) for j in range(len(self.machines))]

    def step_of(self, a: Mapping[str, bool]) -> Step:
        """The reaction of assignment ``a`` (state, inputs, choices) as a trace step."""
        state, vals = self.state_of(a)
        present = frozenset(s for s in self.inputs if a[self.input_var[s]])
        out: set[str] = set()
        line = None
        for m, k in zip(self.machines, self.choices_of(a), strict=True):
            if k < len(m.transitions):
                out |= m.transitions[k].outputs
                if self.names is None:
                    line = m.transitions[k].line or None
        return Step(state, present, frozenset(out & self.visible), vals, line)

    def target_of(self, a: Mapping[str, bool]) -> dict[str, bool]:
        """The next state of the reaction ``a`` (as current bits)."""
        here = self.fix(self.bdd.true, {n: a[n] for n in self.position_vars})
        return self.pick(self.post(here), self.state_vars)
