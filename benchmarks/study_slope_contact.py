"""What the small-slope contact leaves out: the explicit solver with Coulomb's law in the surface's own frame against
the shipped corrector, on the same runs (docs/theory/explicit-dynamics.md).

Both solvers apply the contact force along -y and the friction along x, with ``|Ft| <= mu Fn`` between them. Here
the explicit solver's kinematic corrector is swapped, for the measurement only, for one that applies the law on
the surface's tilted tangent ``t`` and normal ``n``: a node sticks when ``|F.t| <= mu F.n`` at its stick point, and
a sliding node sits on the surface with ``F.t = -+mu F.n``, a fixed point in its abscissa as in the shipped
corrector. On a flat surface the two are the same corrector (``tests/test_slope_contact_study.py`` checks it to the
bit). The table gives each signal's 60-500 Hz power (Welch over the steady window, from ``spectrum.start_time``)
with the tilted law over the shipped one.

    python benchmarks/study_slope_contact.py            # the quick cases, a few seconds each
    python benchmarks/study_slope_contact.py --main     # also the main job's section (about 10 min a run)
"""
from __future__ import annotations

import argparse
import time
import warnings

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

import ridgedyn.solvers.explicit.integrator as integrator  # noqa: E402
from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.physics import contact  # noqa: E402
from ridgedyn.physics.contact import SEPARATED, SLIP, STICK  # noqa: E402
from ridgedyn.solvers.run import run_dynamic  # noqa: E402

SIGNALS = ("pressure", "normal_force", "friction_force")

#: (label, preset, overrides): the quick cases
CASES = [
    ("dynamic, 4 ridges, random surface, stick-slip", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
    ("the same, mu = 0.05: every node slides", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "random", "friction.mu_static": 0.05, "friction.mu_kinetic": 0.05,
      "dynamic.duration": 0.03, "spectrum.start_time": 0.01}),
    ("dynamic, 4 ridges, 400 um, 1 um grating, 50 mm/s", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "sine", "surface.wavelength": 4e-4, "surface.amplitude": 1e-6,
      "scan.velocity": 0.05, "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
    ("dynamic, 4 ridges, 400 um, 4 um grating, 50 mm/s", "dynamic",
     {"geometry.n_ridges": 4, "surface.kind": "sine", "surface.wavelength": 4e-4, "surface.amplitude": 4e-6,
      "scan.velocity": 0.05, "dynamic.duration": 0.06, "spectrum.start_time": 0.01}),
]
MAIN = ("the main job's section, random texture, 80 ms", "fingertip_section",
        {"surface.kind": "random", "dynamic.duration": 0.08})


def correct_tilted(x_pred, y_pred, x_prev, mx, my, dt, level, shift, dshift, height, law, prev_state, prev_slip_rate,
                   n_iter=8, grip=None):
    """:func:`ridgedyn.physics.contact.correct` with Coulomb's law on the surface's tangent and normal (the linear
    law, ``friction.pressure_exponent = 1``)."""
    dt2 = dt * dt

    def slope(xi):   # z'(xi), element-wise (the profile is a piecewise-linear table)
        return jax.grad(lambda a: jnp.sum(height(a)))(xi)

    def surface(x):
        return level - height(x - shift)

    ys_pred = surface(x_pred)
    touching = y_pred > ys_pred
    x_stick = x_prev + dshift
    mu = jnp.where(prev_state == SLIP, law.mu_slip(prev_slip_rate), law.mu_static)
    if grip is not None:
        mu = mu * grip
    ys_stick = surface(x_stick)
    ft_trial = mx * (x_stick - x_pred) / dt2
    fn_trial = jnp.maximum(my * (y_pred - ys_stick) / dt2, 0.0)
    sig = -slope(x_stick - shift)              # dy/dx of the surface's lower face
    c = jnp.sqrt(1 + sig ** 2)
    normal = (sig * ft_trial + fn_trial) / c   # F.n, n = (sig, -1) / c pointing into the skin
    tangential = (ft_trial - sig * fn_trial) / c   # F.t, t = (1, sig) / c
    sticks = jnp.abs(tangential) <= mu * law.load_term(jnp.maximum(normal, 0.0))
    sign = jnp.sign(tangential)
    x_c, ys_new = x_pred, ys_pred
    for _ in range(n_iter):   # slip: F.t = sign mu F.n with the node on the surface, i.e. ft = fn (g + s mu) / (1 - s mu g)
        fn_k = jnp.maximum(my * (y_pred - ys_new) / dt2, 0.0)
        g = -slope(x_c - shift)
        ft_k = fn_k * (g + sign * mu) / (1 - sign * mu * g)
        x_c = x_pred + ft_k * dt2 / mx
        ys_new = surface(x_c)
    x_c = jnp.where(sticks, x_stick, x_c)
    ys_new = jnp.where(sticks, ys_stick, ys_new)
    in_contact = touching & (y_pred > ys_new)
    x_new = jnp.where(in_contact, x_c, x_pred)
    y_new = jnp.where(in_contact, ys_new, y_pred)
    fn = jnp.where(in_contact, my * (y_pred - ys_new) / dt2, 0.0)
    ft = jnp.where(in_contact, jnp.where(sticks, ft_trial, ft_k), 0.0)
    state = jnp.where(in_contact, jnp.where(sticks, STICK, SLIP), SEPARATED).astype(jnp.int32)
    slip_rate = jnp.where(state == SLIP, jnp.abs(x_new - x_prev - dshift) / dt, 0.0)
    return x_new, y_new, fn, ft, state, slip_rate


def band(y, fs, lo=60.0, hi=500.0) -> float:
    f, P = scipy.signal.welch(y - y.mean(), fs, nperseg=min(len(y), int(fs * 0.05)), window="hann")
    m = (f >= lo) & (f <= hi)
    return float(np.sum(P[m]) * (f[1] - f[0]))


def run(preset: str, overrides: dict, tilted: bool):
    """One explicit run of ``preset`` with ``overrides``, with the tilted corrector or the shipped one."""
    cfg = load_config(preset=preset, overrides={"dynamic.solver": "explicit", **overrides, "output.figures": False})
    integrator.correct = correct_tilted if tilted else contact.correct
    jax.clear_caches()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return run_dynamic(cfg, progress=False), cfg
    finally:
        integrator.correct = contact.correct


def compare(preset: str, overrides: dict) -> dict:
    """Per signal: the 60-500 Hz power with the tilted law over the shipped one, and both means."""
    out = {}
    for tilted in (False, True):
        ds, cfg = run(preset, overrides, tilted)
        t = ds["time"].values
        sel = t >= cfg.spectrum.start_time
        fs = 1.0 / (t[1] - t[0])
        out[tilted] = {k: (float(ds[k].values[sel].mean()), band(ds[k].values[sel], fs)) for k in SIGNALS}
    return {k: {"band_ratio": out[True][k][1] / out[False][k][1], "mean": out[True][k][0],
                "mean_shipped": out[False][k][0]} for k in SIGNALS}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--main", action="store_true", help="also the main job's section (about 10 min a run)")
    args = ap.parse_args()
    print("| case | " + " | ".join(f"{k}, 60-500 Hz power, tilted / shipped" for k in SIGNALS) + " |")
    print("|---|" + "---|" * len(SIGNALS))
    for label, preset, ov in CASES + ([MAIN] if args.main else []):
        t0 = time.perf_counter()
        r = compare(preset, ov)
        print(f"| {label} | " + " | ".join(f"{r[k]['band_ratio']:.3f}" for k in SIGNALS) +
              f" |   ({time.perf_counter() - t0:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
