"""The README's main job (`ridgedyn run`) end to end on its defaults, and its fingertip section preset."""
import json

import numpy as np
import pytest

from ridgedyn.analysis.spectra import band_power, psd
from ridgedyn.cli import main
from ridgedyn.config import load_config
from ridgedyn.config.presets import FINGERTIP_CORE_MASS, FINGERTIP_RIDGES, SECTION_RIDGES


def test_main_job_writes_every_stage_and_traces_its_spectrum(tmp_path, capsys, modal_cache):
    """The default main job: every stage's files, the fingertip section on the modal solver, and a spectrum
    whose strongest line lies in the texture's band (measured: 398.5 Hz, 25 % of the power), with the core's
    bounce next to the lowest held-contact mode (969.6 Hz against 941 Hz, 21 %) and every line above 1 % of
    the power traced to a source."""
    out = tmp_path / "results"
    rc = main(["run", "-o", str(out), "--no-progress", "--set", "quasistatic.iterations=40"])
    assert rc == 0
    text = capsys.readouterr().out
    for stage in ("[1/4] mesh", "[2/4] quasistatic", "[3/4] dynamic", "[4/4] spectrum"):
        assert stage in text
    assert "prony skin on a fluid core, modal solver" in text
    for f in ("mesh/mesh.png", "mesh/mesh.vtu", "mesh/modes.json", "quasistatic/quasistatic.nc",
              "quasistatic/summary.json", "quasistatic/tip_displacement.png", "dynamic/dynamic.nc",
              "dynamic/summary.json", "dynamic/forces.png", "spectrum/spectrum.png", "spectrum/spectrum.csv",
              "spectrum/spectrum.json"):
        assert (out / f).stat().st_size > 0, f
    spec = json.loads((out / "spectrum" / "spectrum.json").read_text())
    assert spec["total_power"] > 0 and 0 <= spec["band_fraction"] <= 1
    assert spec["lines"][0]["sources"][0].startswith("texture band")
    bounce = [r for r in spec["lines"] if r["sources"] and r["sources"][0].startswith("held-contact mode 1 ")]
    assert len(bounce) == 1 and bounce[0]["share"] > 0.1
    assert all(r["explained"] for r in spec["lines"] if r["share"] > 0.01)
    assert spec["band_fraction"] > 0.5          # measured 0.73: the texture's band reaches the Pacinian band
    pac = json.loads((out / "spectrum" / "pac" / "spectrum.json").read_text())
    assert pac["sensor"] == "biotac" and pac["fs"] == 2200.0 and "PAC channel (2200 Hz, pac/)" in text
    dyn = json.loads((out / "dynamic" / "summary.json").read_text())
    c = json.loads(dyn["provenance"]["config"])
    assert (c["surface"]["kind"], c["dynamic"]["solver"], c["core"]["model"]) == ("random", "modal", "fluid")
    assert not (out / "dynamic" / "dynamic.ckpt.npz").exists()
    # between the 5 % at which a prescribed indentation warns and the 20 % at which a force-controlled run stops
    assert 0.05 < dyn["max_compression"] < 0.06, dyn["max_compression"]       # the 5.5 % the docs state
    # `ridgedyn spectrum --lines` on the run file gives the same account
    again = tmp_path / "again"
    assert main(["spectrum", str(out / "dynamic" / "dynamic.nc"), "--lines", "-o", str(again)]) == 0
    text = capsys.readouterr().out
    assert f"held-contact modes ({spec['held_nodes']} nodes held, {spec['hold']})" in text
    redo = json.loads((again / "spectrum.json").read_text())
    assert [r["sources"] for r in redo["lines"]] == [r["sources"] for r in spec["lines"]]
    assert redo["held_contact_modes"] == pytest.approx(spec["held_contact_modes"], rel=1e-9)
    csv = tmp_path / "x.csv"
    csv.write_text("time,value\n" + "".join(f"{i * 1e-4},{(-1) ** i}\n" for i in range(400)))
    assert main(["spectrum", str(csv), "--lines", "-o", str(tmp_path / "c")]) == 2
    assert "--lines needs a dynamic run file" in capsys.readouterr().err


def test_the_fingertip_section_carries_its_share_of_the_fingertip():
    whole, sec = load_config(preset="fingertip"), load_config(preset="fingertip_section")
    assert (whole.geometry.n_ridges, whole.loading.core_mass) == (FINGERTIP_RIDGES, FINGERTIP_CORE_MASS)
    share = SECTION_RIDGES / FINGERTIP_RIDGES
    assert sec.geometry.n_ridges == SECTION_RIDGES
    assert sec.loading.normal_force == pytest.approx(whole.loading.normal_force * share, rel=1e-15)
    assert sec.loading.core_mass == pytest.approx(whole.loading.core_mass * share, rel=1e-15)
    for key in ("material", "core", "friction", "surface", "contact"):
        assert getattr(whole, key) == getattr(sec, key), key
    assert sec.scan.velocity == whole.scan.velocity
    assert sec.dynamic.solver == "modal" and sec.spectrum.start_time < sec.dynamic.duration


def _section_spectrum(dt):
    from ridgedyn.solvers.run import run_dynamic, summarize

    cfg = load_config(preset="fingertip_section", overrides={"dynamic.modal_dt": dt})
    ds = run_dynamic(cfg, progress=False)
    p = ds["pressure"].values[ds["time"].values >= cfg.spectrum.start_time]
    f, P = psd(p - p.mean(), cfg.dynamic.sample_rate)
    s = summarize(ds)
    inband = (f >= 60.0) & (f <= 500.0)
    return dict(band=band_power(f, P, 60.0, 500.0), total=float(np.trapezoid(P, f)), peak=float(f[np.argmax(P)]),
                band_peak=float(f[np.argmax(np.where(inband, P, 0.0))]),
                fn=s["mean_normal_force"], ft=s["mean_friction_force"], stick=s["stick_fraction"])


def test_the_fingertip_section_converges_in_the_modal_step(modal_cache):
    """The main job's dynamic run at its default step (6.25 us) and at half of it (docs/studies-fingertip.md,
    section 6). Measured with Coulomb's law in the surface's frame (the preset's): band 34.463 / 34.465 Pa^2
    (+0.005 %), strongest line in the band 400 Hz in both, Fn and Ft equal to 1e-5, Ft / Fn = 0.2 (1 + 1.8e-3): mu
    plus the normal force's share along the slopes, no node sticking in either; the power outside the band (the
    core's bounce) 12.35 / 13.74 Pa^2 (+11 %, its 980 Hz line then the strongest): the end-held contact force's
    numerical damping of the bounce, first order in dt, halves."""
    a, b = _section_spectrum(6.25e-6), _section_spectrum(3.125e-6)
    print(a, b)
    assert abs(b["band"] / a["band"] - 1) < 0.02                        # the modal solver's dt criterion
    assert a["band_peak"] == b["band_peak"] == a["peak"]                # a texture line, the same bin, the strongest
    assert b["fn"] == pytest.approx(a["fn"], rel=1e-5) and b["ft"] == pytest.approx(a["ft"], rel=1e-5)
    assert 1.0005 < a["ft"] / (0.2 * a["fn"]) < 1.005                   # every node slides at mu = 0.2, plus z' Fn ...
    assert a["stick"] == 0 and b["stick"] == 0                          # ... and none sticks
    rise = (b["total"] - b["band"]) / (a["total"] - a["band"]) - 1
    assert 0.05 < rise < 0.25                                           # the bounce's numerical damping


def test_main_job_bad_input_exit_2(tmp_path, capsys):
    assert main(["run", "-o", str(tmp_path), "--set", "friction.mu_static=-1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "friction.mu_static" in err[0]
    assert not any(tmp_path.iterdir())  # validated before anything ran
