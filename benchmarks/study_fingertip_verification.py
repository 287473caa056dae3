"""The verification numbers of docs/theory/fingertip.md: viscoelastic skin and fluid core.

Prints the measured errors of the checks that tests/test_viscoelastic.py and tests/test_fluid_core.py
bound, on the same small configurations, plus the loss factor of the calibrated Prony series.

    python benchmarks/study_fingertip_verification.py
"""
from __future__ import annotations

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402

from ridgedyn.config import load_config  # noqa: E402
from ridgedyn.fem.model import build_model  # noqa: E402
from ridgedyn.physics import fluid_core  # noqa: E402
from ridgedyn.physics.damping import modal_damping_ratio, rayleigh_coefficients  # noqa: E402
from ridgedyn.physics.viscoelastic import from_material  # noqa: E402
from ridgedyn.solvers.run import build_setup, run_dynamic, summarize  # noqa: E402

SLIDE = {"geometry.n_ridges": 4, "dynamic.solver": "explicit", "friction.mu_static": 0.4, "friction.mu_kinetic": 0.2, "dynamic.duration": 0.01,
         "loading.ramp_time": 3e-3, "scan.ramp_time": 1e-3}


def material() -> None:
    series = from_material(load_config(overrides={"material.model": "prony"}).material)
    alpha, beta = rayleigh_coefficients(0.05, 100.0, 20000.0)
    print(f"Prony g = {series.g}, tau = {series.tau} s, g_inf = {series.g_inf:.4f}")
    print("triangle-cycle loss:", {T: round(series.triangle_cycle_loss(T), 3) for T in (0.005, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)})
    print(f"{'f (Hz)':>8s} {'E1/E0':>7s} {'tan d':>7s} {'zeta~tan/2':>10s} {'Rayleigh zeta':>13s}")
    for f in (10, 60, 100, 250, 500, 1000, 2000, 3220, 5000, 10000):
        w = 2 * np.pi * f
        s, l = series.complex_modulus(w)
        print(f"{f:8.0f} {s:7.3f} {l / s:7.4f} {0.5 * l / s:10.4f} {modal_damping_ratio(w, alpha, beta):13.4f}")


def sensitivity() -> None:
    from ridgedyn.physics.viscoelastic import calibrate_magnitudes

    for lo, hi in ((0.02, 1.0), (0.01, 3.0), (0.05, 0.5)):
        s = calibrate_magnitudes(t_load=tuple(np.logspace(np.log10(lo), np.log10(hi), 7)))
        print(f"fit over {lo:g}-{hi:g} s: g = {np.round(s.g, 3)}, g_inf = {s.g_inf:.3f}")
    cfg = load_config(preset="dynamic", overrides={"core.model": "fluid", "dynamic.solver": "explicit"})
    su = build_setup(cfg)
    fl = su.system.fluid
    w_fluid = float(np.sqrt(fl.kappa * fl.bmb))
    print(f"default mesh, water: fluid rank-one frequency sqrt(kappa B.M^-1 B) = {w_fluid:.3g} rad/s, "
          f"skin omega_max = {su.omega_max:.3g} rad/s: an explicit fluid term would need a {w_fluid / su.omega_max:.1f}x "
          f"smaller step; dt = {su.dt:.4g} s")


def balances() -> None:
    print(f"{'run (4 ridges, 10 ms stick-slip)':44s} {'balance':>9s} {'identity':>9s} {'impact':>9s} {'visc/diss':>9s} {'pA/Fn-1':>9s}")
    for name, over in (("elastic, rigid", {}), ("prony, rigid", {"material.model": "prony"}),
                       ("elastic, fluid (displacement)", {"core.model": "fluid"}),
                       ("prony, fluid (displacement)", {"material.model": "prony", "core.model": "fluid"}),
                       ("elastic, fluid (force 0.1 N)", {"core.model": "fluid", "loading.mode": "force",
                                                         "loading.normal_force": 0.1})):
        ds = run_dynamic(load_config(preset="dynamic", overrides={**SLIDE, **over}), progress=False)
        s = summarize(ds)
        diss = sum(float(ds[v].values[-1]) for v in ("damping_dissipated", "friction_dissipated", "impact_dissipated"))
        visc = s["viscous_dissipated"]
        late = ds["time"].values > 8e-3
        pa = float(ds["pressure"].values[late].mean() * ds.attrs["core_area"] / ds["normal_force"].values[late].mean()) - 1
        print(f"{name:44s} {s['max_energy_balance_error']:9.2e} {s['energy_identity_error']:9.2e} "
              f"{s['impact_fraction']:9.2e} {visc / (diss + visc):9.3f} {pa:9.2e}")


def fluid() -> None:
    cfg = load_config(preset="dynamic", overrides={"geometry.n_ridges": 2, "core.model": "fluid", "dynamic.solver": "explicit"})
    model = build_model(cfg)
    for bulk in (1e3, 2.2e9):
        c = cfg.replace(**{"core.fluid_bulk_modulus": bulk, "dynamic.damping_ratio": 0.0, "dynamic.sample_rate": 40000.0,
                           "dynamic.chunk_samples": 2000})
        f_ref, modes = fluid_core.skin_modes(model, c.core, 3, lumped=True, return_modes=True)
        f1 = float(f_ref[0])
        c = c.replace(**{"dynamic.duration": 20 / f1})
        su = build_setup(c, model).with_system(apex_y=build_setup(c, model).system.apex_y + 1.0)
        u0 = modes[:, 0] * 1e-6 / np.abs(modes[:, 0]).max()
        ds = run_dynamic(c, setup=su, initial_state=su.system.initial_state(u0=u0), progress=False)
        E = ds["kinetic"].values + ds["strain"].values
        p, t = ds["pressure"].values, ds["time"].values
        i = np.nonzero((p[:-1] < 0) & (p[1:] >= 0))[0]
        tc = t[i] - p[i] * (t[i + 1] - t[i]) / (p[i + 1] - p[i])
        f_meas = 1.0 / np.mean(np.diff(tc))
        print(f"K_f = {bulk:.3g} Pa: modes {np.round(f_ref, 2)} Hz; explicit run {f_meas:.2f} Hz "
              f"({f_meas / f1 - 1:+.2e}); energy drift {np.abs(E - E[0]).max() / E[0]:.1e}; "
              f"fluid share of E0 {ds['fluid_energy'].values.max() / E[0]:.3f}")
    rigid = fluid_core.skin_modes(model, load_config(preset="dynamic", overrides={"geometry.n_ridges": 2}).core, 3,
                                  lumped=True)
    print(f"rigid base, same mesh: {np.round(rigid, 2)} Hz")


if __name__ == "__main__":
    material()
    sensitivity()
    fluid()
    balances()
