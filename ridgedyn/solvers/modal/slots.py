"""The contact solve over the touching candidates only: a fixed number of slots (``dynamic.modal_contact_slots``).

The active-set Jacobian of :mod:`ridgedyn.solvers.modal.contact` has identity rows for every separated node.
Order the candidates as those held in ``M`` slots, ``P``, and the others, ``O``, every one of which is separated
with zero force; then

    J = [[J_PP, J_PO], [0, I]],      R_O = 0,      so      dz_O = 0,   dz_P = J_PP^-1 R_P,

and the Newton iteration on ``P`` alone, with the step operator ``W_PP`` (2M, 2M), is the iteration on every
candidate. A step is a few passes of: solve the contact problem on the slots (:func:`contact.solve`, its carried
inverse now ``(2M, 2M)``); compute every candidate's displacement from the slots' forces (one product with
``W``, or the caller's factored one over rows carried with the slots, :class:`SlotLoad`); admit the nodes of ``O`` that penetrate into free slots, and solve again. A slot is free
when it is empty or its node is separated, with zero force, in the carried inverse's pattern too (its rows are
identity rows there), so that giving it to a new node changes only the slot's two *columns* of ``J_PP``: a
rank-two Woodbury update of the carried inverse per node (:func:`fold_cols`). A node keeps its slot while it
touches and after, until the slot is needed: contact patches that breathe do not churn the slots.

An empty slot holds a dummy node: zero rows and columns of ``W_PP``, far below the surface, no friction, so its
rows are identity rows and its forces stay zero. On a large contact band most candidates never touch at once
(the fingertip preset: 300-375 of 860 in the first 50 ms), and every dense product and Woodbury pass of the solve
scales as ``M^2`` instead of ``n^2``. More touching nodes than slots is not a plausible answer: the solve then
reports an infinite residual, which stops the step; :func:`ridgedyn.solvers.run.run_dynamic` then takes the
state at the start of that chunk onto 1.25x the slots (:func:`grow`, exact; at most every candidate) and runs the
chunk again, with a :class:`ContactSlotsWarning` naming ``dynamic.modal_contact_slots``.
"""
from __future__ import annotations

import dataclasses
from typing import Callable, NamedTuple

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ridgedyn.physics.contact import SEPARATED, FrictionLaw
from ridgedyn.solvers.modal import contact, dense, jacobian, woodbury


class ContactSlotsWarning(UserWarning):
    """A run outgrew its contact slots (``dynamic.modal_contact_slots``) and repeated a chunk on more."""


def outgrown(system, state) -> bool:
    """Whether a modal run stopped at ``state`` because more nodes touched than its slots hold (an infinite
    residual of a slotted solve; :func:`ridgedyn.solvers.run.run_dynamic` then repeats the chunk on more slots)."""
    return bool(getattr(system, "slotted", False)) and not np.isfinite(float(state.resid))


def _block_index(M: int, M2: int, blocks: int) -> np.ndarray:
    """Where the entries of an axis of ``blocks`` slot-ordered blocks of length ``M`` go on ``M2 >= M`` slots."""
    i = np.arange(blocks * M)
    return (i // M) * M2 + i % M


def grow_factor(factor, n: int, M2: int):
    """The carried slot state ``factor`` (:func:`initial_factor`'s layout) on ``M2`` slots, the added ones empty.

    An empty slot's unknowns are separated with zero ``W_PP`` rows and columns: the Jacobian on ``M2`` slots is
    the old one with identity rows and columns inserted, so its inverse is the old inverse with the same identity
    rows and columns, exactly. The added slots' load rows are zero, as an empty slot's are.
    """
    Ji, pat, slope, slot, Wpp, rows = factor
    M = slot.shape[0]
    if M2 < M:
        raise ValueError(f"slots can only grow: {M} -> {M2}")
    Ji2, pat2, slope2, slot2, Wpp2, rows2 = initial_factor(n, M2, Ji.dtype, rows.shape[1])
    i2, i3 = jnp.asarray(_block_index(M, M2, 2)), jnp.asarray(_block_index(M, M2, 3))
    return (Ji2.at[i2[:, None], i2[None, :]].set(Ji), pat2.at[i3].set(pat), slope2.at[i2].set(slope),
            slot2.at[:M].set(slot), Wpp2.at[i2[:, None], i2[None, :]].set(Wpp), rows2.at[i2].set(rows))


#: a solve that outgrows its slots goes on with this many times more (at most every candidate). The solve's cost
#: goes as the square of the slots, so the growth is modest: on the fingertip preset a step on 645 slots cost 1.5x
#: one on 430 (docs/theory/modal.md), and a growth costs only the repeated chunk
SLOTS_GROWTH = 1.25


def grown_slots(M: int, n: int) -> int:
    """The slots a solve on ``M`` of ``n`` candidates grows to when it overflows: :data:`SLOTS_GROWTH` times
    as many, at most ``n``."""
    return min(n, int(np.ceil(SLOTS_GROWTH * M)))


def grow(system, state):
    """``(system, state)`` of a slotted modal system on :func:`grown_slots` slots, the state's slot factor carried
    over exactly (:func:`grow_factor`); on every candidate, the solve over all of them (its first step then
    factorises the contact Jacobian afresh, as a run's first touch does)."""
    n = system.n_cand
    M2 = grown_slots(system.slots, n)
    fields = lambda a: (a.jinv, a.pattern, a.slope, a.slot, a.wslot, a.lslot)  # noqa: E731
    if M2 < n:
        factor = grow_factor(fields(state), n, M2)
    else:
        factor = (*contact.initial_factor(system.W, state.jinv.dtype), jnp.zeros(0, jnp.int32), jnp.zeros((0, 0)),
                  jnp.zeros((0, 0)))
    state = eqx.tree_at(fields, state, factor)
    return dataclasses.replace(system, slots=M2), state


#: passes (solve on the slots, admit the candidates that penetrate) a step at most; a step that still has a
#: penetrating node outside the slots after them reports an infinite residual, as an overflow does
MAX_PASSES = 8


def initial_factor(n: int, M: int, dtype=jnp.float64, width: int = 0):
    """The carried state of empty slots: ``(Jinv (2M, 2M), pattern (3M,), slopes (2M,), slot (M,), W_PP (2M, 2M),
    rows (2M, width))``, ``rows`` the load rows of :class:`SlotLoad` (``width`` 0 without one); a slot holding ``n``
    is empty."""
    W = jnp.zeros((2 * M, 2 * M))
    return (*contact.initial_factor(W, dtype), jnp.full(M, n, jnp.int32), W, jnp.zeros((2 * M, width)))


def fold_cols(Ji, C, idx):
    """The inverse after columns ``idx`` (r,) of the matrix change by ``C`` (2M, r) (Woodbury), in ``Ji``'s precision.

    ``J1 = J0 + C E^T`` with ``E`` the columns ``idx`` of the identity:
    ``J1^-1 = J0^-1 - (J0^-1 C) (I + E^T J0^-1 C)^-1 E^T J0^-1``. A zero column of ``C`` is a padded slot.
    """
    Y = Ji @ C.astype(Ji.dtype)
    X = dense.small_solve(jnp.eye(idx.shape[0], dtype=Ji.dtype) + Y[idx], Ji[idx])
    return woodbury.subtract_outer(Ji, Y, X)


def _unknowns(slot, n):
    """The slots' unknowns (2M,) as candidate unknowns: tangential ``i``, normal ``n + i``; ``2n`` (out of range:
    gathered as zero, scattered nowhere) for both unknowns of an empty slot, whose ``slot`` is ``n``, the index of
    candidate 0's normal unknown."""
    real = slot < n
    return jnp.concatenate([jnp.where(real, slot, 2 * n), jnp.where(real, slot + n, 2 * n)])


def slot_operator(W, slot):
    """``W_PP`` (2M, 2M): the step operator ``W`` (2n, 2n) between the unknowns of the candidates in ``slot`` (M,),
    zero rows and columns for an empty slot (``n``).

    One two-index gather: a row gather followed by a column gather made XLA keep the carried ``W_PP`` column-major
    and convert it back on every pass (8.5 MB at 516 slots, 1.4 ms).
    """
    n = W.shape[0] // 2
    idx = _unknowns(slot, n)
    ok = idx < 2 * n
    i = jnp.minimum(idx, 2 * n - 1)
    return jnp.where(ok[:, None] & ok[None, :], W[i[:, None], i[None, :]], 0.0)


def _column_change(W_old, W_new, pat, slope, changed):
    """``J(W_new) - J(W_old)`` (2M, 2M) of the pattern ``pat`` and slopes ``slope`` (slot order), nonzero only in the
    columns of the slots ``changed`` (M,) bool, whose own rows are identity rows (their nodes separated)."""
    M = changed.shape[0]
    stick, active = pat[:M], pat[M:2 * M]
    sg = jnp.concatenate([jnp.ones(M), -jnp.ones(M)])
    cols = jnp.concatenate([changed, changed])
    dWs = jnp.where(cols[None, :], W_new - W_old, 0.0) * sg[None, :]
    rt, rn = jacobian.row_scales(W_old)
    Ct = jnp.where(stick[:, None], rt[:, None] * dWs[:M], 0.0)
    Cn = jnp.where(active[:, None], -rn[:, None] * (dWs[M:] + slope[M:, None] * dWs[:M]), 0.0)
    return jnp.concatenate([Ct, Cn])


class SlotLoad(NamedTuple):
    """The step operator ``W`` in a factored form over rows carried per slot unknown, for :func:`solve`.

    The caller (the modal system: its residual flexibility ``G`` and mode rows) gives ``W f`` for forces on the
    slots' unknowns only, from the rows of those unknowns. The rows are carried with the slots (the factor's last
    element) and rebuilt when the slots change, so that a pass's product reads ``2M`` rows, not a matrix over every
    candidate; on the fingertip preset (430 slots, 1722 loads) 13 MB instead of 24.

    Attributes
    ----------
    rows : callable, ``idx (2M,) int -> (2M, k)``: the rows of the candidate unknowns ``idx`` (``2n``, an empty
        slot's, gives a zero row).
    product : callable, ``(fP (2M,), rows (2M, k)) -> (W f (2n,), aux)``: every candidate's displacement change
        under the slots' forces ``fP`` (slot order, ``(Ft, -Fn)``; ``f`` their candidate-order vector), and
        by-products the caller reuses.
    """

    rows: Callable
    product: Callable


def solve(W, u_free, X0, Y0, x_prev, level, shift, dshift, height, law: FrictionLaw, mu, ft0, fn0,
          factor, tol: float, max_iter: int, load: SlotLoad | None = None):
    """:func:`ridgedyn.solvers.modal.contact.solve` for every candidate, computed on the slots.

    The arguments and returns are :func:`contact.solve`'s (candidate order, ``n`` candidates), except ``factor``:
    ``(Jinv (2M, 2M), pattern (3M,), slopes (2M,), slot (M,) int, W_PP (2M, 2M), rows (2M, k))`` in slot order
    (start: :func:`initial_factor`); ``W_PP`` is carried so that a step without a new node gathers nothing from
    ``W``, and ``rows`` are ``load``'s rows of the slots' unknowns (``k = 0`` without ``load``).
    ``resid`` is the slots' solve's residual, or infinite when a node outside the slots still penetrates at the
    end (more nodes touching than there are slots, or :data:`MAX_PASSES` spent). ``iters`` and ``n_lu``
    add up the passes'.

    ``load``, optional: a :class:`SlotLoad`, the pass's product with ``W`` in its factored form over the carried
    rows, with by-products ``aux`` the caller reuses; returned last, ``aux`` of the final forces (``None`` without
    ``load``: then ``W f`` is the dense product).
    """
    n = X0.shape[0]
    M = factor[3].shape[0]
    far = jnp.min(Y0) - 1.0   # an empty slot's height (m): a metre below the skin, never touching

    def at(a, index):
        """``a`` (per candidate or per unknown) at ``index``, 0 where it names an empty slot."""
        return jnp.take(a, index, mode="fill", fill_value=0.0)

    def law_at(slot):
        """The friction law on the slots: a per-candidate reference force (the sub-linear law's ``p0`` times each
        node's area) taken at them, 1 N on an empty slot, which carries no force."""
        if jnp.ndim(law.reference_force) == 0:
            return law
        f0 = jnp.take(law.reference_force, slot, mode="fill", fill_value=1.0)
        return eqx.tree_at(lambda a: a.reference_force, law, f0)

    def pass_(c):
        k, slot, (Wpp, rows), (Ji, pat, slope), ftP, fnP, _, _, it, nlu, _ = c
        idx = _unknowns(slot, n)
        real = slot < n
        ftP, fnP, _, _, stP, resP, itP, luP, (Ji, pat, slope) = contact.solve(
            Wpp, at(u_free, idx), at(X0, slot), jnp.where(real, at(Y0, slot), far), at(x_prev, slot), level, shift, dshift, height,
            law_at(slot), at(mu, slot), ftP, fnP, (Ji, pat, slope), tol, max_iter)
        # every candidate's displacement: one product with W of the slots' forces (Ft, -Fn)
        du, aux = apply_W(jnp.concatenate([ftP, -fnP]), idx, rows)
        u = u_free + du
        gap = level - height(X0 + u[:n] - shift) - (Y0 + u[n:])
        held = jnp.zeros(n, bool).at[slot].set(True, mode="drop")
        enter = ~held & (gap < 0)
        # admit them, the deepest first: into empty slots first, then those of nodes separated in both the solve and
        # the inverse's pattern. Those that do not fit wait for the next pass (the admitted ones' forces may lift them)
        free = ~real | (~pat[M:2 * M] & (stP == SEPARATED))
        n_in, n_free = jnp.sum(enter), jnp.sum(free)
        order = jnp.argsort(jnp.where(real, jnp.where(free, 1, 2), 0), stable=True)
        take = jnp.arange(M) < jnp.minimum(n_in, n_free)
        entering = jnp.argsort(jnp.where(enter, gap, jnp.inf))[:M].astype(slot.dtype)
        new = slot.at[order].set(jnp.where(take, entering, slot[order]))
        changed = new != slot

        def admit(a):
            (Wpp, _), Ji, pat, slope, ftP, fnP = a
            Wnew = slot_operator(W, new)
            rows_new = load.rows(_unknowns(new, n)) if load is not None else rows
            C = _column_change(Wpp, Wnew, pat, slope, changed)

            def block(b):
                Ji, todo = b
                cidx = jnp.nonzero(todo, size=woodbury.MAX_RANK, fill_value=0)[0]
                use = jnp.arange(woodbury.MAX_RANK) < jnp.sum(todo)
                return (fold_cols(Ji, jnp.where(use[None, :], C[:, cidx], 0.0), cidx),
                        todo & ~jnp.zeros(2 * M, bool).at[cidx].max(use))

            Ji, _ = jax.lax.while_loop(lambda b: jnp.any(b[1]), block, (Ji, jnp.concatenate([changed, changed])))
            return (Wnew, rows_new), Ji, pat, slope, jnp.where(changed, 0.0, ftP), jnp.where(changed, 0.0, fnP)

        ops, Ji, pat, slope, ftP2, fnP2 = dense.when(jnp.any(changed), admit, ((Wpp, rows), Ji, pat, slope, ftP, fnP))
        resid = jnp.where(n_in > 0, jnp.inf, resP)   # final only if nothing is left to admit
        full = lambda a, base: base.at[slot].set(a, mode="drop")  # noqa: E731  (this pass's solution)
        out = (full(ftP, jnp.zeros(n)), full(fnP, jnp.zeros(n)), u, full(stP, jnp.full(n, SEPARATED, stP.dtype)), resid, aux)
        return k + 1, new, ops, (Ji, pat, slope), ftP2, fnP2, out, jnp.any(enter), it + itP, nlu + luP, n_free == 0

    def more(c):
        k, pending, full = c[0], c[7], c[10]
        return (k == 0) | ((k < MAX_PASSES) & pending & ~full)

    def apply_W(fP, idx, rows):
        """``(W f, aux)`` for the slots' forces ``fP`` (2M,) on their unknowns ``idx``."""
        if load is None:
            return W @ jnp.zeros(2 * n).at[idx].set(fP, mode="drop"), None
        return load.product(fP, rows)

    Ji, pat, slope, slot, Wpp, rows = factor
    aux0 = jax.tree_util.tree_map(lambda a: jnp.zeros(a.shape, a.dtype),
                                  jax.eval_shape(apply_W, jnp.zeros(2 * M), _unknowns(slot, n), rows)[1])
    zero_out = (jnp.zeros(n), jnp.zeros(n), u_free, jnp.full(n, SEPARATED, jnp.int32), jnp.asarray(0.0), aux0)
    c0 = (jnp.asarray(0), slot, (Wpp, rows), (Ji, pat, slope), at(ft0, slot), at(fn0, slot), zero_out, jnp.asarray(True), jnp.asarray(0), jnp.asarray(0, jnp.int32), jnp.asarray(False))
    _, slot, (Wpp, rows), (Ji, pat, slope), _, _, (ft, fn, u, state, resid, aux), _, iters, n_lu, _ = jax.lax.while_loop(
        more, pass_, c0)
    return ft, fn, u[:n], u[n:], state, resid, iters, n_lu, (Ji, pat, slope, slot, Wpp, rows), aux
