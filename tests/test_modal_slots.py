"""The contact solve on slots (:mod:`ridgedyn.solvers.modal.slots`): the same answer as the solve over every
candidate, a carried inverse that stays the inverse of the slots' Jacobian through admissions and evictions, and
a refusal, not an answer, when more nodes touch than there are slots."""
import re

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.physics.contact import SEPARATED, FrictionLaw
from ridgedyn.solvers.modal import contact, jacobian, slots
from ridgedyn.solvers.run import build_any_setup, run_dynamic
from test_modal_contact import _problem

LAW = FrictionLaw(mu_static=0.5, mu_kinetic=0.3)
#: compiled once per shape (the eager loops compile each of their bodies on every call)
full_solve, slot_solve = eqx.filter_jit(contact.solve), eqx.filter_jit(slots.solve)


def _slot_jacobian_error(W, factor, n):
    """``max |J_inv J - I|`` of the carried inverse and the Jacobian of its pattern over the slots."""
    Ji, pat, slope, slot, Wpp, _ = factor
    M = slot.shape[0]
    idx = np.asarray(slots._unknowns(slot, n))
    Wd = np.pad(np.asarray(W), (0, 1))                                 # index 2n: an empty slot's zero row
    assert np.array_equal(np.asarray(Wpp), Wd[np.ix_(idx, idx)])       # the carried W_PP is the slots' W
    J = jacobian.jacobian_rows(Wpp, *jacobian.row_scales(Wpp), jnp.arange(2 * M), pat[:M], pat[M:2 * M], slope[:M],
                              slope[M:])
    return float(jnp.max(jnp.abs(Ji @ J - jnp.eye(2 * M))))


def test_an_empty_slot_names_no_candidate_unknown():
    """Both unknowns of an empty slot (``slot == n``) are out of range (2n): gathered as zero, scattered nowhere. Its
    tangential unknown once read ``n``, candidate 0's normal unknown, which a scatter of the slots' forces then wrote
    twice (the empty slot's zero and candidate 0's normal force), in an order XLA does not define."""
    idx = np.asarray(slots._unknowns(jnp.asarray([0, 5, 3, 5]), 5))
    assert idx.tolist() == [0, 10, 3, 10, 5, 10, 8, 10]


@pytest.mark.parametrize("n,M,lower", [(40, 36, 0.0), (40, 38, 0.0), (40, 26, 1.2e-6)])
def test_the_slots_give_the_solve_over_every_candidate(n, M, lower):
    """From empty slots on a sloped plane, with nodes admitted over two passes ((40, 38): a node lifted by no
    force in the first pass is pressed down by its neighbours' in the second)."""
    W, u_free, X0, Y0 = _problem(n)
    args = (W, u_free, X0, Y0 - lower, X0, 0.0, 0.0, 0.0, lambda xi: 2e-3 * xi, LAW, jnp.full(n, 0.5))
    a = full_solve(*args, jnp.zeros(n), jnp.zeros(n), contact.initial_factor(W), 1e-13, 50)
    b = slot_solve(*args, jnp.zeros(n), jnp.zeros(n), slots.initial_factor(n, M), 1e-13, 50)
    scale = float(jnp.max(a[1]))
    assert M - 5 <= int(jnp.sum(a[4] != SEPARATED)) <= M - 2       # 34, 34, 23 touch: the slots are nearly full
    for x, y in zip(a[:2], b[:2]):
        assert float(jnp.max(jnp.abs(x - y))) < 1e-12 * scale          # measured 4e-14 of 2-4 N
    for x, y in zip(a[2:4], b[2:4]):
        assert float(jnp.max(jnp.abs(x - y))) < 1e-18                  # m; measured 7e-21
    assert bool(jnp.all(a[4] == b[4])) and float(b[5]) < 1e-13 * float(jnp.sum(a[1]))
    assert _slot_jacobian_error(W, b[8], n) < 1e-12                    # measured 1e-15


def _moving_bump(n, M, steps, grow_at=None):
    """A bump sliding along ``n`` nodes over ``steps`` steps (from 0.2 to 0.8 mm), solved on every candidate and on ``M``
    slots, warm-started alike; the slots grown (:func:`slots.grow_factor`) before step ``grow_at``, their inverse then
    as exact as before. Yields ``(full answer, slots' answer)`` of each step, whose forces and states agree."""
    W, _, X0, Y0 = _problem(n, seed=4)
    height = lambda xi: 4e-6 * jnp.exp(-(xi / 0.1e-3) ** 2)           # noqa: E731  (m)
    fa, fb = contact.initial_factor(W), slots.initial_factor(n, M)
    za = zb = (jnp.zeros(n), jnp.zeros(n))
    xa = xb = X0
    for k, s in enumerate(np.linspace(0.2e-3, 0.8e-3, steps)):
        if k == grow_at:
            before, held = _slot_jacobian_error(W, fb, n), fb[3].shape[0]
            fb = slots.grow_factor(fb, n, slots.grown_slots(held, n))
            assert int(jnp.sum(fb[3] < n)) <= held                     # the added slots are empty
            assert _slot_jacobian_error(W, fb, n) <= max(before, 1e-15) * 1.0001
        common = (W, jnp.zeros(2 * n), X0, Y0)
        tail = (3.5e-6, s, 0.05e-3, height, LAW, jnp.full(n, 0.5))
        a = full_solve(*common, xa, *tail, *za, fa, 1e-13, 50)
        b = slot_solve(*common, xb, *tail, *zb, fb, 1e-13, 50)
        fa, fb, za, zb = a[8], b[8], a[:2], b[:2]
        xa, xb = X0 + a[2], X0 + b[2]
        scale = float(jnp.max(a[1]))
        assert float(jnp.max(jnp.abs(a[0] - b[0]))) < 1e-11 * scale and float(jnp.max(jnp.abs(a[1] - b[1]))) < 1e-11 * scale
        assert bool(jnp.all(a[4] == b[4]))
        yield a, b
    assert _slot_jacobian_error(W, fb, n) < 1e-12


def test_a_moving_contact_evicts_separated_nodes_and_keeps_the_answer():
    """A bump sliding along 40 nodes in 12 steps (a patch of 7-9 nodes moving by 2-3 nodes a step) on 12 slots:
    nodes that have left are evicted for the ones arriving; every step's forces are those of the solve over every
    candidate, warm-started alike, and the carried inverse stays the inverse of the slots' Jacobian."""
    n, M = 40, 12
    held = set()
    evicted = 0
    for a, b in _moving_bump(n, M, 12):
        assert 0 < int(jnp.sum(a[4] != SEPARATED)) <= M
        now = {int(i) for i in np.asarray(b[8][3]) if i < n}
        evicted += len(held - now)
        held = now
    assert evicted >= 10                                               # the slots turned over


def test_more_touching_nodes_than_slots_is_an_infinite_residual():
    n, M = 40, 20
    W, u_free, X0, Y0 = _problem(n)
    args = (W, u_free, X0, Y0 - 1.2e-6, X0, 0.0, 0.0, 0.0, lambda xi: 2e-3 * xi, LAW, jnp.full(n, 0.5))
    a = full_solve(*args, jnp.zeros(n), jnp.zeros(n), contact.initial_factor(W), 1e-13, 50)
    assert int(jnp.sum(a[4] != SEPARATED)) > M
    b = slot_solve(*args, jnp.zeros(n), jnp.zeros(n), slots.initial_factor(n, M), 1e-13, 50)
    assert not np.isfinite(float(b[5]))


def _section(**over):
    """Two ridges of the fingertip on a 25 um contact band: the preset's physics at a test's size."""
    return load_config(preset="fingertip", overrides={"geometry.n_ridges": 2, "mesh.contact_spacing": 25e-6,
                                                      "loading.normal_force": 0.075, "loading.core_mass": 1e-4,
                                                      "loading.ramp_time": 2e-3, "scan.ramp_time": 1e-3,
                                                      "dynamic.duration": 6e-3, **over})


@pytest.fixture(scope="module")
def every_candidate():
    return run_dynamic(_section(**{"dynamic.modal_contact_slots": 1.0}), progress=False)


def test_a_run_on_slots_is_the_run_on_every_candidate(every_candidate):
    """The fingertip's physics (Prony skin, fluid core, force control, Coulomb friction) through the load ramp,
    the first touch and the scan's start: the same forces and pressure on 75 % of the candidates (the preset's) as on all."""
    full = every_candidate
    cfg = _section()
    assert build_any_setup(cfg).system.slotted
    part = run_dynamic(cfg, progress=False)
    for key, atol in (("normal_force", 1e-9), ("friction_force", 1e-9), ("pressure", 1e-4)):
        a, b = np.asarray(full[key]), np.asarray(part[key])
        assert np.max(np.abs(a - b)) < atol, (key, np.max(np.abs(a - b)))
    assert float(np.max(full["normal_force"])) > 0.05
    assert np.array_equal(np.asarray(full["contact_state"]), np.asarray(part["contact_state"]))


def test_the_sub_linear_law_on_slots_is_the_law_on_every_candidate():
    """The sub-linear law's reference force is per candidate (``p0`` times each node's area); on slots it must be
    taken at the slots' candidates. It was not, and a slotted run with ``friction.pressure_exponent < 1`` stopped
    with a shape error (the fingerprint study's sub-linear rows)."""
    over = {"friction.pressure_exponent": 0.6, "dynamic.duration": 4e-3}
    cfg = _section(**over)
    su = build_any_setup(cfg)
    assert su.system.slotted and np.ndim(su.system.law.reference_force) == 1
    part = run_dynamic(cfg, setup=su, progress=False)
    full = run_dynamic(_section(**over, **{"dynamic.modal_contact_slots": 1.0}), progress=False)
    assert float(np.max(full["normal_force"])) > 0.05
    for key, atol in (("normal_force", 1e-9), ("friction_force", 1e-9), ("pressure", 1e-4)):
        a, b = np.asarray(full[key]), np.asarray(part[key])
        assert np.max(np.abs(a - b)) < atol, (key, np.max(np.abs(a - b)))


def test_grown_slots_carry_the_inverse_exactly():
    """Slots grown mid-run (12 -> 15, the added ones empty): the carried ``W_PP`` and inverse are exactly those of
    the grown slots, and the next steps give the every-candidate forces on them."""
    n, M = 40, 12
    assert slots.grown_slots(M, n) == 15 and slots.grown_slots(36, n) == n
    sizes = [int(b[8][3].shape[0]) for _, b in _moving_bump(n, M, 8, grow_at=4)]
    assert sizes == [12] * 4 + [15] * 4
    fb = slots.initial_factor(n, M)
    with pytest.raises(ValueError, match="only grow"):
        slots.grow_factor(fb, n, 10)


def test_a_run_that_outgrows_its_slots_goes_on_with_more(every_candidate):
    """On 20 % of the candidates the first touch overflows the slots: the chunk where it did runs again on 1.25x as
    many (the warning names the key and both counts), as often as needed, and the run is the run on every
    candidate; given its own set-up, likewise."""
    cfg = _section(**{"dynamic.modal_contact_slots": 0.2})
    n = build_any_setup(cfg).system.n_cand
    with pytest.warns(slots.ContactSlotsWarning, match=r"slots of dynamic\.modal_contact_slots = 0\.2 hold") as rec:
        ds = run_dynamic(cfg, progress=False)
    counts = [tuple(int(v) for v in re.search(r"than the (\d+) slots.* again on (\d+)", str(w.message)).groups())
              for w in rec.list]
    assert counts and counts[0][0] == int(np.ceil(0.2 * n))
    for (a, b), nxt in zip(counts, counts[1:] + [None]):
        assert b == slots.grown_slots(a, n) and (nxt is None or nxt[0] == b)
    assert int(ds.attrs["complete"]) == 1 and int(ds.attrs["contact_slots"]) == counts[-1][1]
    for key, atol in (("normal_force", 1e-9), ("friction_force", 1e-9), ("pressure", 1e-4)):
        assert np.max(np.abs(np.asarray(ds[key]) - np.asarray(every_candidate[key]))) < atol, key
    with pytest.warns(slots.ContactSlotsWarning):
        own = run_dynamic(cfg, setup=build_any_setup(cfg), progress=False)
    assert np.max(np.abs(np.asarray(own["normal_force"]) - np.asarray(ds["normal_force"]))) < 1e-12


def test_a_run_on_grown_slots_resumes_from_its_checkpoint(every_candidate, tmp_path, monkeypatch):
    """Interrupted after the slots grew (5 -> 7 at 1 ms; chunks of 0.5 ms, the signal after the fourth), the
    checkpoint holds the grown state, and the resumed run goes on on it, grows again (7 -> 9 at 3 ms) and finishes
    with the every-candidate answer."""
    from ridgedyn.errors import RunInterrupted
    from ridgedyn.solvers.checkpoint import checkpoint_extra
    from ridgedyn.solvers.run import TEST_SIGNAL_ENV
    cfg = _section(**{"dynamic.modal_contact_slots": 0.2, "dynamic.chunk_samples": 10})
    ck = tmp_path / "run.ckpt.npz"
    monkeypatch.setenv(TEST_SIGNAL_ENV, "4")
    with pytest.warns(slots.ContactSlotsWarning), pytest.raises(RunInterrupted):
        run_dynamic(cfg, progress=False, checkpoint_path=ck)
    assert checkpoint_extra(ck) == {"contact_slots": 7}
    monkeypatch.delenv(TEST_SIGNAL_ENV)
    with pytest.warns(slots.ContactSlotsWarning, match="the 7 slots"):       # and grows them again, at 3 ms
        ds = run_dynamic(cfg, progress=False, checkpoint_path=ck, resume=True)
    assert int(ds.attrs["complete"]) == 1 and int(ds.attrs["contact_slots"]) == 9
    for key, atol in (("normal_force", 1e-9), ("friction_force", 1e-9), ("pressure", 1e-4)):
        assert np.max(np.abs(np.asarray(ds[key]) - np.asarray(every_candidate[key]))) < atol, key


def test_the_slots_load_product_is_the_step_operator():
    """``Phi_c (b1 * Phi_L^T f) + gamma (G f)_c`` less the fluid's rank-one term, from the rows carried with the slots
    (``slot_rows``), is ``W f`` on the fingertip's physics (Prony skin: gamma != 1, fluid core, force control) for
    forces on some slots, empty ones among them; its by-products are ``G f`` and ``Phi_L^T f`` of the load vector."""
    sysm = build_any_setup(_section()).system
    assert sysm.fluid is not None and sysm.force_mode and sysm.creep.gamma != 1.0
    n = sysm.n_cand
    n2 = 2 * n
    rng = np.random.default_rng(3)
    real = n - 4
    slot = jnp.asarray(np.concatenate([rng.choice(n, real, replace=False), [n] * 5]).astype(np.int32))   # 5 empty
    idx = slots._unknowns(slot, n)
    fP = jnp.asarray(rng.normal(size=idx.shape[0]))
    u, (Gf, g) = sysm.slot_product(fP, sysm.slot_rows(idx))
    fc = jnp.zeros(n2).at[idx].set(fP, mode="drop")
    assert float(jnp.max(jnp.abs(fc))) > 0 and int(jnp.sum(fc != 0)) == 2 * real
    ref = sysm.W @ fc
    assert float(jnp.max(jnp.abs(u - ref))) < 1e-12 * float(jnp.max(jnp.abs(ref)))
    f = jnp.concatenate([fc, jnp.zeros(sysm.G.shape[0] - n2)])
    np.testing.assert_allclose(np.asarray(Gf), np.asarray(sysm.G @ f), rtol=0, atol=1e-14 * float(jnp.max(jnp.abs(Gf))))
    np.testing.assert_allclose(np.asarray(g), np.asarray(sysm.phi_Lt @ f), rtol=0, atol=1e-14 * float(jnp.max(jnp.abs(g))))


def test_the_carried_load_rows_are_the_slots_rows():
    """Through the first touch, on slots admitting nodes, the load rows carried in the state are exactly
    ``slot_rows`` of the slots then held, and ``W_PP`` the slots' ``W``. (Stale rows after a growth would show in
    the forces of the growth tests above, which equal the every-candidate run's.)"""
    from ridgedyn.solvers.run import make_runner
    su = build_any_setup(_section(**{"dynamic.modal_contact_slots": 0.2, "dynamic.chunk_samples": 10}))
    sysm = su.system
    runner, _ = make_runner(su)
    st = sysm.initial_state()
    held = []
    for k in range(2):                         # to 1 ms, before the slots overflow
        st, _ = runner(st)
        assert not slots.outgrown(sysm, st)
        idx = slots._unknowns(st.slot, sysm.n_cand)
        held.append(int(jnp.sum(st.slot < sysm.n_cand)))
        np.testing.assert_array_equal(np.asarray(st.lslot), np.asarray(sysm.slot_rows(idx)))
        np.testing.assert_array_equal(np.asarray(st.wslot), np.asarray(slots.slot_operator(sysm.W, st.slot)))
    assert held[-1] > 0 and float(jnp.max(jnp.abs(st.lslot))) > 0     # nodes admitted: real rows carried
