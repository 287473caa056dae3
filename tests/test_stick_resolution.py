"""The stick-phase diagnostic: per-step stick counts, their summary, and the warning of an unresolved stick phase."""
import warnings

import numpy as np
import pytest

from ridgedyn.analysis.stick_slip import stick_episodes
from ridgedyn.config import load_config
from ridgedyn.fem.model import build_model
from ridgedyn.solvers import resolution
from ridgedyn.solvers.resolution import STICK_PHASE_MIN_STEPS, StickResolutionWarning
from ridgedyn.solvers.run import build_any_setup, run_dynamic, summarize

pytestmark = pytest.mark.usefixtures("modal_cache")

#: four ridges in stick-slip on the dynamic preset's flat surface (docs/theory/modal.md, "Stick phases and the
#: time step"): the stick phases last about 80 us
STICK_SLIP = {"geometry.n_ridges": 4, "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.02,
              "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3, "dynamic.chunk_samples": 2000}


@pytest.fixture(scope="module")
def model():
    return build_model(load_config(preset="dynamic", overrides=STICK_SLIP))


def _run(model, solver, dt, every_step=False):
    key = "dynamic.modal_dt" if solver == "modal" else "dynamic.dt"
    over = {**STICK_SLIP, "dynamic.solver": solver, key: dt}
    if every_step:
        over["dynamic.sample_rate"] = 1.0 / dt
    cfg = load_config(preset="dynamic", overrides=over)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = run_dynamic(cfg, setup=build_any_setup(cfg, model), progress=False)
    return ds, [w for w in caught if issubclass(w.category, StickResolutionWarning)]


@pytest.fixture(scope="module")
def modal_coarse(model):
    return _run(model, "modal", 12.5e-6, every_step=True)


@pytest.mark.parametrize("solver,dt", [("modal", None), ("explicit", 1.5e-6)])
def test_the_step_counts_equal_the_episodes_of_a_record_sampled_at_every_step(model, modal_coarse, solver, dt):
    """The solvers' running counts against :func:`stick_episodes` of the per-step contact states."""
    ds, _ = modal_coarse if dt is None else _run(model, solver, dt, every_step=True)
    s = summarize(ds)
    steady = ds["time"].values >= ds.attrs["steady_from"]
    ep = stick_episodes(ds["contact_state"].values[steady], ds.attrs["sample_rate"])
    assert s["stick_onsets"] > 100
    # an episode running at the window's start counts whole in the counts, from its first steady sample in the
    # record's: a few node-steps of difference at most
    assert s["stick_onsets"] == pytest.approx(ep.lengths.size, abs=2)
    assert s["stick_phase_steps"] == pytest.approx(ep.lengths.mean(), rel=2e-3)


def test_a_phase_of_a_few_steps_is_warned_and_moves_the_stick_fraction(model, modal_coarse):
    """At dt 12.5 us the phases last 6.7 steps and the stick fraction is 43 % below its value at 3.125 us
    (24.9 steps); at 6.25 us (12.7 steps) 4 % below, and no warning."""
    coarse, w_coarse = modal_coarse
    mid, w_mid = _run(model, "modal", 6.25e-6)
    fine, w_fine = _run(model, "modal", 3.125e-6)
    sc, sm, sf = summarize(coarse), summarize(mid), summarize(fine)
    assert sc["stick_phase_steps"] < STICK_PHASE_MIN_STEPS < sm["stick_phase_steps"] < sf["stick_phase_steps"]
    # the phase is a duration: the same in seconds at every step
    durations = [s["stick_phase_steps"] * s["dt"] for s in (sc, sm, sf)]
    assert max(durations) / min(durations) < 1.15
    assert sc["stick_fraction"] < 0.8 * sf["stick_fraction"]                  # measured 0.57x
    assert abs(sm["stick_fraction"] / sf["stick_fraction"] - 1) < 0.10       # measured -4 %
    assert len(w_coarse) == 1 and not w_mid and not w_fine
    msg = str(w_coarse[0].message)
    assert "dynamic.modal_dt" in msg and f"{sc['stick_phase_steps']:.2f} time steps" in msg and "\n" not in msg


def test_a_file_without_the_counts_summarises_to_nan_and_is_not_warned(modal_coarse):
    ds, _ = modal_coarse
    old = ds.drop_vars(["stick_node_steps", "stick_onsets"])
    s = summarize(old)
    assert np.isnan(s["stick_phase_steps"]) and s["stick_onsets"] == 0
    assert resolution.resolution_message(s, "modal") is None


def test_rare_sticking_is_not_warned(modal_coarse):
    """Short phases in a run that hardly sticks (below STICK_FRACTION_FLOOR) change none of its results."""
    ds, _ = modal_coarse
    s = summarize(ds)
    assert resolution.resolution_message({**s, "stick_fraction": 0.5 * resolution.STICK_FRACTION_FLOOR}, "modal") is None
    assert resolution.resolution_message(s, "modal") is not None


def test_the_modal_warning_names_the_cutoff_too(modal_coarse):
    """A finer modal step alone moved the fingertip's stick-slip cycle to the cutoff: the modal warning says to double
    the cutoff with it; the explicit solver has no cutoff to name."""
    s = summarize(modal_coarse[0])
    modal, explicit = resolution.resolution_message(s, "modal"), resolution.resolution_message(s, "explicit")
    assert "Halve dynamic.modal_dt and double dynamic.modal_cutoff with it" in modal
    assert "Halve dynamic.dt to see how much" in explicit and "cutoff" not in explicit


@pytest.mark.parametrize("batch", [False, True], ids=["one-by-one", "batched"])
def test_a_sweep_reports_its_points_with_short_stick_phases_once(tmp_path, batch):
    """Two stick-slip points at dt 12.5 us (about 6.7 steps a phase): one warning for the sweep, none per point."""
    from ridgedyn.apps.sweep import run_sweep
    import xarray as xr

    base = load_config(preset="dynamic", overrides={**STICK_SLIP, "dynamic.solver": "modal", "dynamic.modal_dt": 12.5e-6,
                                                    "output.figures": False})
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = run_sweep(base, ["friction.mu_static=0.4,0.42"], "dynamic", tmp_path, workers=1, progress=False, batch=batch)
    assert res.done == 2
    got = [str(w.message) for w in caught if issubclass(w.category, StickResolutionWarning)]
    steps = xr.open_dataset(res.path)["stick_phase_steps"].values
    assert np.all(steps < STICK_PHASE_MIN_STEPS)
    assert len(got) == 1 and got[0].startswith("2 of 2 sweep points have stick phases") and "\n" not in got[0]


def test_phases_running_at_the_window_start_count_as_phases():
    """Three nodes stuck from before the window and one that sticks for two samples within it: four phases of 232
    node-steps, 58 steps each, within the 72-step window; per onset alone it reported 232, longer than the window (a
    run whose nodes stuck from the start had reported phases of 18 800 steps in a 1920-step run)."""
    import xarray as xr

    from ridgedyn.physics.contact import SLIP, STICK
    from ridgedyn.solvers.resolution import stick_phase_steps

    n, n_sub = 10, 8
    state = np.full((n, 4), STICK)
    state[:, 3] = SLIP
    state[4:6, 3] = STICK
    per_sample = (state == STICK).sum(1) * n_sub
    ds = xr.Dataset({"contact_state": (("time", "contact"), state),
                     "stick_node_steps": ("time", np.cumsum(per_sample) - per_sample[0]),
                     "stick_onsets": ("time", np.cumsum(np.r_[0, (np.diff((state == STICK).astype(int), axis=0) > 0).sum(1)]))})
    steady = np.arange(n) >= 1
    steps, onsets = stick_phase_steps(ds, steady)
    assert onsets == 1 and steps == pytest.approx((3 * 9 * n_sub + 2 * n_sub) / 4) and steps <= 9 * n_sub
