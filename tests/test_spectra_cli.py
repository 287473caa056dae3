"""spectrum / compare commands and signal loading: outputs, CSV input, exit 2 with one-line messages."""
import json

import numpy as np
import pytest
import xarray as xr

from ridgedyn import cli
from ridgedyn.analysis import spectra
from ridgedyn.config import Config, load_config
from ridgedyn.results.io import write_netcdf
from ridgedyn.analysis.signals import load_signal

FS = 20000.0


def _dataset(amp=2.0, fn=0.6, n=4000, f0=180.0, drop=()):
    t = np.arange(n) / FS
    rng = np.random.default_rng(0)
    p = 500.0 + amp * np.sin(2 * np.pi * f0 * t) + 0.01 * rng.standard_normal(n)
    data = {
        "pressure": ("time", p, {"units": "Pa"}),
        "normal_force": ("time", np.full(n, fn), {"units": "N"}),
        "friction_force": ("time", 0.2 * fn + 0.01 * np.sin(2 * np.pi * 50 * t), {"units": "N"}),
        "probe_stress": (("time", "probe"), np.column_stack([p, 2 * p]), {"units": "Pa"}),
    }
    return xr.Dataset({k: xr.Variable(*v) for k, v in data.items() if k not in drop}, coords={"time": t})


@pytest.fixture
def runfile(tmp_path):
    path = tmp_path / "a.nc"
    write_netcdf(_dataset(), path, Config())
    return path


def test_spectrum_command_writes_outputs(runfile, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["spectrum", str(runfile), "-o", str(out)]) == 0
    for name in ("spectrum.csv", "spectrum.json", "spectrum.png", "spectrogram.png"):
        assert (out / name).is_file()
    res = json.loads((out / "spectrum.json").read_text())
    for k in ("peak_frequency", "band_power", "total_power", "band_fraction", "spectral_centroid"):
        assert res[k] is not None
    assert res["peak_frequency"] == pytest.approx(180.0, abs=1.0)
    assert res["band_power"] == pytest.approx(2.0, rel=0.01)  # (2 Pa)^2 / 2
    assert res["units"]["power"] == "Pa^2"
    # v/ridge_period of the stored config (20 mm/s / 0.397 mm = 50.4 Hz) is reported
    assert res["ridge_frequency"] == pytest.approx(0.02 / (0.0254 / 64))
    csv = np.loadtxt(out / "spectrum.csv", delimiter=",", comments="#", skiprows=2)
    assert csv.shape[1] == 2 and csv[1, 0] == pytest.approx(res["df"])
    assert "peak 180" in capsys.readouterr().out


def test_write_spectrum_api_matches_analyze(tmp_path):
    ds = _dataset()
    cfg = load_config(overrides={"output.figures": False})
    res = __import__("ridgedyn.apps.spectrum_report", fromlist=["x"]).write_spectrum(ds, "pressure", tmp_path / "o", cfg)
    direct = spectra.analyze(ds["pressure"].values, FS, cfg.spectrum)
    assert res["band_power"] == pytest.approx(direct["band_power"], rel=1e-12)
    assert (tmp_path / "o" / "spectrum.json").is_file() and not (tmp_path / "o" / "spectrum.png").exists()


def test_band_option_and_index(runfile, tmp_path):
    out = tmp_path / "b"
    assert cli.main(["spectrum", str(runfile), "--signal", "probe_stress", "--index", "probe=1",
                     "--band", "100", "300", "-o", str(out)]) == 0
    res = json.loads((out / "spectrum.json").read_text())
    assert res["band"] == [100.0, 300.0]
    assert res["band_power"] == pytest.approx(8.0, rel=0.01)  # (2 * 2 Pa)^2 / 2
    assert res["signal"] == "probe_stress[probe=1]"


def test_csv_input(tmp_path):
    t = np.arange(3000) / FS
    path = tmp_path / "rec.csv"
    np.savetxt(path, np.column_stack([t, np.sin(2 * np.pi * 300 * t)]), delimiter=",", header="time (s),pac (Pa)",
               comments="")
    sig = load_signal(path)
    assert sig.fs == pytest.approx(FS) and sig.unit == "Pa"
    out = tmp_path / "c"
    assert cli.main(["spectrum", str(path), "-o", str(out), "--set", "output.figures=false"]) == 0
    assert json.loads((out / "spectrum.json").read_text())["peak_frequency"] == pytest.approx(300, abs=1)


def test_compare_command(tmp_path, capsys):
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    write_netcdf(_dataset(amp=1.0, fn=0.5), a, Config())
    write_netcdf(_dataset(amp=2.0, fn=1.0), b, Config())
    out = tmp_path / "cmp"
    assert cli.main(["compare", str(a), str(b), "-o", str(out)]) == 0
    for name in ("compare.csv", "compare.json", "compare.png"):
        assert (out / name).is_file()
    res = json.loads((out / "compare.json").read_text())["runs"]
    ra, rb = res["a"], res["b"]
    assert rb["band_power"] / ra["band_power"] == pytest.approx(4.0, rel=0.01)
    # doubling the amplitude and the normal force leaves the normalised band power unchanged
    assert rb["band_power_per_fn2"] == pytest.approx(ra["band_power_per_fn2"], rel=0.01)
    assert ra["mean_normal_force"] == pytest.approx(0.5)
    assert "ratio" in capsys.readouterr().out


def _one_line_exit2(argv, capsys, *needles):
    rc = cli.main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    for n in needles:
        assert n in err
    return err


def test_exit2_unknown_signal(runfile, tmp_path, capsys):
    _one_line_exit2(["spectrum", str(runfile), "--signal", "bogus", "-o", str(tmp_path / "x")], capsys,
                    "'bogus'", "pressure")


def test_exit2_band_beyond_nyquist(runfile, tmp_path, capsys):
    _one_line_exit2(["spectrum", str(runfile), "--band", "60", "20000", "-o", str(tmp_path / "x")], capsys,
                    "spectrum.band_high", "Nyquist", "10000")


def test_exit2_run_file_without_variable(tmp_path, capsys):
    path = tmp_path / "nop.nc"
    write_netcdf(_dataset(drop=("pressure",)), path, Config())
    _one_line_exit2(["spectrum", str(path), "-o", str(tmp_path / "x")], capsys, "no variable 'pressure'")


def test_exit2_missing_file_and_bad_files(tmp_path, capsys):
    _one_line_exit2(["spectrum", str(tmp_path / "none.nc"), "-o", str(tmp_path / "x")], capsys, "does not exist")
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    _one_line_exit2(["spectrum", str(junk), "-o", str(tmp_path / "x")], capsys, "not a readable netCDF")
    notime = tmp_path / "notime.nc"
    xr.Dataset({"pressure": ("x", np.zeros(10))}).to_netcdf(notime, engine="h5netcdf")
    _one_line_exit2(["spectrum", str(notime), "-o", str(tmp_path / "x")], capsys, "time")


def test_exit2_bad_index_and_band_order(runfile, tmp_path, capsys):
    _one_line_exit2(["spectrum", str(runfile), "--signal", "probe_stress", "-o", str(tmp_path / "x")], capsys,
                    "--index")
    _one_line_exit2(["spectrum", str(runfile), "--signal", "probe_stress", "--index", "probe=5",
                     "-o", str(tmp_path / "x")], capsys, "out of range")
    _one_line_exit2(["spectrum", str(runfile), "--band", "500", "60", "-o", str(tmp_path / "x")], capsys,
                    "spectrum.band_low")
    _one_line_exit2(["compare", str(runfile), "-o", str(tmp_path / "x")], capsys, "at least two")
