"""Time-step convergence of the reduced-order solver on the fingertip (docs/studies-fingertip.md, section 6).

Four parts, each printed as a table (the default runs the first three):

1. ``fingertip_section`` (the main job's two ridges) at ``dynamic.modal_dt`` = 25, 12.5, 6.25 and
   3.125 us: band power of the fluid pressure (60-500 Hz), total power, strongest peak, mean normal
   and friction force, stick fraction, over the analysed record.
2. The whole ``fingertip`` preset at 12.5, 6.25 and 3.125 us over ``--duration`` s, analysed from
   ``--start`` s: the same quantities, plus per 10 ms window the nodes touching, the nodes sticking
   and the RMS of the pressure above 600 Hz (the ring-down of the load ramp).
3. The whole preset sampled at every step (``dynamic.sample_rate = 1/dt``) at ``--step-dt`` (and ``--step-cutoff``): the
   length of the stick episodes in steps and the gap between a node's episodes (their sum is the
   stick-slip cycle that the sticking nodes ride), and the strongest lines of the total friction force.
4. The whole preset as in part 2 with the cutoff doubled (``dynamic.modal_cutoff`` = 40 kHz, 480 modes
   against 136) at 6.25 and 3.125 us.

    python benchmarks/study_fingertip_dt.py [--duration 0.06] [--start 0.02] [--parts 1,2,3 | --parts 4]
                                            [--step-dt 6.25e-6 3.125e-6] [--step-cutoff 40e3]

About 12 min for parts 1-3 on a 2-core machine, 10 more for part 4 (its first run computes the modes).
"""
from __future__ import annotations

import argparse
import time

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
from scipy.signal import butter, sosfiltfilt, welch  # noqa: E402

from ridgedyn.analysis.spectra import band_power, psd  # noqa: E402
from ridgedyn.analysis.stick_slip import stick_episodes  # noqa: E402
from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.physics.contact import STICK  # noqa: E402
from ridgedyn.solvers.run import run_dynamic  # noqa: E402


def _metrics(preset: str, dt: float, start: float | None = None, **over) -> tuple[dict, object, object]:
    cfg = load_config(preset=preset, overrides={"dynamic.modal_dt": dt, **over})
    t0 = time.perf_counter()
    ds = run_dynamic(cfg, progress=False)
    wall = time.perf_counter() - t0
    start = cfg.spectrum.start_time if start is None else start
    t = ds["time"].values
    m = t >= start
    p = ds["pressure"].values[m]
    f, P = psd(p - p.mean(), cfg.dynamic.sample_rate)
    cs = ds["contact_state"].values[m]
    row = dict(dt=dt, wall=wall, band=band_power(f, P, 60.0, 500.0), total=float(np.trapezoid(P, f)),
               peak=float(f[np.argmax(P * (f > 20))]), fn=float(ds["normal_force"].values[m].mean()),
               ft=float(ds["friction_force"].values[m].mean()),
               stick=float((cs == STICK).sum() / max((cs > 0).sum(), 1)))
    return row, cfg, ds


def _table(rows: list[dict]) -> None:
    print(f"{'dt (us)':>8s} {'wall (s)':>8s} {'band (Pa^2)':>12s} {'change':>8s} {'total (Pa^2)':>12s} {'peak (Hz)':>9s} "
          f"{'Fn (N)':>9s} {'Ft (N)':>9s} {'stick':>6s}")
    for i, r in enumerate(rows):
        ch = f"{100 * (r['band'] / rows[i - 1]['band'] - 1):+7.2f}%" if i else ""
        print(f"{r['dt'] * 1e6:8.3f} {r['wall']:8.1f} {r['band']:12.5g} {ch:>8s} {r['total']:12.4g} {r['peak']:9.0f} "
              f"{r['fn']:9.6f} {r['ft']:9.6f} {r['stick']:6.3f}")


def section() -> None:
    print("1. fingertip_section (the main job's dynamic run), analysed after its settling")
    _table([_metrics("fingertip_section", dt)[0] for dt in (25e-6, 12.5e-6, 6.25e-6, 3.125e-6)])


def whole(duration: float, start: float) -> None:
    print(f"\n2. fingertip (20 ridges), {duration * 1e3:.0f} ms, analysed from {start * 1e3:.0f} ms")
    rows, windows = [], {}
    for dt in (12.5e-6, 6.25e-6, 3.125e-6):
        row, cfg, ds = _metrics("fingertip", dt, start, **{"dynamic.duration": duration})
        rows.append(row)
        t, p, cs = ds["time"].values, ds["pressure"].values, ds["contact_state"].values
        hf = sosfiltfilt(butter(4, 600.0, "hp", fs=cfg.dynamic.sample_rate, output="sos"), p)
        edges = np.arange(0.0, duration - 1e-9, 0.01)
        windows[dt] = [((cs[w] > 0).sum(1).mean(), (cs[w] == STICK).sum(1).mean(), hf[w].std())
                       for w in ((t >= a) & (t < a + 0.01) for a in edges)]
    _table(rows)
    print(f"\n{'window (ms)':>12s}" + "".join(f"   dt {dt * 1e6:6.3f} us: touch / stick / HF rms (Pa)" for dt in windows))
    for k, a in enumerate(edges):
        print(f"{a * 1e3:5.0f}-{(a + 0.01) * 1e3:<5.0f}  " + "".join(
            f"   {w[k][0]:12.1f} {w[k][1]:6.1f} {w[k][2]:8.2f}          " for w in windows.values()))


def cutoff(duration: float, start: float) -> None:
    print(f"\n4. fingertip (20 ridges) with a 40 kHz cutoff, {duration * 1e3:.0f} ms, analysed from {start * 1e3:.0f} ms")
    _table([_metrics("fingertip", dt, start, **{"dynamic.duration": duration, "dynamic.modal_cutoff": 40e3})[0]
            for dt in (6.25e-6, 3.125e-6)])


def per_step(dt: float, duration: float, start: float, cutoff: float | None = None) -> None:
    at = "" if cutoff is None else f", cutoff {cutoff / 1e3:g} kHz"
    print(f"\n3. fingertip sampled at every step (dt {dt * 1e6:g} us{at}), {duration * 1e3:.0f} ms, "
          f"from {start * 1e3:.0f} ms")
    over = {} if cutoff is None else {"dynamic.modal_cutoff": cutoff}
    cfg = load_config(preset="fingertip", overrides={"dynamic.modal_dt": dt, "dynamic.sample_rate": 1.0 / dt,
                                                     "dynamic.duration": duration, "dynamic.chunk_samples": 2000,
                                                     **over})
    ds = run_dynamic(cfg, progress=False)
    t = ds["time"].values
    m = t >= start
    e = stick_episodes(ds["contact_state"].values[m], 1.0 / dt)
    if e.lengths.size == 0:
        print("no node sticks")
        return
    print(f"stick episodes: {e.lengths.size}, {e.lengths.mean():.2f} steps long on average (longest {e.lengths.max()}); "
          f"median gap between a node's episodes {np.median(e.gaps):.0f} steps")
    print("episode length (steps):   " + " ".join(f"{k:6d}" for k in range(1, 9)))
    print("episodes:                 " + " ".join(f"{c:6d}" for c in e.histogram(8)))
    F = ds["friction_force"].values[m]
    f, P = welch(F - F.mean(), 1.0 / dt, nperseg=1024)
    top = np.argsort(P * (f > 1000))[::-1][:4]
    print("strongest lines of the friction force above 1 kHz (Hz): " + ", ".join(f"{f[k]:.0f}" for k in sorted(top)))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=0.06, help="whole-preset record (s)")
    ap.add_argument("--start", type=float, default=0.02, help="analysed from (s)")
    ap.add_argument("--step-dt", type=float, nargs="+", default=[6.25e-6, 3.125e-6], help="dt of part 3 (s)")
    ap.add_argument("--step-cutoff", type=float, default=None,
                    help="modal cutoff of part 3 (Hz; default: the preset's, 20 kHz)")
    ap.add_argument("--parts", default="1,2,3", help="which parts to run (4, the cutoff, is not in the default)")
    a = ap.parse_args(argv)
    parts = {int(p) for p in a.parts.split(",")}
    if 1 in parts:
        section()
    if 2 in parts:
        whole(a.duration, a.start)
    if 3 in parts:
        for dt in a.step_dt:
            per_step(dt, min(a.duration, 0.04), 0.025, a.step_cutoff)
    if 4 in parts:
        cutoff(a.duration, a.start)


if __name__ == "__main__":
    import _report
    _report.run(main, "study_fingertip_dt", "Time-step convergence on the fingertip")
