"""How a run records its signals (ridgedyn.solvers.sampling): interval means against the every-step record.

* The interval mean is the trapezoidal mean of the record taken at every step, to round-off, in both solvers.
* Its response to a mode's free vibration is :func:`interval_mean_response`, exactly (modal solver).
* On a stick-slip run sampled at 20 kHz the instantaneous record's 60-500 Hz power is inflated by the folded
  stick-slip harmonics; the interval means give the every-step record's band power.
"""
import dataclasses
import json
import warnings

import numpy as np
import pytest
import scipy.signal as ss

from ridgedyn.config import ConfigError, load_config
from ridgedyn.fem.model import build_model
from ridgedyn.solvers.run import build_any_setup, run_dynamic
from ridgedyn.solvers.sampling import SIGNALS, interval_mean_offset, interval_mean_response

pytestmark = pytest.mark.usefixtures("modal_cache")

FS = 20000.0
#: steps per 20 kHz sample: the modal step 6.25 us, the explicit 1.5625 us (below its stable 1.77 us)
N_SUB = {"modal": 8, "explicit": 32}


def _cfg(solver, fs, sampling, **kw):
    dt = 1.0 / FS / N_SUB[solver]
    step = {"dynamic.modal_dt": dt} if solver == "modal" else {"dynamic.dt": dt}
    return load_config(preset="dynamic", overrides={"geometry.n_ridges": 4, "dynamic.solver": solver,
                                                    "dynamic.sample_rate": fs, "dynamic.sampling": sampling,
                                                    **step, **kw})


@pytest.fixture(scope="module")
def model():
    return build_model(_cfg("modal", FS, "mean"))


def _run(cfg, model):
    with warnings.catch_warnings():   # the short runs' stick phases and the mesh's grating warnings are not tested here
        warnings.simplefilter("ignore")
        return run_dynamic(cfg, model=model, progress=False, warn_stick=False)


@pytest.mark.parametrize("solver", ["modal", "explicit"])
def test_the_interval_mean_is_the_trapezoidal_mean_of_the_every_step_record(model, solver):
    """A stick-slip run (mu 0.4) recorded as interval means at 20 kHz, and the same run recorded at every step:
    each mean is the trapezoidal rule over its interval's steps."""
    over = {"dynamic.duration": 3e-3 if solver == "modal" else 1.5e-3, "friction.mu_static": 0.4}
    n = N_SUB[solver]
    mean = _run(_cfg(solver, FS, "mean", **over), model)
    fine = _run(_cfg(solver, FS * n, "instant", **over), model)
    assert mean.attrs["sampling"] == "mean" and fine.attrs["steps_per_sample"] == 1
    assert int(np.asarray(mean["stick_node_steps"].values)[-1]) > 0           # it does stick and slip
    k = mean.sizes["time"]
    for name in SIGNALS:
        a, b = np.asarray(mean[name].values), np.asarray(fine[name].values)
        # sample j is the trapezoidal mean over fine samples j n .. j n + n (the last interval's end lies after
        # the fine record's last sample)
        w = np.full(n + 1, 1.0 / n)
        w[[0, -1]] *= 0.5
        blocks = np.stack([np.tensordot(w, b[j * n:j * n + n + 1], axes=(0, 0)) for j in range(k - 1)])
        scale = np.abs(b).max() + 1e-300
        if name.endswith("_force"):   # a sum of node forces: its round-off is the nodes', up to the normal load
            scale = max(scale, np.abs(fine["normal_force"].values).max())
        np.testing.assert_allclose(a[:blocks.shape[0]], blocks, rtol=0, atol=1e-11 * scale, err_msg=name)
    # the state's instantaneous outputs are the samples at the sample times
    np.testing.assert_array_equal(mean["kinetic"].values, fine["kinetic"].values[::n][:k])


def test_the_interval_mean_of_a_free_vibration_is_its_response_exactly(model):
    """No contact, no damping: probe_sxx = sum_k a_k cos(w_k t) at the sample times; its interval mean is
    sum_k a_k Re(H(f_k) exp(i w_k t)), ``H`` from :func:`interval_mean_response`."""
    over = {"dynamic.damping_ratio": 0.0, "dynamic.duration": 0.01}
    cfg = _cfg("modal", FS, "instant", **over)
    su = build_any_setup(cfg, model)
    su = su.with_system(apex_y=su.system.apex_y + 1.0)      # the surface far above
    q0 = np.zeros(su.basis.n_modes)
    q0[0], q0[-1] = 1e-6, 3e-7                               # the lowest mode and the highest, near the cutoff
    st = su.system.initial_state(q0=q0)
    inst = run_dynamic(cfg, setup=su, initial_state=st, progress=False)
    cfg_m = _cfg("modal", FS, "mean", **over)
    mean = run_dynamic(cfg_m, setup=dataclasses.replace(su, config=cfg_m), initial_state=st, progress=False)
    t = inst["time"].values
    w = su.basis.omega[[0, -1]]
    assert w[1] / (2 * np.pi) > FS / 2                       # the high mode lies above the Nyquist frequency
    A = np.cos(np.outer(t, w))
    s = inst["probe_sxx"].values[:, 0]
    a = np.linalg.lstsq(A, s, rcond=None)[0]
    assert np.abs(A @ a - s).max() < 1e-9 * np.abs(s).max()
    H = interval_mean_response(w / (2 * np.pi), su.dt, su.n_sub)
    expect = (np.exp(1j * np.outer(t, w)) * H).real @ a
    got = mean["probe_sxx"].values[:, 0]
    assert np.abs(got - expect).max() < 1e-9 * np.abs(s).max()
    assert abs(H[1]) < 0.3 and abs(H[0]) > 0.99              # the filter acts: the high mode is cut, the low kept
    # the mean is centred half a sample after the sample time, whatever the step: H's phase
    assert np.angle(H[0]) / w[0] == pytest.approx(interval_mean_offset(su.dt, su.n_sub), rel=1e-6)


def _band(ds, name, t0):
    keep = ds["time"].values >= t0
    x = np.asarray(ds[name].values, float)[keep]
    fs = float(ds.attrs["sample_rate"])
    f, P = ss.welch(x - x.mean(), fs=fs, nperseg=int(0.01 * fs))
    sel = (f >= 60) & (f <= 500)
    return float(np.trapezoid(P[sel], f[sel]))


def test_on_stick_slip_the_interval_means_give_the_band_power_that_the_instants_alias(model):
    """The ``dynamic`` preset's flat-surface stick-slip (about 3.3 kHz, harmonics beyond the 10 kHz Nyquist
    frequency), 30 ms: the 60-500 Hz power of the normal force at 20 kHz, against the record taken at every step.

    Measured: interval means 0.993x the every-step value, instants 1.88x (the folded harmonics); friction force
    0.992x and 1.23x, base pressure 0.992x and 1.18x."""
    over = {"dynamic.duration": 0.03}
    fine = _run(_cfg("modal", FS * N_SUB["modal"], "instant", **over), model)
    mean = _run(_cfg("modal", FS, "mean", **over), model)
    inst = _run(_cfg("modal", FS, "instant", **over), model)
    t0 = float(mean.attrs["steady_from"])
    ref = _band(fine, "normal_force", t0)
    assert ref > 0
    assert _band(mean, "normal_force", t0) == pytest.approx(ref, rel=0.02)
    assert _band(inst, "normal_force", t0) > 1.4 * ref


def test_the_diffrax_driver_refuses_interval_means():
    with pytest.raises(ConfigError, match=r"^dynamic.sampling must be 'instant' with dynamic.driver = 'diffrax'"):
        build_any_setup(_cfg("explicit", FS, "mean", **{"dynamic.driver": "diffrax"}))


@pytest.mark.parametrize("val", ["average", "", 1])
def test_sampling_is_validated(val):
    with pytest.raises(ConfigError, match="dynamic.sampling"):
        load_config(preset="dynamic", overrides={"dynamic.sampling": val})


def test_a_spectrum_of_an_instantaneous_record_says_so(model, tmp_path):
    """``ridgedyn spectrum`` and the comparison warn once, in one line, for a signal held at the sample times, and
    record how each signal was recorded in ``spectrum.json``; interval means pass silently."""
    from ridgedyn.apps.spectrum_report import InstantRecordWarning, compare_runs, recording, write_spectrum

    over = {"dynamic.duration": 4e-3}
    inst = _run(_cfg("modal", FS, "instant", **over), model)
    mean = _run(_cfg("modal", FS, "mean", **over), model)
    cfg = _cfg("modal", FS, "mean", **over)
    with pytest.warns(InstantRecordWarning, match=r"^pressure holds values at the sample times") as rec:
        res = write_spectrum(inst, "pressure", tmp_path / "a", cfg)
    rec = [w for w in rec if w.category is InstantRecordWarning]   # (a 4 ms record also warns BandResolutionWarning)
    assert len(rec) == 1 and "\n" not in str(rec[0].message) and res["recording"] == "instant"
    with warnings.catch_warnings():
        warnings.simplefilter("error", InstantRecordWarning)
        assert write_spectrum(mean, "pressure", tmp_path / "b", cfg)["recording"] == "mean"
        assert write_spectrum(mean, "probe_sxx", tmp_path / "c", cfg, select={"probe": 0})["recording"] == "mean"
    with pytest.warns(InstantRecordWarning, match="only pressure, base_sensor_pressure"):   # always an instant
        write_spectrum(mean, "contact_fn", tmp_path / "d", cfg, select={"contact": 0})
    old = inst.copy()
    del old.attrs["sampling"]                    # a file written before the interval means
    assert recording(old, "pressure") == "instant" and recording(old.drop_attrs(), "pressure") is None
    paths = []
    for label, ds in (("inst", inst), ("mean", mean)):
        paths.append(tmp_path / f"{label}.nc")
        ds.to_netcdf(paths[-1])
    with pytest.warns(InstantRecordWarning) as rec:
        rows = compare_runs(paths, "pressure", cfg)
    assert [r["recording"] for r in rows] == ["instant", "mean"]
    assert len([w for w in rec if w.category is InstantRecordWarning]) == 1
    # the command itself, on the files
    from cli_capture import run_cli
    for label, path in zip(("instant", "mean"), paths):
        rc, out, err = run_cli(["spectrum", str(path), "-o", str(tmp_path / f"cli-{label}"), "--set",
                                "output.figures=false"])
        assert rc == 0, err
        assert err.count("holds values at the sample times") == (label == "instant")
        assert json.loads((tmp_path / f"cli-{label}" / "spectrum.json").read_text())["recording"] == label


def test_a_folded_stick_slip_line_is_reported_with_the_frequency_it_comes_from(model, tmp_path):
    """The stick-slip line of the 4-ridge ``dynamic`` preset (2.8 kHz at every step) recorded as means at 5 kHz shows
    at ``fs - f`` (2.19 kHz); the line report says it may be folded from the frequency at which the record taken at
    every step puts it. Measured: 2190 Hz, 85 % of the power, "or folded from 2810 Hz (the record keeps 0.31 of the
    power there)". Without the flag the report matched the line to a held-contact mode at 2164 Hz only."""
    from ridgedyn.analysis.lines import FOLD_FLAG
    from ridgedyn.apps.line_report import format_lines
    from ridgedyn.apps.spectrum_report import write_spectrum

    over = {"dynamic.duration": 0.05}
    fine = _run(_cfg("modal", FS * N_SUB["modal"], "instant", **over), model)
    cfg = _cfg("modal", 5000.0, "mean", **over)
    slow = _run(cfg, model)
    keep = fine["time"].values >= float(fine.attrs["steady_from"])
    x = fine["normal_force"].values[keep]
    f, P = ss.welch(x - x.mean(), fs=FS * N_SUB["modal"], nperseg=int(0.02 * FS * N_SUB["modal"]))
    true = float(f[np.argmax(np.where(f > 2500.0, P, 0.0))])      # above the 5 kHz record's Nyquist frequency
    assert 2600.0 < true < 3400.0
    res = write_spectrum(slow, "normal_force", tmp_path, cfg, explain=True, model=model)
    line = min(res["lines"], key=lambda r: abs(r["frequency"] - (5000.0 - true)))
    assert abs(line["frequency"] - (5000.0 - true)) <= 2 * res["df"]           # it shows folded ...
    assert abs(line["fold_from"] - true) <= 2 * res["df"] + (f[1] - f[0])    # ... and says from where
    assert FOLD_FLAG < line["fold_gain"] < 0.65                                 # the means keep 0.56 of it
    assert any(f"or folded from {line['fold_from']:.0f} Hz" in t for t in format_lines(res))
