"""The modal contact solve's damped Newton iteration on a contact that the undamped one cannot finish.

Summits refined three times (contact nodes 6.2 um apart on flat 198 um crests) start with part of each
crest inside a random surface: on the first step a few hundred nodes are pushed out at once and the
skin rebounds, so the contact set changes by hundreds of nodes from step to step. Measured on the
20-ridge mesh (73 210 DOFs, 820 candidates), the undamped active-set Newton iteration cycled between
patterns on steps 2 and 7-9 and stopped at ``dynamic.modal_max_iter`` with a residual of 0.2-0.7 % of
the load (also with 300 iterations); with the line search on ``|R|^2`` every step converged to 1e-14 N
in at most 8 iterations. The six-ridge mesh below (refined within 150 um of each summit, modes to 10 kHz)
reproduces it: undamped, the run is refused as a numerical failure at step 8 (t = 50 us).
"""
import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.physics.contact import SEPARATED, STICK
from ridgedyn.solvers.modal import contact
from ridgedyn.solvers.run import run_dynamic

OVERRIDES = {"surface.kind": "random", "scan.velocity": 0.02, "geometry.n_ridges": 6,
             "mesh.tip_refinement": 3, "mesh.tip_refinement_radius": 150e-6, "dynamic.modal_cutoff": 1e4,
             "dynamic.duration": 6e-4, "loading.ramp_time": 1e-3, "scan.ramp_time": 5e-4, "dynamic.solver": "modal"}


CONFIG = load_config(preset="dynamic", overrides=OVERRIDES)


@pytest.fixture(scope="module")
def refined_run():
    return run_dynamic(CONFIG, progress=False)


def test_the_line_search_is_on():
    assert contact.LINE_SEARCH_HALVINGS >= 1 and 0 < contact.ARMIJO < 0.5


def test_a_sudden_overlap_of_refined_summits_converges_on_every_step(refined_run):
    ds = refined_run
    touching = (ds.contact_state.values != SEPARATED).sum(axis=1)
    assert touching.max() > 100                                    # the hard case: a mass overlap, not a gentle touch
    assert ds.attrs["complete"] == 1
    # every sampled contact solve converged to its tolerance (1e-10 of the total normal force) before
    # dynamic.modal_max_iter; the undamped iteration ends this run unconverged at 1e-3 of the load
    fn = ds.normal_force.values
    assert np.all(ds.solver_residual.values <= CONFIG.dynamic.modal_tol * fn * (1 + 1e-9))
    assert int(ds.solver_iterations.max()) < CONFIG.dynamic.modal_max_iter
    # the sample at t = 0 is the rest state, inside the surface (the overlap the first step removes);
    # after it the position-level contact leaves no node inside beyond round-off
    pen = ds.penetration.values
    assert pen[0] > 1e-7 and float(pen[1:].max()) < 1e-12


@pytest.mark.slow
def test_after_the_start_impact_the_modal_answer_is_the_explicit_one():
    """The same case against the explicit solver (dt 41.9 ns, about 4 min), modes to 20 kHz, over the
    last 8 ms of 20. Measured 2026-12-17: mean normal force +0.04 %, friction force +0.05 %, stick
    fraction -0.001 (132.2 against 130.7 nodes touching). Over a window inside the start impact's ringing
    the two differ by several per cent either way (-3.4 % at 3-4 ms, +2.0 % at 5-6 ms), since each
    removes the initial overlap in its first step (6.25 us against 41.9 ns)."""
    out = {}
    for solver in ("modal", "explicit"):
        cfg = load_config(preset="dynamic", overrides={**OVERRIDES, "dynamic.duration": 0.02, "dynamic.modal_cutoff": 2e4,
                                                       "dynamic.solver": solver})
        ds = run_dynamic(cfg, progress=False)
        sel = ds.time.values >= 0.012
        st = ds.contact_state.values[sel]
        out[solver] = (ds.normal_force.values[sel].mean(), ds.friction_force.values[sel].mean(),
                       (st == STICK).sum() / max((st != SEPARATED).sum(), 1))
    (fm, tm, sm), (fe, te, se) = out["modal"], out["explicit"]
    assert abs(fm / fe - 1) < 0.01 and abs(tm / te - 1) < 0.01 and abs(sm - se) < 0.05
