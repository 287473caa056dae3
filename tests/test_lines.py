"""Where a spectrum's lines come from: matching peaks to the texture, the ridges and modes; the ridge array."""
import numpy as np
import pytest

from ridgedyn.analysis.lines import (LineSource, band_source, explain_peaks, harmonic_sources, mode_sources,
                                     ridge_array_gain, texture_sources)
from ridgedyn.analysis.spectra import find_peaks, psd
from ridgedyn.config import load_config

FS = 20000.0


def _spectrum(lines, T=0.5, noise=1e-3, seed=0):
    t = np.arange(int(T * FS)) / FS
    x = sum(a * np.sin(2 * np.pi * f * t + 0.3 * i) for i, (f, a) in enumerate(lines))
    x = x + noise * np.random.default_rng(seed).standard_normal(t.size)
    f, P = psd(x, FS, segment_duration=0.1)
    return f, P


def test_each_line_is_traced_to_its_source_and_an_alien_one_is_not():
    """A grating's two harmonics, a mode and a line of no source: each is matched (or not) and carries its power."""
    v, L = 0.05, 200e-6                          # 250 Hz and its second harmonic 500 Hz
    lines = [(250.0, 1.0), (500.0, 0.5), (1930.0, 2.0), (3333.0, 0.7)]
    f, P = _spectrum(lines)
    cfg = load_config(preset="dynamic", overrides={"surface.kind": "sine", "surface.wavelength": L})
    sources = texture_sources(cfg.surface, v, f[-1]) + mode_sources([1925.0, 7000.0])
    out = explain_peaks(f, P, find_peaks(f, P, fmin=f[1]), sources, n=4)
    by_f = {round(r["frequency"] / 10) * 10: r for r in out}
    assert set(by_f) == {250, 500, 1930, 3330}
    assert by_f[250]["sources"] == ["texture 1 (v/L)"]
    assert by_f[500]["sources"] == ["texture 2 (2 v/L)"]
    assert by_f[1930]["sources"] == ["held-contact mode 1 (1925 Hz)"]
    assert by_f[3330]["sources"] == [] and not by_f[3330]["explained"]
    # a sine of amplitude a has power a^2 / 2; the lines hold it (Hann window, +-1.5 bins)
    total = sum(a * a / 2 for _, a in lines)
    for fl, a in lines:
        r = by_f[round(fl / 10) * 10]
        assert r["power"] == pytest.approx(a * a / 2, rel=0.05)
        assert r["share"] == pytest.approx(a * a / 2 / total, rel=0.05)


def test_a_mode_too_far_from_a_peak_is_not_its_source():
    f, P = _spectrum([(1000.0, 1.0)])
    pk = find_peaks(f, P, fmin=f[1])
    near = explain_peaks(f, P, pk, mode_sources([1040.0]), n=1)[0]     # 4 %: within the 5 % of a mode
    far = explain_peaks(f, P, pk, mode_sources([1070.0]), n=1)[0]      # 7 %: outside
    assert near["explained"] and not far["explained"]


def test_a_random_texture_gives_a_band_and_the_nearest_source_comes_first():
    cfg = load_config(preset="fingertip")
    src = texture_sources(cfg.surface, 0.05, 10000.0)
    assert len(src) == 1 and (src[0].low, src[0].high) == pytest.approx((125.0, 500.0))
    assert texture_sources(load_config(preset="dynamic").surface, 0.05, 1e4) == []      # flat
    f, P = _spectrum([(252.0, 1.0)])
    srcs = [band_source("texture", 125.0, 500.0, "band")] + harmonic_sources("ridge", 126.0, 1000.0, "ridge", "v/P")
    r = explain_peaks(f, P, find_peaks(f, P, fmin=f[1]), srcs, n=1)[0]
    assert r["sources"] == ["band", "ridge 2 (2 v/P)"]


def test_ridge_array_gain_is_the_sum_of_the_crests_phasors():
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 20):
        delay = 397e-6 / 0.05
        f = rng.uniform(1, 2000, 50)
        direct = np.abs(np.exp(2j * np.pi * np.outer(f, np.arange(n)) * delay).sum(1)) ** 2 / n ** 2
        np.testing.assert_allclose(ridge_array_gain(f, n, delay), direct, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(ridge_array_gain(np.arange(1, 4) / delay, n, delay), 1.0, rtol=1e-9)
    assert ridge_array_gain(0.5 / (397e-6 / 0.05), 2, 397e-6 / 0.05) == pytest.approx(0.0, abs=1e-20)


def test_a_source_refuses_an_inverted_band():
    with pytest.raises(ValueError, match="low <= high"):
        LineSource("x", "mode", 200.0, 100.0)


def test_held_nodes_hold_both_directions_where_the_contact_mostly_sticks():
    """``held_nodes``: the nodes touching in more than half of the analysed samples, held normal to the
    surface where they mostly slide and in both directions where they mostly stick; samples before
    the spectrum's start time do not count."""
    import xarray as xr

    from ridgedyn.apps.line_report import held_nodes
    from ridgedyn.physics.contact import SEPARATED, SLIP, STICK

    t = np.arange(10) * 1e-3
    state = np.full((10, 4), SEPARATED, np.int8)
    state[:5, 3] = STICK               # touches only before the start time: not held
    state[5:, 0] = STICK               # touches in every analysed sample
    state[5:8, 1] = STICK              # 3 of 5 analysed samples: more than half
    state[5:7, 2] = STICK              # 2 of 5: not held

    def ds(s):
        return xr.Dataset({"contact_state": (("time", "contact"), s)}, coords={"time": t})

    nodes, hold = held_nodes(ds(state), 5e-3)
    assert nodes.tolist() == [0, 1] and hold == "both"
    sliding = np.where(state == STICK, SLIP, state)
    sliding[5, 0] = STICK              # 1 of 8 touching samples sticks
    nodes, hold = held_nodes(ds(sliding), 5e-3)
    assert nodes.tolist() == [0, 1] and hold == "normal"
    assert held_nodes(ds(state), 1.0)[0].size == 0


def test_a_line_that_a_component_above_the_nyquist_frequency_could_fold_onto_is_flagged():
    """With the record's response, each line says which frequency above the Nyquist frequency folds onto it and how
    much of that component the record keeps; the report flags it from :data:`FOLD_FLAG` on."""
    from ridgedyn.analysis.lines import FOLD_FLAG
    from ridgedyn.apps.line_report import format_lines
    from ridgedyn.solvers.sampling import interval_mean_response

    f, P = _spectrum([(400.0, 1.0), (9679.0, 0.5)])
    pk = find_peaks(f, P, fmin=f[1])
    means = (FS, lambda x: np.abs(interval_mean_response(x, 6.25e-6, 8)))
    by_f = {round(r["frequency"] / 10) * 10: r for r in explain_peaks(f, P, pk, [], n=2, fold=means)}
    low, high = by_f[400], by_f[9680]
    assert low["fold_from"] == pytest.approx(FS - low["frequency"]) and high["fold_from"] == pytest.approx(10321, abs=10)
    # the means keep 0.02 of what lies at 19.6 kHz and 0.6 of what lies at 10.3 kHz
    assert low["fold_gain"] < 0.05 < FOLD_FLAG < 0.55 < high["fold_gain"] < 0.65
    text = dict(zip((r["frequency"] for r in by_f.values()), format_lines({"lines": list(by_f.values())})))
    assert "folded" not in text[low["frequency"]] and "or folded from 103" in text[high["frequency"]]
    # the line's own power: the means keep |H(f)|^2 of it, 0.9986 at 400 Hz and 0.42 at 9679 Hz, said from 0.95 down
    assert low["kept_power"] == pytest.approx(abs(interval_mean_response(low["frequency"], 6.25e-6, 8)) ** 2)
    assert low["kept_power"] > 0.998 and 0.35 < high["kept_power"] < 0.45
    assert "of the signal's" not in text[low["frequency"]]
    assert f"{high['kept_power']:.2f} of the signal's" in text[high["frequency"]]
    # instantaneous samples keep all of it: every line could be a fold
    inst = explain_peaks(f, P, pk, [], n=2, fold=(FS, lambda x: np.ones(np.shape(x))))
    assert [r["fold_gain"] for r in inst] == [1.0, 1.0] and [r["kept_power"] for r in inst] == [1.0, 1.0]
    assert "fold_from" not in explain_peaks(f, P, pk, [], n=2)[0]
