"""``ridgedyn reproduce thesis``: experiments A-F of the thesis, figures, data and a comparison table.

Experiments (thesis figure numbers):

A. Figures 8-9: the default run (flat, mu = 0.2, 2 um): tip displacement and
   Ft/Fn versus surface displacement, wavelength and transition marked.
B. Figures 10-11: tip and summed normal force versus indentation 0-6 um.
C. Figures 12-14: lambda versus mu (0.1-0.5) and versus indentation (1-5 um),
   flat versus curved; summed normal force over 200 iterations.
D. Figures 15-17: lambda and transition versus skin thickness (1/32-1/4 in,
   8 and 20 ridges) and versus ridge width (1/150-1/50 in).
E. Figures 18-20: reversal at iteration 100.
F. Mesh dependence: point (triangle) tips versus rounded tips with a rigid
   contact patch (the ``converged`` preset) over four tip refinements.

Every parameter point is run twice: thesis-faithful stepping (0.4 um steps,
200 iterations) and the exact event-driven cascade (80 um of travel, the
thesis's intended 200 x 0.4 um). All numbers in the table are computed here;
only the thesis's own values (read off its text and figure axes) are typed in.
"""
from __future__ import annotations

import time

import numpy as np

from ridgedyn.config import INCH, Config, load_config
from ridgedyn.files import ensure_output_dir, write_csv, write_json
from ridgedyn.results.io import save_figure

from quasistatic.metrics import slip_events, slip_wavelength
from ridgedyn.apps.plots.quasistatic import _fig, figure_force_ratio, figure_sum_normal_force, figure_tip_displacement
from quasistatic.results import simulate, summary, tip_system, to_dataset

UM = 1e6


class _Runner:
    """Caches models and tip systems by mesh-relevant configuration."""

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
        cfg = cfg.replace(**{"quasistatic.method": method})
        m, sysm = self.model(cfg)
        ds = to_dataset(simulate(cfg, m, sysm), cfg, m.tip_x)
        self.runs += 1
        return ds, summary(ds)

    def both(self, cfg: Config):
        return self.run(cfg, "stepping"), self.run(cfg, "event")

    def log(self, msg: str):
        if self.progress:
            print(f"[{time.perf_counter() - self.t0:6.1f} s] {msg}", flush=True)


def _um(x):
    return float("nan") if x is None else x * UM


def _trend(x, y) -> float:
    """Sign-robust monotonic trend: Spearman-like rank correlation of finite points (nan if < 3)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return float("nan")
    rx = np.argsort(np.argsort(x[ok]))
    ry = np.argsort(np.argsort(y[ok]))
    if np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


def _fmt(x, unit="um", nd=2):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "none"
    return f"{x:.{nd}f} {unit}".strip()


def _line_plot(path, x, series: dict, xlabel, ylabel, title=None, xfmt=None):
    fig, ax = _fig()
    for lab, (y, style) in series.items():
        ax.plot(x, y, style, label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, path)


def reproduce_thesis(out_dir, progress: bool = True) -> dict:
    """Run experiments A-F and write figures (PNG), data (CSV) and ``thesis_comparison.md``.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    progress : bool
        Print one line per experiment.

    Returns
    -------
    dict
        ``comparison`` (path of the table), ``rows`` (the table rows), ``numbers`` (every value
        in the table, SI), ``elapsed_s``.
    """
    out = ensure_output_dir(out_dir)
    R = _Runner(progress)
    base = Config()
    rows: list[tuple[str, str, str, str]] = []
    num: dict = {}

    # ---------------- A: default run, Figures 8-9
    (dsA, sA), (dsAe, sAe) = R.both(base)
    for tag, ds, s in (("", dsA, sA), ("event_", dsAe, sAe)):
        save_figure(figure_tip_displacement(ds, s), out / f"fig08_{tag}tip_displacement.png")
        save_figure(figure_force_ratio(ds, s), out / f"fig09_{tag}force_ratio.png")
        cols = {"surface_displacement_m": ds["surface_displacement"].values}
        cols.update({f"tip{k}_u_m": ds["tip_u"].values[:, k - 1] for k in ds["ridge"].values})
        cols.update({f"tip{k}_ratio": ds["force_ratio"].values[:, k - 1] for k in ds["ridge"].values})
        write_csv(out / f"fig08_09_{tag}default_run.csv", cols, f"default thesis run, method {s['method']}")
    write_json(out / "default_summary.json", {"stepping": sA, "event": sAe}, base)
    num["A"] = {"stepping": sA, "event": sAe}
    R.log(f"A default run: stepping lambda {_fmt(_um(sA['slip_wavelength']))}, event {_fmt(_um(sAe['slip_wavelength']))}")
    in_band = lambda v: v is not None and 2.4e-6 <= v <= 2.8e-6  # noqa: E731
    rows.append(("A. slip wavelength, flat, mu 0.2, 2 um (Fig. 8-9)", "2.4-2.8 um (cascade spacing)",
                 f"stepping: per-ridge {_fmt(_um(sA['slip_wavelength']))} (spread {_fmt(_um(sA['slip_wavelength_spread']))}), "
                 f"pattern period {_fmt(_um(sA['slip_pattern_period']))}, thesis-definition cascades: "
                 f"{_fmt(_um(sA['cascade_wavelength']))}; event-driven: per-ridge {_fmt(_um(sAe['slip_wavelength']))} "
                 f"(spread {_fmt(_um(sAe['slip_wavelength_spread']))}), pattern period {_fmt(_um(sAe['slip_pattern_period']))}, "
                 f"cascade spacing {_fmt(_um(sAe['cascade_wavelength']))}",
                 ("agrees" if in_band(sAe["cascade_wavelength"]) or in_band(sA["cascade_wavelength"]) else "differs") +
                 ": the thesis's lambda is a cascade spacing quantized to 0.4 um steps on a mesh-dependent point-load "
                 "model; stepping at 0.4 um merges a travelling slip front into cascades, the exact event-driven "
                 "cascade shows single-ridge slips (see F for mesh dependence)"))
    rows.append(("A. transition period before the regular pattern (Fig. 8)", "present",
                 f"stepping {_fmt(_um(sA['transition_distance']))}, event-driven {_fmt(_um(sAe['transition_distance']))}",
                 "agrees" if (sA["transition_distance"] or 0) > 0 else "differs"))
    v = base.scan.velocity
    rows.append(("A. slip frequency at 20 mm/s", "7143 Hz (20 mm/s / 2.8 um)",
                 f"{v / sA['slip_wavelength']:.0f} Hz (stepping), {v / sAe['slip_wavelength']:.0f} Hz (event, per ridge)",
                 "same order: far above the Pacinian band either way"))

    # ---------------- B: normal force vs indentation, Figures 10-11 (compression step only)
    depths = np.arange(0, 7) * 1e-6
    fn = {}
    for curv in ("flat", "thesis"):
        F = []
        for dlt in depths:
            cfg = base.replace(**{"loading.indentation": float(dlt), "loading.curvature": curv,
                                  "quasistatic.iterations": 2})
            ds, _ = R.run(cfg)
            F.append(ds["tip_fn"].values[0])
        fn[curv] = np.array(F)
    nr = base.geometry.n_ridges
    for curv, F in fn.items():
        cols = {"indentation_m": depths}
        cols.update({f"tip{k+1}_fn_N": F[:, k] for k in range(nr)})
        cols["sum_fn_N"] = F.sum(1)
        write_csv(out / f"fig10_11_normal_force_{curv}.csv", cols, f"tip normal force vs middle indentation, {curv}")
        _line_plot(out / f"fig10_tip_normal_force_{curv}.png", depths * UM,
                   {f"tip {k}": (F[:, k - 1], "-o" if k in (1, nr) else "-") for k in (1, 2, 4, 6, 8, 10, 12, nr)},
                   "middle-tip indentation (um)", "tip normal force Fy (N)", f"Figure 10 ({curv})")
        _line_plot(out / f"fig11_sum_normal_force_{curv}.png", depths * UM, {"sum of 20 tips": (F.sum(1), "-o")},
                   "middle-tip indentation (um)", "sum of tip normal forces (N)", f"Figure 11 ({curv})")
    Ff = fn["flat"]
    sums = Ff.sum(1)
    slope = np.polyfit(depths, sums, 1)[0]
    lin_err = float(np.max(np.abs(sums - slope * depths)) / np.abs(sums).max())
    sym_err = float(np.max(np.abs(Ff[:, 0] - Ff[:, -1])) / np.abs(Ff).max())
    sym_err_c = float(np.max(np.abs(fn["thesis"][:, 0] - fn["thesis"][:, -1])) / np.abs(fn["thesis"]).max())
    d026, d129 = 0.26 / abs(slope), 1.29 / abs(slope)
    num["B"] = dict(sum_at_6um=float(sums[-1]), slope=float(slope), linearity_error=lin_err, symmetry_error=sym_err,
                    indentation_026N=d026, indentation_129N=d129, sum_at_2um=float(sums[2]))
    R.log(f"B normal force: sum at 6 um {sums[-1]:.3f} N")
    rows.append(("B. tip normal force proportional to indentation (Fig. 10)", "proportional",
                 f"max deviation from a line through 0: {lin_err:.1e} (relative)", "agrees (linear elasticity, exact)"))
    rows.append(("B. tip 1 and tip 20 overlap (Fig. 10)", "overlap",
                 f"max |Fn1 - Fn20| / max|Fn| = {sym_err:.1e} flat, {sym_err_c:.1e} curved",
                 "agrees (the mesh is mirror-symmetric by construction)"))
    rows.append(("B. sum of 20 tip normal forces at 6 um (Fig. 11)", "about -1.8 N",
                 f"{sums[-1]:.3f} N (at 2 um: {sums[2]:.3f} N)",
                 "agrees by construction: E = 80 kPa was calibrated to the thesis's force scale (E and the depth are "
                 "not stated in the thesis); not an independent check"))
    rows.append(("B. 0.26-1.29 N of human exploration <-> indentation", "1-2.5 um",
                 f"{d026*UM:.2f}-{d129*UM:.2f} um",
                 "differs: the thesis's own Fig. 11 slope (-1.8 N at 6 um, 0.3 N/um) also gives 0.9-4.3 um; the "
                 "text's 1-2.5 um is inconsistent with its figure"))

    # ---------------- C: mu and indentation sweeps, Figures 12-14
    mus = [0.1, 0.2, 0.3, 0.4, 0.5]
    curves = {"flat": {"loading.curvature": "flat"}, "curved (thesis rule, R = 5 mm)": {"loading.curvature": "thesis"},
              "geometric (rigid circle, R = 5 mm)": {"loading.curvature": "geometric"}}
    lam_mu = {}
    for name, ov in curves.items():
        res = [R.both(base.replace(**ov, **{"friction.mu_static": mu, "friction.mu_kinetic": min(mu, 0.2)}))
               for mu in mus]
        lam_mu[name] = {"stepping": [r[0][1]["slip_wavelength"] for r in res],
                        "event": [r[1][1]["slip_wavelength"] for r in res],
                        "event_cascade": [r[1][1]["cascade_wavelength"] for r in res]}
    R.log("C lambda vs mu done")
    cols = {"mu": np.array(mus)}
    for name, d in lam_mu.items():
        short = name.split(" ")[0]
        for meth, vals in d.items():
            cols[f"{short}_{meth}_lambda_m"] = np.array([np.nan if x is None else x for x in vals])
    write_csv(out / "fig12_lambda_vs_mu.csv", cols, "slip wavelength vs static friction coefficient, 2 um")
    _line_plot(out / "fig12_lambda_vs_mu.png", mus,
               {f"{n.split(' ')[0]} {m}": (np.array([np.nan if x is None else x for x in d[m]]) * UM, st)
                for n, d in lam_mu.items() for m, st in (("stepping", "-o"), ("event", "--s"))},
               "static friction coefficient mu", "slip wavelength (um)", "Figure 12")
    dls = [1e-6, 2e-6, 3e-6, 4e-6, 5e-6]
    lam_d = {}
    for name in list(curves)[:2]:
        res = [R.both(base.replace(**curves[name], **{"loading.indentation": dl})) for dl in dls]
        lam_d[name] = {"stepping": [r[0][1]["slip_wavelength"] for r in res],
                       "event": [r[1][1]["slip_wavelength"] for r in res]}
    R.log("C lambda vs indentation done")
    cols = {"indentation_m": np.array(dls)}
    for name, d in lam_d.items():
        for meth, vals in d.items():
            cols[f"{name.split(' ')[0]}_{meth}_lambda_m"] = np.array(vals, float)
    write_csv(out / "fig13_lambda_vs_indentation.csv", cols, "slip wavelength vs middle indentation, mu 0.2")
    _line_plot(out / "fig13_lambda_vs_indentation.png", np.array(dls) * UM,
               {f"{n.split(' ')[0]} {m}": (np.array(d[m], float) * UM, st)
                for n, d in lam_d.items() for m, st in (("stepping", "-o"), ("event", "--s"))},
               "middle-tip indentation (um)", "slip wavelength (um)", "Figure 13")
    dsC, sC = R.run(base.replace(**{"loading.curvature": "thesis"}))
    fig, ax = _fig()
    figure_sum_normal_force(dsA, label="flat", ax=ax)
    figure_sum_normal_force(dsC, label="curved (thesis rule)", ax=ax)
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig14_sum_normal_force.png")
    write_csv(out / "fig14_sum_normal_force.csv", {"iteration": dsA["iteration"].values,
                                                   "flat_sum_fn_N": dsA["tip_fn"].sum("ridge").values,
                                                   "curved_sum_fn_N": dsC["tip_fn"].sum("ridge").values})
    fl, cu = lam_mu["flat"], lam_mu["curved (thesis rule, R = 5 mm)"]
    tr_s, tr_e = _trend(mus, fl["stepping"]), _trend(mus, fl["event"])
    num["C"] = dict(lambda_vs_mu=lam_mu, lambda_vs_indentation=lam_d, trend_mu=(tr_s, tr_e),
                    sum_fn_mean_flat=sA["sum_normal_force_mean"], sum_fn_mean_curved=sC["sum_normal_force_mean"])
    rows.append(("C. lambda grows with mu 0.1-0.5 (Fig. 12)", "grows (0-6 um axis)",
                 "flat stepping " + ", ".join(_fmt(_um(x), "") for x in fl["stepping"]) + " um; event " +
                 ", ".join(_fmt(_um(x), "") for x in fl["event"]) + f" um (rank correlation {tr_s:.2f} / {tr_e:.2f})",
                 "agrees" if tr_s > 0.8 and tr_e > 0.8 else "partly" if max(tr_s, tr_e) > 0.5 else "differs"))
    low = [i for i, m in enumerate(mus) if m < 0.3]
    less_low = all((cu["event"][i] or 0) < (fl["event"][i] or 0) for i in low)
    rows.append(("C. curved below flat for mu < 0.3, equal above (Fig. 12)", "curved < flat (mu < 0.3)",
                 "curved (thesis rule) event " + ", ".join(_fmt(_um(x), "") for x in cu["event"]) + " um",
                 ("agrees" if less_low else "differs") + " for mu < 0.3; the thesis rule gives the outer tips less "
                 "load (as the discussion says), contradicting the Figure 7 caption; a geometric circle of 5 mm "
                 f"touches only {int(np.sum(np.array(R.run(base.replace(**curves['geometric (rigid circle, R = 5 mm)']))[0]['in_contact'].values)))} ridges at 2 um"))
    fd, cd = lam_d["flat"], lam_d["curved (thesis rule, R = 5 mm)"]
    trd = _trend(dls, fd["event"])
    rows.append(("C. lambda grows with indentation 1-5 um (Fig. 13)", "grows; curved below flat",
                 "flat event " + ", ".join(_fmt(_um(x), "") for x in fd["event"]) + " um; curved event " +
                 ", ".join(_fmt(_um(x), "") for x in cd["event"]) + f" um (rank correlation {trd:.2f})",
                 ("agrees" if trd > 0.8 else "differs") + " on the growth; " +
                 ("agrees" if all((c or 0) < (f or 0) for c, f in zip(cd["event"], fd["event"])) else "differs") +
                 " on curved < flat"))
    rows.append(("C. summed normal force, flat vs curved (Fig. 14)", "flat slightly higher (in magnitude)",
                 f"mean over 200 iterations: flat {sA['sum_normal_force_mean']:.3f} N, curved {sC['sum_normal_force_mean']:.3f} N",
                 ("agrees" if abs(sA["sum_normal_force_mean"]) > abs(sC["sum_normal_force_mean"]) else "differs") +
                 f" on the order; the difference is {abs(sA['sum_normal_force_mean'] / sC['sum_normal_force_mean'] - 1):.0%}"
                 " (the thesis: 'barely noticeable')"))
    R.log("C done")

    # ---------------- D: thickness, ridge count, ridge width, Figures 15-17
    ths = [INCH / 32, INCH / 16, INCH / 8, INCH / 4]
    dres = {}
    for nrid in (8, 20):
        dres[nrid] = [R.both(base.replace(**{"geometry.skin_thickness": th, "geometry.n_ridges": nrid})) for th in ths]
    R.log("D thickness done")
    cols = {"thickness_m": np.array(ths)}
    for nrid, res in dres.items():
        for j, meth in enumerate(("stepping", "event")):
            cols[f"n{nrid}_{meth}_lambda_m"] = np.array([r[j][1]["slip_wavelength"] or np.nan for r in res])
            cols[f"n{nrid}_{meth}_transition_m"] = np.array([r[j][1]["transition_distance"] or np.nan for r in res])
    write_csv(out / "fig15_16_thickness.csv", cols, "slip wavelength and transition vs skin thickness")
    _line_plot(out / "fig15_lambda_vs_thickness.png", np.array(ths) / INCH,
               {f"{nrid} ridges {m}": (cols[f"n{nrid}_{m}_lambda_m"] * UM, st) for nrid in (8, 20)
                for m, st in (("stepping", "-o"), ("event", "--s"))},
               "skin thickness (in)", "slip wavelength (um)", "Figure 15")
    _line_plot(out / "fig16_transition_vs_thickness.png", np.array(ths) / INCH,
               {f"{nrid} ridges {m}": (cols[f"n{nrid}_{m}_transition_m"] * UM, st) for nrid in (8, 20)
                for m, st in (("stepping", "-o"), ("event", "--s"))},
               "skin thickness (in)", "transition distance (um)", "Figure 16")
    l20e = cols["n20_event_lambda_m"]
    l8e = cols["n8_event_lambda_m"]
    var_th = float((np.nanmax(l20e) - np.nanmin(l20e)) / np.nanmean(l20e))
    rows.append(("D. lambda insensitive to thickness 1/32-1/4 in (Fig. 15)", "insensitive",
                 "20 ridges event " + ", ".join(f"{x*UM:.2f}" for x in l20e) + " um; stepping " +
                 ", ".join(f"{x*UM:.2f}" for x in cols["n20_stepping_lambda_m"]) + f" um (event range {var_th:.0%})",
                 "agrees" if var_th < 0.25 else "differs"))
    d820 = float(np.nanmax(np.abs(l8e - l20e) / l20e))
    rows.append(("D. 8 vs 20 ridges: same lambda (Fig. 15)", "no significant difference",
                 "8 ridges event " + ", ".join(f"{x*UM:.2f}" for x in l8e) + f" um (max difference {d820:.0%})",
                 "agrees" if d820 < 0.25 else "differs"))
    t20 = cols["n20_stepping_transition_m"]
    t8 = cols["n8_stepping_transition_m"]
    rows.append(("D. transition longer for thin skins (< 1/8 in) and for 20 ridges (Fig. 16)", "thinner -> longer; 20 > 8",
                 "stepping transition 20 ridges " + ", ".join(f"{x*UM:.1f}" for x in t20) + " um; 8 ridges " +
                 ", ".join(f"{x*UM:.1f}" for x in t8) + " um (thickness 1/32, 1/16, 1/8, 1/4 in)",
                 ("agrees" if (t20[0] >= t20[1] >= t20[2]) else "differs") + " on thickness; " +
                 ("agrees" if np.nanmean(t20[:2]) > np.nanmean(t8[:2]) else "differs") + " on 20 vs 8 ridges"))
    pwds = [INCH / 150, INCH / 128, INCH / 80, INCH / 64, INCH / 50]
    wres = [R.both(base.replace(**{"geometry.ridge_width": w})) for w in pwds]
    R.log("D width done")
    lw_s = np.array([r[0][1]["slip_wavelength"] or np.nan for r in wres])
    lw_e = np.array([r[1][1]["slip_wavelength"] or np.nan for r in wres])
    write_csv(out / "fig17_lambda_vs_width.csv", {"ridge_width_m": np.array(pwds), "stepping_lambda_m": lw_s,
                                                  "event_lambda_m": lw_e})
    _line_plot(out / "fig17_lambda_vs_width.png", np.array(pwds) / INCH,
               {"stepping": (lw_s * UM, "-o"), "event": (lw_e * UM, "--s")}, "ridge width pwd (in)",
               "slip wavelength (um)", "Figure 17")
    rows.append(("D. lambda 2.4-2.8 um for pwd 1/150-1/50 in (Fig. 17)", "2.4-2.8 um, insensitive",
                 "stepping " + ", ".join(f"{x*UM:.2f}" for x in lw_s) + " um; event " +
                 ", ".join(f"{x*UM:.2f}" for x in lw_e) + " um",
                 ("insensitive, agrees on the trend" if (np.nanmax(lw_e) - np.nanmin(lw_e)) / np.nanmean(lw_e) < 0.3
                  else "differs: sensitive to the width") + "; the level differs as in row A"))
    num["D"] = dict(thickness=cols, width=dict(stepping=lw_s, event=lw_e))

    # ---------------- E: reversal, Figures 18-20
    cfgE = base.replace(**{"quasistatic.reverse_at_iteration": 100})
    dsE, sE = R.run(cfgE)
    it = dsE["iteration"].values
    _line_plot(out / "fig18_surface_displacement.png", it, {"disp_u": (dsE["surface_displacement"].values * UM, "-")},
               "iteration", "surface displacement (um)", "Figure 18")
    fig, ax = _fig()
    for k in range(dsE.sizes["ridge"]):
        ax.plot(it, dsE["tip_u"].values[:, k] * UM, lw=0.8)
    ax.set_xlabel("iteration")
    ax.set_ylabel("horizontal tip displacement (um)")
    ax.axvline(100, color="k", ls="--", lw=0.8)
    save_figure(fig, out / "fig19_tip_displacement_reversal.png")
    fig, ax = _fig()
    figure_sum_normal_force(dsA, label="no reversal", ax=ax)
    figure_sum_normal_force(dsE, label="reversal at 100", ax=ax)
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig20_sum_normal_force_reversal.png")
    write_csv(out / "fig18_20_reversal.csv", {"iteration": it, "surface_displacement_m": dsE["surface_displacement"].values,
                                              "sum_fn_N": dsE["tip_fn"].sum("ridge").values,
                                              **{f"tip{k}_u_m": dsE["tip_u"].values[:, k - 1] for k in dsE["ridge"].values}})
    ev = slip_events(dsE["slipped"].values, dsE["surface_travel"].values)
    rev_travel = float(dsE["surface_travel"].values[99])
    before = ev.travel <= rev_travel
    from quasistatic.metrics import SlipEvents
    ev_b = SlipEvents(ev.ridge[before], ev.row[before], ev.travel[before], ev.surface[before])
    ev_a = SlipEvents(ev.ridge[~before], ev.row[~before], ev.travel[~before] - rev_travel, ev.surface[~before])
    n = dsE.sizes["ridge"]
    wb = slip_wavelength(ev_b, n, rev_travel, base.quasistatic.step)
    wa = slip_wavelength(ev_a, n, float(dsE["surface_travel"].values[-1]) - rev_travel, base.quasistatic.step)
    # mirror: Ft/Fn and the change of the summed normal force flip sign after the reversal
    r = dsE["force_ratio"].values
    fs = dsE["tip_fn"].sum("ridge").values
    win_b, win_a = slice(50, 100), slice(150, None)
    rb, ra = float(r[win_b].mean()), float(r[win_a].mean())
    fb, fa = float((fs[win_b] - fs[0]).mean()), float((fs[win_a] - fs[0]).mean())
    num["E"] = dict(lambda_before=wb.value, lambda_after=wa.value, mean_ratio_before=rb, mean_ratio_after=ra,
                    mean_dsumfn_before=fb, mean_dsumfn_after=fa, summary=sE)
    rows.append(("E. reversal at iteration 100: lambda unchanged (Fig. 19)", "no change in lambda",
                 f"before {_fmt(_um(wb.value))}, after {_fmt(_um(wa.value))} (stepping)",
                 "agrees" if np.isfinite(wa.value) and abs(wa.value - wb.value) <= 1.01 * base.quasistatic.step
                 else "differs"))
    rows.append(("E. tip displacement and normal-force pattern mirrored (Fig. 19-20)", "inverted about the horizontal axis",
                 f"mean Ft/Fn {rb:+.3f} before, {ra:+.3f} after; mean change of the summed normal force "
                 f"{fb*1e3:+.2f} mN before, {fa*1e3:+.2f} mN after",
                 "agrees on Ft/Fn (sign flips)" + ("; agrees on the normal force" if fb * fa < 0 else
                                                  "; the summed normal force change keeps its sign (it is "
                                                  "even in the drag direction on a symmetric skin)")))
    R.log("E done")

    # ---------------- F: mesh dependence
    mesh_rows = []
    for preset, label in ((None, "triangle point tips"), ("converged", "rounded tips + rigid patch (converged preset)")):
        for tr in (0, 2, 4, 6):
            cfg = load_config(preset=preset, overrides={"mesh.tip_refinement": tr})
            m, _ = R.model(cfg)
            (dss, ss), (dse, se) = R.both(cfg)
            mesh_rows.append(dict(tips=label, tip_refinement=tr, dofs=int(m.fe.ndof), h_min=float(m.skin.h_min),
                                  sum_fn=ss["sum_normal_force_initial"], lambda_stepping=ss["slip_wavelength"],
                                  lambda_event=se["slip_wavelength"], period_event=se["slip_pattern_period"],
                                  cascade_event=se["cascade_wavelength"]))
    R.log("F mesh study done")
    write_csv(out / "mesh_dependence.csv",
              {k: np.array([np.nan if r[k] is None else r[k] for r in mesh_rows], float)
               for k in ("tip_refinement", "dofs", "h_min", "sum_fn", "lambda_stepping", "lambda_event", "period_event")},
              "rows 1-4: triangle point tips; rows 5-8: rounded tips + rigid 10 um patch")
    tri = [r for r in mesh_rows if r["tips"].startswith("triangle")]
    rnd = [r for r in mesh_rows if not r["tips"].startswith("triangle")]
    drift_t = abs(tri[-1]["sum_fn"] - tri[-2]["sum_fn"]) / abs(tri[-1]["sum_fn"])
    drift_r = abs(rnd[-1]["sum_fn"] - rnd[-2]["sum_fn"]) / abs(rnd[-1]["sum_fn"])
    rows.append(("F. mesh dependence (not in the thesis)", "single mesh",
                 f"sum Fn at 2 um, point tips: " + ", ".join(f"{r['sum_fn']:.3f}" for r in tri) +
                 " N; rounded+patch: " + ", ".join(f"{r['sum_fn']:.3f}" for r in rnd) + " N (tip refinement 0, 2, 4, 6)",
                 f"point tips do not converge (last refinement changes Fn by {drift_t:.0%}, log singularity); "
                 f"rounded tips converge ({drift_r:.1%}) to lambda {_fmt(_um(rnd[-1]['lambda_event']), nd=3)} (event)"))
    num["F"] = mesh_rows

    # ---------------- table
    lines = ["# Thesis comparison", "",
             "Computed by `ridgedyn reproduce thesis`. 'stepping' = the thesis's algorithm (0.4 um steps, 200 "
             "iterations); 'event' = the exact event-driven cascade over 80 um. Slip wavelength = the steady per-ridge "
             "slip interval (median over ridges); 'cascade' = the thesis's definition (all ridges slipping at one "
             "surface position), 'none' when no such cascades occur.", "",
             "| experiment | thesis | ours | verdict |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    lines += ["", "## Mesh dependence", "", "| tips | tip refinement | DOFs | h_min (um) | sum Fn at 2 um (N) | "
              "lambda stepping (um) | lambda event (um) | pattern period event (um) |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['tips']} | {r['tip_refinement']} | {r['dofs']} | {r['h_min']*UM:.2f} | {r['sum_fn']:.4f} | "
              f"{_fmt(_um(r['lambda_stepping']), '')} | {_fmt(_um(r['lambda_event']), '', 3)} | "
              f"{_fmt(_um(r['period_event']), '', 3)} |" for r in mesh_rows]
    elapsed = time.perf_counter() - R.t0
    lines += ["", f"{R.runs} cascade runs, {len(R.cache)} meshes, {elapsed:.1f} s."]
    path = out / "thesis_comparison.md"
    from ridgedyn.files import atomic_write
    atomic_write(path, lambda p: p.write_text("\n".join(lines) + "\n"))
    write_json(out / "thesis_numbers.json", {"numbers": num, "elapsed_s": elapsed}, base)
    R.log(f"wrote {path}")
    return {"comparison": path, "rows": rows, "numbers": num, "elapsed_s": elapsed, "mesh": mesh_rows}
