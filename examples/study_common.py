"""Shared plumbing of the ``examples/study_*.py`` scripts: configs, cached dynamic runs, spectra, tables.

Every study builds configurations from a preset (``--preset``, default
:data:`STUDY_PRESET`: the sharp-apex ``dynamic_sharp`` the study numbers of docs/studies.md
were measured with; ``--preset dynamic`` runs the mesh-converged flat-topped ridges) plus its own
overrides, on the explicit solver those numbers were measured with (``--set dynamic.solver=modal`` for
the modal one; the fingertip studies name the modal solver), runs
:func:`ridgedyn.solvers.run.run_dynamic` (results cached as
netCDF under ``CACHE/<config hash>-<version>-<source hash>.nc``, keyed on the package version
and every package source file, so a study can be re-analysed or resumed without re-simulating
and never reuses a run of other code), analyses signals with
:func:`ridgedyn.analysis.spectra.analyze` and writes a Markdown table, a JSON file
and figures into ``OUT``.

``--tiny`` shrinks every case (3 ridges, a few ms) to exercise the pipeline
end to end in seconds; its numbers are not results.
"""
from __future__ import annotations

import argparse
import functools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import ridgedyn
from ridgedyn.config import INCH, Config, load_config, parse_overrides
from ridgedyn.config.presets import SECTION_RAMPS, SECTION_SETTLE
from ridgedyn.files import ensure_output_dir, write_json
from ridgedyn.results.io import read_netcdf, save_figure, write_netcdf
from ridgedyn.analysis.spectra import analyze

ridgedyn.enable_x64()  # the explicit dynamics needs 64-bit JAX (a script is an entry point)

#: Preset the study tables of docs/studies.md were measured with (sharp apexes in point contact).
STUDY_PRESET = "dynamic_sharp"

#: Time the loading (5 ms) and scan (2 ms) ramps take in the dynamic preset, plus 3 ms to settle.
SETTLE = 3e-3


def parser(description: str, out: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("-o", "--output", default=out, help=f"output folder (default {out})")
    p.add_argument("--duration", type=float, default=None, help="analysed duration per run, s (after the ramps)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="extra override applied to every case")
    p.add_argument("--preset", default=STUDY_PRESET, help=f"base preset (default {STUDY_PRESET})")
    p.add_argument("--tiny", action="store_true", help="tiny cases to test the pipeline (numbers are not results)")
    p.add_argument("--no-cache", action="store_true", help="re-simulate even if a cached run exists")
    p.add_argument("--cache", default="results/studies/runs", help="folder of cached runs shared by the studies")
    return p


def make_config(overrides: dict, extra: list[str] | None = None, tiny: bool = False, analysed: float = 0.05,
                preset: str = STUDY_PRESET) -> Config:
    """``preset`` + study overrides + ``--set`` extras; duration = ramps + settle + ``analysed``.

    ``spectrum.start_time`` is set to the end of the ramps plus :data:`SETTLE`,
    so the spectra see steady sliding only.
    """
    ov = {"dynamic.solver": "explicit", **overrides}  # the solver docs/studies.md was measured with
    if tiny:
        ov.setdefault("geometry.n_ridges", 3)
        ov["loading.ramp_time"] = 1e-3
        ov["scan.ramp_time"] = 0.5e-3
    ov.update(parse_overrides(extra or []))
    cfg = load_config(preset=preset, overrides=ov)
    start = cfg.loading.ramp_time + cfg.scan.ramp_time + (SETTLE if not tiny else 0.5e-3)
    return cfg.replace(**{"dynamic.duration": start + analysed, "spectrum.start_time": start})


#: load and scan ramps (s) of the reduced fingertip runs, and the settling time after them: the
#: force-controlled core's bounce on the skin, excited by the load ramp, decays by about 2.3x per 10 ms
#: (docs/studies-fingertip.md)
FINGERTIP_RAMPS = SECTION_RAMPS      # the main job's fingertip_section uses the same ramps and settling
FINGERTIP_SETTLE = SECTION_SETTLE


def section_config(overrides: dict, n_ridges: int, analysed: float, extra: list[str] | None = None,
                   preset: str = "fingertip", settle: float = FINGERTIP_SETTLE) -> Config:
    """``n_ridges`` of ``preset``'s section carrying their share of its normal force and of its core mass
    (so that the core's bounce on the skin keeps the frequency it has under the whole section), with
    :data:`FINGERTIP_RAMPS`, then ``settle`` s, then ``analysed`` s from ``spectrum.start_time``."""
    base = load_config(preset=preset)
    share = n_ridges / base.geometry.n_ridges
    ov = {"geometry.n_ridges": n_ridges, "loading.normal_force": base.loading.normal_force * share,
          "loading.core_mass": base.loading.core_mass * share, **FINGERTIP_RAMPS, **overrides}
    cfg = make_config(ov, extra, analysed=analysed, preset=preset)
    start = FINGERTIP_RAMPS["loading.ramp_time"] + FINGERTIP_RAMPS["scan.ramp_time"] + settle
    return cfg.replace(**{"dynamic.duration": start + analysed, "spectrum.start_time": start})


def source_key() -> str:
    """The package version plus a SHA-256 of every source file, read now.

    Every ``*.py`` file of the ``ridgedyn`` and ``quasistatic`` packages is hashed (path and content,
    in sorted order), so any change of the code, in whatever module, gives a new key and cached runs
    never mix code versions.
    """
    import hashlib

    import quasistatic
    import ridgedyn

    h = hashlib.sha256(ridgedyn.__version__.encode())
    for pkg in (ridgedyn, quasistatic):
        root = Path(pkg.__file__).parent
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root.parent)).encode())
            h.update(f.read_bytes())
    return f"{ridgedyn.__version__}-{h.hexdigest()[:10]}"


@functools.lru_cache(maxsize=None)
def solver_version() -> str:
    """Key of the code that produced a cached run: :func:`source_key` taken once per process, at its first
    run, so that it names the code the study has loaded even if the files are edited while it runs."""
    return source_key()


def simulate(cfg: Config, cache: Path, use_cache: bool = True):
    """Run (or load the cached ``cache/<hash>.nc``) dynamic simulation of ``cfg``; returns (Dataset, wall s or None)."""
    from ridgedyn.solvers.run import run_dynamic

    runs = ensure_output_dir(cache)
    path = runs / f"{cfg.hash()}-{solver_version()}.nc"
    if use_cache and path.is_file():
        return read_netcdf(path), None
    t0 = time.perf_counter()
    ds = run_dynamic(cfg, progress=False)
    wall = time.perf_counter() - t0
    write_netcdf(ds, path, cfg, wall_time_s=f"{wall:.1f}", solver_version=solver_version())
    return ds, wall


def ridge_frequency(cfg: Config) -> float:
    """v / ridge_period, Hz."""
    return cfg.scan.velocity / cfg.geometry.ridge_period


def signal_of(ds, name: str):
    """(values, fs) of a 1-D time signal of a run (raises if it has dimensions besides time)."""
    da = ds[name]
    if da.dims != ("time",):
        raise ValueError(f"{name} has dims {da.dims}; pick one entry first")
    t = np.asarray(ds["time"].values, dtype=float)
    fs = (t.size - 1) / (t[-1] - t[0])
    return np.asarray(da.values, dtype=float), fs


def spectrum_of(ds, cfg: Config, name: str, band=None, ridge_f: float | None = None) -> dict:
    """:func:`ridgedyn.analysis.spectra.analyze` of signal ``name`` of a run (PSD arrays included) plus its mean normal force."""
    x, fs = signal_of(ds, name)
    sc = cfg.spectrum
    if band is not None:
        sc = cfg.replace(**{"spectrum.band_low": band[0], "spectrum.band_high": band[1]}).spectrum
    res = analyze(x, fs, sc, unit=str(ds[name].attrs.get("units", "?")), return_psd=True,
                  ridge_frequency=ridge_f if ridge_f is not None else ridge_frequency(cfg))
    if "normal_force" in ds and ds["normal_force"].dims == ("time",):
        fn, _ = signal_of(ds, "normal_force")
        i0 = int(math.ceil(sc.start_time * fs))
        res["mean_normal_force"] = float(np.mean(fn[i0:]))
    else:
        res["mean_normal_force"] = float("nan")
    return res


def line_power(res: dict, f0: float, rel: float = 0.1) -> float:
    """Power (unit^2) within +-max(rel f0, 2.5 df) of ``f0`` from an analyze() result with PSD arrays."""
    from ridgedyn.analysis.spectra import band_power

    f, P = res["frequency"], res["psd"]
    hw = max(rel * f0, 2.5 * res["df"])
    if f0 + hw > f[-1]:
        return float("nan")
    return band_power(f, P, max(f0 - hw, 0.0), f0 + hw)


def markdown_table(header: list[str], rows: list[list]) -> str:
    def fmt(v):
        if isinstance(v, float):
            if not math.isfinite(v):
                return "n/a"
            return f"{v:.4g}"
        return str(v)

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(v) for v in r) + " |" for r in rows]
    return "\n".join(lines)


def finish(out: Path, name: str, table: str, data: dict, cfg: Config | None = None, notes: str = "") -> None:
    """Write ``name.md`` (table + notes) and ``name.json``; print the table."""
    text = table + ("\n\n" + notes if notes else "") + "\n"
    (out / f"{name}.md").write_text(text)
    write_json(out / f"{name}.json", data, cfg)
    print(text)
    sys.stdout.flush()


def strip_arrays(res: dict) -> dict:
    return {k: v for k, v in res.items() if k not in ("frequency", "psd")}


__all__ = ["INCH", "parser", "make_config", "section_config", "FINGERTIP_RAMPS", "FINGERTIP_SETTLE", "simulate", "ridge_frequency", "spectrum_of", "line_power",
           "markdown_table", "finish", "strip_arrays", "save_figure", "json"]
