"""The reaction graph on BDDs, for CTL and LTL: positions, their successors, fair
``EG`` (Emerson and Lei) and evidence (shortest paths and fair lassos).

A *position* is a reachable reaction with a next state (:class:`fsmcheck.compile.bdd
.Encoding`: a state, the inputs, a choice per member); its successors are the reactions
of the state it leads to. For LTL the positions are paired with the variables of a
tableau (:class:`Tableau`): ``el`` at a position are the obligations it passes on to the
next one, which must satisfy them (the constraint ``Tab(el_n; position, el)`` reads the
predecessor's obligations as ``el_n``).

- ``pre(Y)``: the positions with a successor in ``Y``: the states with a position in
  ``Y``, into which the relation is taken backwards;
- ``post(Y)``: the successors of the positions ``Y``;
- fair ``EG g`` = νZ. g ∧ ⋀ₖ EX E[g U (Z ∧ Fₖ)] (Emerson and Lei), for fairness sets
  ``Fₖ`` (guards that hold infinitely often on a fair path); without any, νZ. g ∧ EX Z;
- a *path* to a goal is found breadth first (one BDD per layer), then read backwards,
  a position per layer, so it is shortest; a *lasso* in fair ``EG g`` goes from its
  start through each fairness set in turn, by shortest paths inside ``EG g``, and back to
  where its cycle began; when it cannot get back, the cycle begins again where it is
  (a strong component further down, which every fair path ends in).

Every fixpoint iteration asks the session for its limits (time, memory, nodes).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..compile.bdd import Bdd
from .bdd_reach import Assignment, Session


@dataclass(frozen=True)
class Tableau:
    """The automaton's variables (``now``, and ``nxt`` read at the successor) and the
    constraint between a position and the obligations of its predecessor."""

    now: tuple[str, ...]
    nxt: tuple[str, ...]
    constraint: Bdd


class Structure:
    """The positions ``domain`` of session ``s`` (with a tableau for LTL; the reachable
    reactions that have a next state, or a part of them closed under successors) and the
    fairness sets; :attr:`fair` are the positions that start a fair path."""

    def __init__(self, s: Session, domain: Bdd, fairness: list[Bdd],
                 tableau: Tableau | None = None):
        self.s, self.enc = s, s.enc
        self.tableau = tableau if tableau is not None and tableau.now else None
        self.domain = domain
        self.fair_sets = [f & domain for f in fairness]
        self.local = (*self.enc.input_vars, *self.enc.choice_vars)
        self.vars = (*self.enc.position_vars, *(tableau.now if tableau else ()))
        t = self.tableau
        self.el_to_next = dict(zip(t.now, t.nxt, strict=True)) if t else {}
        self.el_to_now = dict(zip(t.nxt, t.now, strict=True)) if t else {}
        self._fair: Bdd | None = None
        self._eg: dict[Bdd, Bdd] = {}
        self._targets: Bdd | None = None
        self._ends: Bdd | None = None

    @property
    def fair(self) -> Bdd:
        """The positions that start a fair path (fair ``EG true``), computed once."""
        if self._fair is None:
            self._fair = self.eg(self.domain)
        return self._fair

    @property
    def targets(self) -> Bdd:
        """What the positions of the domain lead to (:meth:`into`), computed once."""
        if self._targets is None:
            self._targets = self.into(self.domain)
        return self._targets

    @property
    def ends(self) -> Bdd:
        """The positions of the domain without a successor in it, computed once: those
        that lead into a state without a reaction (with a tableau, or none that meets
        the obligations they pass on). Every successor of a position of the domain is
        one, if it has any, so these are the targets that no reaction of the model at
        all reaches (:meth:`into` of the reactions, a small BDD: it reads no reachable
        set), where a preimage of the whole domain would be one of the largest steps."""
        if self._ends is None:
            self._ends = self.back(~self.into(self.enc.moves()))
        return self._ends

    def restrict(self, starts: Bdd) -> None:
        """Keep only the positions reachable from ``starts`` that start an infinite path
        (fair ``EG`` then iterates over far fewer positions: a product's guesses that
        break their obligations are gone before it starts)."""
        seen = frontier = starts & self.domain
        while frontier != self.enc.bdd.false:
            frontier = self.post(frontier) & ~seen
            seen |= frontier
        dead = self.ends & seen  # ``seen`` holds every successor of its positions
        self.domain = seen
        self.domain = self.prune(seen, dead)
        self.fair_sets = [f & self.domain for f in self.fair_sets]
        self._fair = self._targets = None
        self._ends = self.enc.bdd.false
        self._eg.clear()

    # -- steps -------------------------------------------------------------------------

    def into(self, y: Bdd) -> Bdd:
        """What a predecessor of the positions ``y`` leads to: their states (with a
        tableau, each with the obligations a predecessor passed on, as ``el_n``).
        A position's next state is a function of it, so it has a successor in ``y``
        exactly when its state after the reaction (and its ``el``) is in ``into(y)``."""
        enc, t = self.enc, self.tableau
        if t is None:
            return enc.exist(self.local, y)
        return enc.and_exists(y, t.constraint, [*self.local, *t.now])

    def back(self, targets: Bdd) -> Bdd:
        """The positions that lead into ``targets`` (a set :meth:`into` gives)."""
        self.s.tick()
        return self.enc.pre(targets, self.el_to_now) & self.domain

    def pre(self, y: Bdd) -> Bdd:
        """The positions with a successor in ``y``."""
        return self.back(self.into(y))

    def post(self, y: Bdd) -> Bdd:
        """The successors of the positions ``y``."""
        enc, t = self.enc, self.tableau
        states = enc.post(y, self.el_to_next)
        if t is not None:
            states = enc.and_exists(states, t.constraint, t.nxt)
        self.s.tick()
        return states & self.domain

    # -- fixpoints ---------------------------------------------------------------------
    #
    # Every fixpoint works a frontier at a time: a step takes the preimage (or image) of
    # the positions added or removed by the step before, never of the whole iterate.
    # The iterates are large BDDs even where they hold few positions (token lights 32:
    # 150,000 nodes for its 1,331 reachable states, whose bits share little), and on a
    # model whose diameter is its state space a fixpoint takes that many steps: an image
    # of the whole iterate costs a hundred times one of a frontier there.

    def eu(self, a: Bdd, b: Bdd) -> Bdd:
        """``E[a U b]`` on the plain graph: a path through ``a`` to ``b`` (μZ. b ∨ (a ∧
        EX Z)); CTL asks for ``b`` fair itself."""
        return self._eu(a, b)[0]

    def _eu(self, a: Bdd, b: Bdd) -> tuple[Bdd, Bdd]:
        """``E[a U b]`` breadth first backwards from ``b``, and ``EX E[a U b]`` with it:
        the union of the frontiers' preimages, which the search takes anyway."""
        false = self.enc.bdd.false
        z = frontier = b & self.domain
        ex = false
        while frontier != false:
            before = self.pre(frontier)
            ex |= before
            frontier = before & a & ~z
            z |= frontier
        return z, ex

    def prune(self, z: Bdd, dead: Bdd | None = None) -> Bdd:
        """The positions of ``z`` (in the domain) that start an infinite path inside
        ``z`` (``EG`` without fairness, νZ. z ∧ EX Z), given the positions of ``z``
        without a successor in it (``dead``) or not: those dead ends are taken away,
        then, a frontier at a time, the predecessors of the targets (:meth:`into`) that
        lost their last position in ``z`` with them."""
        false = self.enc.bdd.false
        if dead is None:
            dead = z & (self.ends | self.back(self.targets & ~self.into(z)))
        obligations = self.tableau.nxt if self.tableau else ()
        while dead != false:
            z &= ~dead
            hit = self.into(dead)
            left = self.into(z & self.enc.exist(obligations, hit))
            dead = self.back(hit & ~left) & z
        return z

    def eg(self, g: Bdd) -> Bdd:
        """Fair ``EG g``: the positions from which a path stays in ``g`` forever and
        meets every fairness set infinitely often (Emerson–Lei, νZ. g ∧ ⋀ₖ EX E[g U (Z ∧
        Fₖ)]), memoised per ``g``.

        It starts from ``EG g`` without fairness (:meth:`prune`), which holds the fair
        one and has no dead ends, and narrows the iterate ``Z`` after each fairness set,
        with the ``E[Z U Z ∧ Fₖ]`` inside it: each step keeps every position of the fair
        ``EG g``, and a round through the sets that changes nothing leaves only those."""
        out = self._eg.get(g)
        if out is not None:
            return out
        z = self.prune(g & self.domain)
        if any(z & f == self.enc.bdd.false for f in self.fair_sets):
            z = self.enc.bdd.false  # a set that ``g`` never meets: no fair path
        while self.fair_sets and z != self.enc.bdd.false:
            old = z
            for f in self.fair_sets:
                z &= self._eu(z, z & f)[1]
            if z == old:
                break
        self._eg[g] = z
        return z

    # -- evidence ----------------------------------------------------------------------

    def pick(self, u: Bdd) -> Assignment:
        return self.enc.pick(u, self.vars)

    def cube(self, a: Assignment) -> Bdd:
        return self.enc.cube(a)

    def path(self, start: Assignment, goal: Bdd, within: Bdd | None = None,
             min_one: bool = False) -> list[Assignment] | None:
        """A shortest path of positions from ``start`` to a ``goal`` position, every
        position between them in ``within`` (the goal need not be); with ``min_one`` it
        has at least one step. None when there is none."""
        first = self.cube(start)
        if not min_one and first & goal != self.enc.bdd.false:
            return [start]
        false = self.enc.bdd.false
        within = self.domain if within is None else within
        layers = [first]
        seen = false if min_one else first
        here = first
        while True:
            nxt = self.post(here) & ~seen
            hit = nxt & goal
            if hit != false:
                break
            here = nxt & within
            if here == false:
                return None
            seen |= nxt
            layers.append(here)
        out = [self.pick(hit)]
        for layer in reversed(layers[1:]):
            out.append(self.pick(layer & self.pre(self.cube(out[-1]))))
        out.append(start)
        return out[::-1]

    def lasso(self, start: Assignment, g: Bdd) -> tuple[list[Assignment], int]:
        """A fair path from ``start`` (in fair ``EG g``) that stays in ``g`` forever:
        its positions, and where its cycle begins."""
        z = self.eg(g)
        stem = [start]  # ends where the cycle is to begin
        while True:
            anchor = stem[-1]
            here, seq = anchor, []
            for f in self.fair_sets:
                way = self.path(here, z & f, z, min_one=True)
                assert way is not None, "a fair EG position reaches every fairness set"
                seq += way[1:]
                here = seq[-1]
            back = self.path(here, self.cube(anchor), z, min_one=True)
            if back is not None:
                return [*stem, *seq, *back[1:-1]], len(stem) - 1
            if not seq:  # no fairness: one step on, out of a position on no cycle
                seq = [self.pick(self.post(self.cube(anchor)) & z)]
            stem += seq  # no way back: begin the cycle again further down

    def run(self, positions: list[Assignment], loop: int | None) -> tuple[
            list[Assignment], Assignment]:
        """The positions of a run and the state its last reaction leads to (the state at
        ``loop`` for a lasso: checked)."""
        enc = self.enc
        final = enc.target_of(positions[-1])
        if loop is not None:
            at = {n: positions[loop][n] for n in enc.state_vars}
            if final != at:
                raise AssertionError("internal error: the BDD lasso does not close")
        return positions, final
