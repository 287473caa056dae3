"""The modal sampler reads the candidates' positions from the state and only the other rows from the observation
matrices: its outputs equal the observation rows evaluated in full, on an elastic skin and on the fingertip's
Prony skin over the fluid core."""
import jax.numpy as jnp
import numpy as np
import pytest

import ridgedyn
from ridgedyn.config import load_config
from ridgedyn.solvers.modal.setup import _stress_rows
from ridgedyn.solvers.run import build_any_setup, make_runner

pytestmark = pytest.mark.usefixtures("modal_cache")

CASES = {
    "elastic": ("dynamic", {"geometry.n_ridges": 4, "dynamic.duration": 3e-3}),   # 4 of the preset's 20 ridges:
    # the rows are those of any section (set-up 20 -> 9 s)
    "fingertip": ("fingertip", {"geometry.n_ridges": 2, "mesh.contact_spacing": 25e-6, "loading.normal_force": 0.075,
                                "loading.core_mass": 1e-4, "loading.ramp_time": 2e-3, "scan.ramp_time": 1e-3,
                                "dynamic.duration": 4e-3}),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def touching(request):
    """A set-up and its state after 3 ms (loaded, in contact, sliding)."""
    ridgedyn.enable_x64()
    preset, over = CASES[request.param]
    su = build_any_setup(load_config(preset=preset, overrides={"dynamic.solver": "modal", **over}))
    run, S = make_runner(su)
    st = su.system.initial_state()
    while int(st.n) * su.dt < 3e-3:
        st, _ = run(st)
    assert float(jnp.sum(st.fn)) > 0 and su.system.other.shape[0] > 0
    return su, st


def test_the_candidates_positions_are_their_observation_rows(touching):
    """The contact solve's step-end displacements of the candidates are ``obs_q q + obs_f f_E`` of their rows (to
    round-off of the displacement), and the other nodes' clearance the step carries (``pen_other``, the reach
    check's, on a sampled step) is theirs from their own rows; so the penetration is that of every contact node."""
    su, st = touching
    sys, b = su.system, su.basis
    nc = su.sampler.nc
    assert int(st.n) % sys.reach_every == 0           # a sampled state: its step checked the other nodes
    fE = np.asarray(sys.effective_load(st))
    u = b.obs_q[:2 * nc] @ np.asarray(st.q) + b.obs_f[:2 * nc] @ fE
    x, y = sys.candidate_positions(st)
    cand, other = np.asarray(sys.cand), np.asarray(sys.other)
    scale = np.max(np.abs(u))
    assert scale > 1e-7
    assert np.max(np.abs(np.asarray(x) - np.asarray(sys.X0)[cand] - u[:nc][cand])) < 1e-9 * scale
    assert np.max(np.abs(np.asarray(y) - np.asarray(sys.Y0)[cand] - u[nc:][cand])) < 1e-9 * scale
    t = float(st.n) * float(sys.dt)
    X0o = np.asarray(sys.X0)[other]
    ys = float(sys.level(t)) - np.asarray(sys.surface.height(jnp.asarray(X0o - float(sys.scan.position(t)))))
    clear = np.max(np.asarray(sys.Y0)[other] + u[nc:][other] - ys)
    assert -1.0 < clear < 0                           # the others stay clear of the surface
    np.testing.assert_allclose(float(st.pen_other), clear, rtol=1e-9)
    out = su.sampler(sys, st)
    ysc = float(sys.level(t)) - np.asarray(sys.surface.height(x - float(sys.scan.position(t))))
    assert abs(float(out["penetration"]) - max(float(np.max(np.asarray(y) - ysc)), clear, 0.0)) < 1e-15


def test_the_tail_rows_follow_the_displacement_or_the_stress(touching):
    """Pressure, sensor pressure, probes and the core position against the whole observation rows, with the stress
    rows (reactions, probes) on ``g_inf q + sum h`` and ``f_L`` and the others on ``q`` and ``f_E``."""
    su, st = touching
    sys, b, sm = su.system, su.basis, su.sampler
    nc, npr = sm.nc, sm.n_probe
    fE = np.asarray(sys.effective_load(st))
    ou = b.obs_q @ np.asarray(st.q) + b.obs_f @ fE
    sc = np.asarray(sys.stepper.stress_coordinates(st.q, st.hm))
    ou = np.where(_stress_rows(nc, npr), b.obs_q @ sc + b.obs_f @ np.asarray(st.fL), ou)
    i = 2 * nc
    ov = b.obs_q[i:i + 4] @ np.asarray(st.v) + b.obs_f[i:i + 4] @ np.asarray(st.dfE)
    out = sm(sys, st)
    sig = ou[i + 4:i + 4 + 3 * npr].reshape(npr, 3)
    preact = ou[i + 2] + float(sm.beta) * ov[2] + float(sm.alpha) * ov[3]
    np.testing.assert_allclose(float(out["base_sensor_pressure"]), preact / float(sm.patch_area), rtol=1e-10)
    for k, c in (("probe_sxx", 0), ("probe_syy", 1), ("probe_sxy", 2)):
        np.testing.assert_allclose(np.asarray(out[k]), sig[:, c], rtol=1e-10, atol=1e-10 * np.max(np.abs(sig)))
    np.testing.assert_allclose(float(out["core_position"]), ou[-1], rtol=1e-10, atol=1e-18)
    if sys.fluid is None:
        react = ou[i] + float(sm.beta) * ov[0] + float(sm.alpha) * ov[1]
        np.testing.assert_allclose(float(out["pressure"]), react / float(sm.area), rtol=1e-10)
