"""Experiments A-F of ``reproduce thesis``: they run the quasi-static cascade and return data, nothing else.

Each ``experiment_*`` function takes a :class:`Runner` and the base configuration and returns a
dict of datasets, summaries and arrays (SI units); the numbers the verdicts judge are derived from
those by pure functions here. No file is written and no verdict is made in this module.

Experiments (thesis figure numbers):

A. Figures 8-9: the default run (flat, mu = 0.2, 2 um), stepping and event-driven.
B. Figures 10-11: tip normal forces versus indentation 0-6 um, flat and curved.
C. Figures 12-14: lambda versus mu (0.1-0.5) and versus indentation (1-5 um), flat versus curved;
   summed normal force over 200 iterations.
D. Figures 15-17: lambda and transition versus skin thickness (1/32-1/4 in, 8 and 20 ridges) and
   versus ridge period (1/150-1/50 in).
E. Figures 18-20: reversal at iteration 100.
F. Mesh dependence: point (triangle) tips versus rounded tips with a rigid contact patch (the
   ``converged`` preset) over four tip refinements.
"""
from __future__ import annotations

import time

import numpy as np

from ridgedyn.config import INCH, Config, load_config

from quasistatic.metrics import SlipEvents, slip_events, slip_wavelength
from quasistatic.results import simulate, summary, tip_system, to_dataset

#: Static friction coefficients of the lambda-versus-mu sweep (Fig. 12).
MUS = [0.1, 0.2, 0.3, 0.4, 0.5]
#: Middle-tip indentations (m) of the lambda-versus-indentation sweep (Fig. 13).
INDENTATIONS = [1e-6, 2e-6, 3e-6, 4e-6, 5e-6]
#: Indentations (m) of the normal-force study (Figs. 10-11).
FORCE_DEPTHS = np.arange(0, 7) * 1e-6
#: Skin thicknesses (m) of Figs. 15-16.
THICKNESSES = [INCH / 32, INCH / 16, INCH / 8, INCH / 4]
#: Ridge periods pwd (m) of Fig. 17.
RIDGE_PERIODS = [INCH / 150, INCH / 128, INCH / 80, INCH / 64, INCH / 50]
#: Loading curvatures of experiment C (label -> overrides).
CURVES = {"flat": {"loading.curvature": "flat"}, "curved (thesis rule, R = 5 mm)": {"loading.curvature": "thesis"},
          "geometric (rigid circle, R = 5 mm)": {"loading.curvature": "geometric"}}
#: Tip refinements of the mesh study (F).
TIP_REFINEMENTS = (0, 2, 4, 6)
#: Iteration after which the surface reverses in experiment E.
REVERSE_AT = 100


class Runner:
    """Runs the cascade, caching models and tip systems by mesh-relevant configuration."""

    def __init__(self, progress: bool):
        self.cache = {}
        self.progress = progress
        self.t0 = time.perf_counter()
        self.runs = 0

    def model(self, cfg: Config):
        from ridgedyn.fem.model import build_model

        key = (cfg.to_dict()["geometry"].__repr__(), cfg.to_dict()["mesh"].__repr__(),
               cfg.to_dict()["material"].__repr__(), cfg.contact.patch_halfwidth)
        if key not in self.cache:
            m = build_model(cfg)
            self.cache[key] = (m, tip_system(cfg, m))
        return self.cache[key]

    def run(self, cfg: Config, method: str = "stepping"):
        """``(dataset, summary)`` of one cascade run with ``quasistatic.method = method``."""
        cfg = cfg.replace(**{"quasistatic.method": method})
        m, sysm = self.model(cfg)
        ds = to_dataset(simulate(cfg, m, sysm), cfg, m.tip_x)
        self.runs += 1
        return ds, summary(ds)

    def both(self, cfg: Config):
        """``((ds, summary) stepping, (ds, summary) event)``."""
        return self.run(cfg, "stepping"), self.run(cfg, "event")

    def log(self, msg: str):
        if self.progress:
            print(f"[{time.perf_counter() - self.t0:6.1f} s] {msg}", flush=True)


def rank_trend(x, y) -> float:
    """Sign-robust monotonic trend: Spearman-like rank correlation of the finite points (nan if < 3)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return float("nan")
    rx = np.argsort(np.argsort(x[ok]))
    ry = np.argsort(np.argsort(y[ok]))
    if np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


def experiment_a(R: Runner, base: Config) -> dict:
    """The default run, stepping and event-driven: ``ds``, ``s`` (stepping) and ``ds_event``, ``s_event``."""
    (ds, s), (dse, se) = R.both(base)
    return dict(ds=ds, s=s, ds_event=dse, s_event=se, velocity=base.scan.velocity)


def normal_force_numbers(depths: np.ndarray, fn: dict) -> dict:
    """Linearity, mirror symmetry and force scale of the tip normal forces ``fn[curv]`` (n_depth, n_ridges) in N.

    Returns
    -------
    dict
        ``sums`` (n_depth,) flat sums (N), ``slope`` (N/m, least squares), ``linearity_error`` (max
        deviation of the sums from the line through 0, relative), ``symmetry_error`` /
        ``symmetry_error_curved`` (max |Fn1 - Fn_n| / max |Fn|), ``indentation_026N`` and
        ``indentation_129N`` (m of indentation giving 0.26 N and 1.29 N summed).
    """
    Ff = fn["flat"]
    sums = Ff.sum(1)
    slope = np.polyfit(depths, sums, 1)[0]
    return dict(sums=sums, slope=float(slope),
                linearity_error=float(np.max(np.abs(sums - slope * depths)) / np.abs(sums).max()),
                symmetry_error=float(np.max(np.abs(Ff[:, 0] - Ff[:, -1])) / np.abs(Ff).max()),
                symmetry_error_curved=float(np.max(np.abs(fn["thesis"][:, 0] - fn["thesis"][:, -1]))
                                            / np.abs(fn["thesis"]).max()),
                indentation_026N=0.26 / abs(slope), indentation_129N=1.29 / abs(slope))


def experiment_b(R: Runner, base: Config) -> dict:
    """Tip normal forces after the compression step versus indentation: ``depths`` (m), ``fn[curv]`` (n_depth, n_ridges) N."""
    fn = {}
    for curv in ("flat", "thesis"):
        F = []
        for dlt in FORCE_DEPTHS:
            cfg = base.replace(**{"loading.indentation": float(dlt), "loading.curvature": curv,
                                  "quasistatic.iterations": 2})
            ds, _ = R.run(cfg)
            F.append(ds["tip_fn"].values[0])
        fn[curv] = np.array(F)
    return dict(depths=FORCE_DEPTHS, fn=fn, n_ridges=base.geometry.n_ridges, **normal_force_numbers(FORCE_DEPTHS, fn))


def experiment_c(R: Runner, base: Config) -> dict:
    """lambda versus mu and versus indentation per curvature, the curved default run, the geometric contact count."""
    lam_mu = {}
    for name, ov in CURVES.items():
        res = [R.both(base.replace(**ov, **{"friction.mu_static": mu, "friction.mu_kinetic": min(mu, 0.2)}))
               for mu in MUS]
        lam_mu[name] = {"stepping": [r[0][1]["slip_wavelength"] for r in res],
                        "event": [r[1][1]["slip_wavelength"] for r in res],
                        "event_cascade": [r[1][1]["cascade_wavelength"] for r in res]}
    R.log("C lambda vs mu done")
    lam_d = {}
    for name in list(CURVES)[:2]:
        res = [R.both(base.replace(**CURVES[name], **{"loading.indentation": dl})) for dl in INDENTATIONS]
        lam_d[name] = {"stepping": [r[0][1]["slip_wavelength"] for r in res],
                       "event": [r[1][1]["slip_wavelength"] for r in res]}
    R.log("C lambda vs indentation done")
    dsC, sC = R.run(base.replace(**{"loading.curvature": "thesis"}))
    dsG, _ = R.run(base.replace(**CURVES["geometric (rigid circle, R = 5 mm)"]))
    fl = lam_mu["flat"]
    return dict(mus=MUS, indentations=INDENTATIONS, lambda_vs_mu=lam_mu, lambda_vs_indentation=lam_d,
                ds_curved=dsC, s_curved=sC, geometric_ridges_in_contact=int(np.sum(np.array(dsG["in_contact"].values))),
                trend_mu=(rank_trend(MUS, fl["stepping"]), rank_trend(MUS, fl["event"])),
                trend_indentation=rank_trend(INDENTATIONS, lam_d["flat"]["event"]))


def experiment_d(R: Runner, base: Config) -> dict:
    """lambda and transition versus thickness (8 and 20 ridges) and lambda versus ridge period.

    Returns
    -------
    dict
        ``thickness``: columns ``thickness_m``, ``n{8,20}_{stepping,event}_{lambda,transition}_m`` (nan: none);
        ``periods`` (m); ``width``: ``stepping``, ``event`` lambda arrays (m).
    """
    dres = {}
    for nrid in (8, 20):
        dres[nrid] = [R.both(base.replace(**{"geometry.skin_thickness": th, "geometry.n_ridges": nrid}))
                      for th in THICKNESSES]
    R.log("D thickness done")
    cols = {"thickness_m": np.array(THICKNESSES)}
    for nrid, res in dres.items():
        for j, meth in enumerate(("stepping", "event")):
            cols[f"n{nrid}_{meth}_lambda_m"] = np.array([r[j][1]["slip_wavelength"] or np.nan for r in res])
            cols[f"n{nrid}_{meth}_transition_m"] = np.array([r[j][1]["transition_distance"] or np.nan for r in res])
    wres = [R.both(base.replace(**{"geometry.ridge_period": w})) for w in RIDGE_PERIODS]
    R.log("D width done")
    lw_s = np.array([r[0][1]["slip_wavelength"] or np.nan for r in wres])
    lw_e = np.array([r[1][1]["slip_wavelength"] or np.nan for r in wres])
    return dict(thickness=cols, periods=np.array(RIDGE_PERIODS), width=dict(stepping=lw_s, event=lw_e))


def experiment_e(R: Runner, base: Config, ds_default) -> dict:
    """Reversal at iteration 100: lambda before/after, mean Ft/Fn and change of the summed normal force before/after."""
    dsE, sE = R.run(base.replace(**{"quasistatic.reverse_at_iteration": REVERSE_AT}))
    ev = slip_events(dsE["slipped"].values, dsE["surface_travel"].values)
    rev_travel = float(dsE["surface_travel"].values[REVERSE_AT - 1])
    before = ev.travel <= rev_travel
    ev_b = SlipEvents(ev.ridge[before], ev.row[before], ev.travel[before], ev.surface[before])
    ev_a = SlipEvents(ev.ridge[~before], ev.row[~before], ev.travel[~before] - rev_travel, ev.surface[~before])
    n = dsE.sizes["ridge"]
    wb = slip_wavelength(ev_b, n, rev_travel, base.quasistatic.step)
    wa = slip_wavelength(ev_a, n, float(dsE["surface_travel"].values[-1]) - rev_travel, base.quasistatic.step)
    # mirror: Ft/Fn and the change of the summed normal force flip sign after the reversal
    r = dsE["force_ratio"].values
    fs = dsE["tip_fn"].sum("ridge").values
    win_b, win_a = slice(50, REVERSE_AT), slice(150, None)
    return dict(ds=dsE, s=sE, ds_default=ds_default, lambda_before=wb.value, lambda_after=wa.value,
                mean_ratio_before=float(r[win_b].mean()), mean_ratio_after=float(r[win_a].mean()),
                mean_dsumfn_before=float((fs[win_b] - fs[0]).mean()), mean_dsumfn_after=float((fs[win_a] - fs[0]).mean()),
                step=base.quasistatic.step)


def experiment_f(R: Runner) -> dict:
    """Mesh study: one row per (tips, tip refinement) and the last-refinement change of the summed force per tip kind."""
    rows = []
    for preset, label in ((None, "triangle point tips"), ("converged", "rounded tips + rigid patch (converged preset)")):
        for tr in TIP_REFINEMENTS:
            cfg = load_config(preset=preset, overrides={"mesh.tip_refinement": tr})
            m, _ = R.model(cfg)
            (dss, ss), (dse, se) = R.both(cfg)
            rows.append(dict(tips=label, tip_refinement=tr, dofs=int(m.fe.ndof), h_min=float(m.skin.h_min),
                             sum_fn=ss["sum_normal_force_initial"], lambda_stepping=ss["slip_wavelength"],
                             lambda_event=se["slip_wavelength"], period_event=se["slip_pattern_period"],
                             cascade_event=se["cascade_wavelength"]))
    tri = [r for r in rows if r["tips"].startswith("triangle")]
    rnd = [r for r in rows if not r["tips"].startswith("triangle")]
    return dict(rows=rows, point=tri, rounded=rnd, drift_point=last_change(tri), drift_rounded=last_change(rnd))


def last_change(rows: list[dict]) -> float:
    """Relative change of ``sum_fn`` between the last two refinements."""
    return abs(rows[-1]["sum_fn"] - rows[-2]["sum_fn"]) / abs(rows[-1]["sum_fn"])
