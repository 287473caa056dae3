"""Report of ``reproduce thesis``: formats the experiments' data and the verdicts; computes and decides nothing.

:func:`rows_a` ... :func:`rows_f` give the comparison table's rows ``(experiment, thesis, ours,
verdict)``; :func:`write_a` ... :func:`write_f` write each experiment's figures (PNG) and data
(CSV); :func:`comparison_markdown` renders ``thesis_comparison.md``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ridgedyn.apps.plots.quasistatic import _fig, figure_force_ratio, figure_sum_normal_force, figure_tip_displacement
from ridgedyn.apps.reproduce import verdicts as V
from ridgedyn.config import INCH
from ridgedyn.files import write_csv
from ridgedyn.results.io import save_figure

UM = 1e6

Row = tuple[str, str, str, str]


def um(x):
    """Metres -> micrometres (nan for None)."""
    return float("nan") if x is None else x * UM


def fmt(x, unit="um", nd=2) -> str:
    """``x`` with ``nd`` decimals and ``unit``; ``none`` for None / non-finite."""
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "none"
    return f"{x:.{nd}f} {unit}".strip()


def _nan(vals):
    return np.array([np.nan if x is None else x for x in vals])


def line_plot(path, x, series: dict, xlabel, ylabel, title=None):
    """One figure of ``series`` ``{label: (y, style)}`` over ``x``, saved atomically to ``path``."""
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


# ---------------- A: default run, Figures 8-9
def write_a(out: Path, A: dict) -> None:
    for tag, ds, s in (("", A["ds"], A["s"]), ("event_", A["ds_event"], A["s_event"])):
        save_figure(figure_tip_displacement(ds, s), out / f"fig08_{tag}tip_displacement.png")
        save_figure(figure_force_ratio(ds, s), out / f"fig09_{tag}force_ratio.png")
        cols = {"surface_displacement_m": ds["surface_displacement"].values}
        cols.update({f"tip{k}_u_m": ds["tip_u"].values[:, k - 1] for k in ds["ridge"].values})
        cols.update({f"tip{k}_ratio": ds["force_ratio"].values[:, k - 1] for k in ds["ridge"].values})
        write_csv(out / f"fig08_09_{tag}default_run.csv", cols, f"default thesis run, method {s['method']}")


def rows_a(A: dict) -> list[Row]:
    sA, sAe, v = A["s"], A["s_event"], A["velocity"]
    return [
        ("A. slip wavelength, flat, mu 0.2, 2 um (Fig. 8-9)", "2.4-2.8 um (cascade spacing)",
         f"stepping: per-ridge {fmt(um(sA['slip_wavelength']))} (spread {fmt(um(sA['slip_wavelength_spread']))}), "
         f"pattern period {fmt(um(sA['slip_pattern_period']))}, thesis-definition cascades: "
         f"{fmt(um(sA['cascade_wavelength']))}; event-driven: per-ridge {fmt(um(sAe['slip_wavelength']))} "
         f"(spread {fmt(um(sAe['slip_wavelength_spread']))}), pattern period {fmt(um(sAe['slip_pattern_period']))}, "
         f"cascade spacing {fmt(um(sAe['cascade_wavelength']))}",
         V.slip_wavelength_a(sA["cascade_wavelength"], sAe["cascade_wavelength"])),
        ("A. transition period before the regular pattern (Fig. 8)", "present",
         f"stepping {fmt(um(sA['transition_distance']))}, event-driven {fmt(um(sAe['transition_distance']))}",
         V.transition_present(sA["transition_distance"])),
        ("A. slip frequency at 20 mm/s", "7143 Hz (20 mm/s / 2.8 um)",
         f"{v / sA['slip_wavelength']:.0f} Hz (stepping), {v / sAe['slip_wavelength']:.0f} Hz (event, per ridge)",
         V.slip_frequency(v / sA["slip_wavelength"], v / sAe["slip_wavelength"], 0.02 / 2.8e-6)),
    ]


# ---------------- B: normal force vs indentation, Figures 10-11
def write_b(out: Path, B: dict) -> None:
    depths, nr = B["depths"], B["n_ridges"]
    for curv, F in B["fn"].items():
        cols = {"indentation_m": depths}
        cols.update({f"tip{k+1}_fn_N": F[:, k] for k in range(nr)})
        cols["sum_fn_N"] = F.sum(1)
        write_csv(out / f"fig10_11_normal_force_{curv}.csv", cols, f"tip normal force vs middle indentation, {curv}")
        line_plot(out / f"fig10_tip_normal_force_{curv}.png", depths * UM,
                  {f"tip {k}": (F[:, k - 1], "-o" if k in (1, nr) else "-") for k in (1, 2, 4, 6, 8, 10, 12, nr)},
                  "middle-tip indentation (um)", "tip normal force Fn (N, > 0 presses)", f"Figure 10 ({curv})")
        line_plot(out / f"fig11_sum_normal_force_{curv}.png", depths * UM, {"sum of 20 tips": (F.sum(1), "-o")},
                  "middle-tip indentation (um)", "sum of tip normal forces Fn (N, > 0 presses)", f"Figure 11 ({curv})")


def rows_b(B: dict) -> list[Row]:
    sums = B["sums"]
    return [
        ("B. tip normal force proportional to indentation (Fig. 10)", "proportional",
         f"max relative deviation from a line through 0: {V.relative_error_text(B['linearity_error'])}",
         V.proportional(B["linearity_error"])),
        ("B. tip 1 and tip 20 overlap (Fig. 10)", "overlap",
         f"max |Fn1 - Fn20| / max|Fn| = {V.relative_error_text(B['symmetry_error'])} flat, "
         f"{V.relative_error_text(B['symmetry_error_curved'])} curved",
         V.tips_overlap(B["symmetry_error"], B["symmetry_error_curved"])),
        ("B. sum of 20 tip normal forces at 6 um (Fig. 11)", "about 1.8 N pressing (the thesis's sign: -1.8 N)",
         f"{sums[-1]:.3f} N (at 2 um: {sums[2]:.3f} N)", V.force_scale(sums[-1])),
        ("B. 0.26-1.29 N of human exploration <-> indentation", "1-2.5 um",
         f"{B['indentation_026N']*UM:.2f}-{B['indentation_129N']*UM:.2f} um",
         V.exploration_indentation(B["indentation_026N"], B["indentation_129N"])),
    ]


# ---------------- C: mu and indentation sweeps, Figures 12-14
def write_c(out: Path, C: dict, ds_default) -> None:
    mus, dls = C["mus"], C["indentations"]
    cols = {"mu": np.array(mus)}
    for name, d in C["lambda_vs_mu"].items():
        short = name.split(" ")[0]
        for meth, vals in d.items():
            cols[f"{short}_{meth}_lambda_m"] = _nan(vals)
    write_csv(out / "fig12_lambda_vs_mu.csv", cols, "slip wavelength vs static friction coefficient, 2 um")
    line_plot(out / "fig12_lambda_vs_mu.png", mus,
              {f"{n.split(' ')[0]} {m}": (_nan(d[m]) * UM, st)
               for n, d in C["lambda_vs_mu"].items() for m, st in (("stepping", "-o"), ("event", "--s"))},
              "static friction coefficient mu", "slip wavelength (um)", "Figure 12")
    cols = {"indentation_m": np.array(dls)}
    for name, d in C["lambda_vs_indentation"].items():
        for meth, vals in d.items():
            cols[f"{name.split(' ')[0]}_{meth}_lambda_m"] = np.array(vals, float)
    write_csv(out / "fig13_lambda_vs_indentation.csv", cols, "slip wavelength vs middle indentation, mu 0.2")
    line_plot(out / "fig13_lambda_vs_indentation.png", np.array(dls) * UM,
              {f"{n.split(' ')[0]} {m}": (np.array(d[m], float) * UM, st)
               for n, d in C["lambda_vs_indentation"].items() for m, st in (("stepping", "-o"), ("event", "--s"))},
              "middle-tip indentation (um)", "slip wavelength (um)", "Figure 13")
    dsC = C["ds_curved"]
    fig, ax = _fig()
    figure_sum_normal_force(ds_default, label="flat", ax=ax)
    figure_sum_normal_force(dsC, label="curved (thesis rule)", ax=ax)
    ax.legend(fontsize=8)
    save_figure(fig, out / "fig14_sum_normal_force.png")
    write_csv(out / "fig14_sum_normal_force.csv", {"iteration": ds_default["iteration"].values,
                                                   "flat_sum_fn_N": ds_default["tip_fn"].sum("ridge").values,
                                                   "curved_sum_fn_N": dsC["tip_fn"].sum("ridge").values})


def rows_c(C: dict, s_default: dict) -> list[Row]:
    fl, cu = C["lambda_vs_mu"]["flat"], C["lambda_vs_mu"]["curved (thesis rule, R = 5 mm)"]
    fd, cd = C["lambda_vs_indentation"]["flat"], C["lambda_vs_indentation"]["curved (thesis rule, R = 5 mm)"]
    tr_s, tr_e = C["trend_mu"]
    trd = C["trend_indentation"]
    mf, mc = s_default["sum_normal_force_mean"], C["s_curved"]["sum_normal_force_mean"]
    return [
        ("C. lambda grows with mu 0.1-0.5 (Fig. 12)", "grows (0-6 um axis)",
         "flat stepping " + ", ".join(fmt(um(x), "") for x in fl["stepping"]) + " um; event " +
         ", ".join(fmt(um(x), "") for x in fl["event"]) + f" um (rank correlation {tr_s:.2f} / {tr_e:.2f})",
         V.grows(tr_s, tr_e)),
        ("C. curved below flat for mu < 0.3, equal above (Fig. 12)", "curved < flat (mu < 0.3)",
         "curved (thesis rule) event " + ", ".join(fmt(um(x), "") for x in cu["event"]) + " um",
         V.curved_below_flat(cu["event"], fl["event"], C["mus"], C["geometric_ridges_in_contact"])),
        ("C. lambda grows with indentation 1-5 um (Fig. 13)", "grows; curved below flat",
         "flat event " + ", ".join(fmt(um(x), "") for x in fd["event"]) + " um; curved event " +
         ", ".join(fmt(um(x), "") for x in cd["event"]) + f" um (rank correlation {trd:.2f})",
         V.grows_with_indentation(trd, cd["event"], fd["event"])),
        ("C. summed normal force, flat vs curved (Fig. 14)", "flat slightly higher (in magnitude)",
         f"mean over 200 iterations: flat {mf:.3f} N, curved {mc:.3f} N", V.flat_above_curved(mf, mc)),
    ]


# ---------------- D: thickness, ridge count, ridge period, Figures 15-17
def write_d(out: Path, D: dict) -> None:
    cols = D["thickness"]
    ths = cols["thickness_m"]
    write_csv(out / "fig15_16_thickness.csv", cols, "slip wavelength and transition vs skin thickness")
    line_plot(out / "fig15_lambda_vs_thickness.png", ths / INCH,
              {f"{nrid} ridges {m}": (cols[f"n{nrid}_{m}_lambda_m"] * UM, st) for nrid in (8, 20)
               for m, st in (("stepping", "-o"), ("event", "--s"))},
              "skin thickness (in)", "slip wavelength (um)", "Figure 15")
    line_plot(out / "fig16_transition_vs_thickness.png", ths / INCH,
              {f"{nrid} ridges {m}": (cols[f"n{nrid}_{m}_transition_m"] * UM, st) for nrid in (8, 20)
               for m, st in (("stepping", "-o"), ("event", "--s"))},
              "skin thickness (in)", "transition distance (um)", "Figure 16")
    lw_s, lw_e = D["width"]["stepping"], D["width"]["event"]
    write_csv(out / "fig17_lambda_vs_width.csv", {"ridge_period_m": D["periods"], "stepping_lambda_m": lw_s,
                                                  "event_lambda_m": lw_e})
    line_plot(out / "fig17_lambda_vs_width.png", D["periods"] / INCH,
              {"stepping": (lw_s * UM, "-o"), "event": (lw_e * UM, "--s")}, "ridge period pwd (in)",
              "slip wavelength (um)", "Figure 17")


def rows_d(D: dict) -> list[Row]:
    cols = D["thickness"]
    l20e, l8e = cols["n20_event_lambda_m"], cols["n8_event_lambda_m"]
    var_th = V.relative_range(l20e)
    d820 = float(np.nanmax(np.abs(l8e - l20e) / l20e))
    t20, t8 = cols["n20_stepping_transition_m"], cols["n8_stepping_transition_m"]
    lw_s, lw_e = D["width"]["stepping"], D["width"]["event"]
    return [
        ("D. lambda insensitive to thickness 1/32-1/4 in (Fig. 15)", "insensitive",
         "20 ridges event " + ", ".join(f"{x*UM:.2f}" for x in l20e) + " um; stepping " +
         ", ".join(f"{x*UM:.2f}" for x in cols["n20_stepping_lambda_m"]) + f" um (event range {var_th:.0%})",
         V.insensitive(var_th)),
        ("D. 8 vs 20 ridges: same lambda (Fig. 15)", "no significant difference",
         "8 ridges event " + ", ".join(f"{x*UM:.2f}" for x in l8e) + f" um (max difference {d820:.0%})",
         V.same_lambda(d820)),
        ("D. transition longer for thin skins (< 1/8 in) and for 20 ridges (Fig. 16)", "thinner -> longer; 20 > 8",
         "stepping transition 20 ridges " + ", ".join(f"{x*UM:.1f}" for x in t20) + " um; 8 ridges " +
         ", ".join(f"{x*UM:.1f}" for x in t8) + " um (thickness 1/32, 1/16, 1/8, 1/4 in)",
         V.transition_trends(t20, t8)),
        ("D. lambda 2.4-2.8 um for pwd 1/150-1/50 in (Fig. 17)", "2.4-2.8 um, insensitive",
         "stepping " + ", ".join(f"{x*UM:.2f}" for x in lw_s) + " um; event " +
         ", ".join(f"{x*UM:.2f}" for x in lw_e) + " um", V.period_insensitive(lw_e)),
    ]


# ---------------- E: reversal, Figures 18-20
def write_e(out: Path, E: dict) -> None:
    dsE, dsA = E["ds"], E["ds_default"]
    it = dsE["iteration"].values
    line_plot(out / "fig18_surface_displacement.png", it, {"disp_u": (dsE["surface_displacement"].values * UM, "-")},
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


def rows_e(E: dict) -> list[Row]:
    wb, wa = E["lambda_before"], E["lambda_after"]
    rb, ra, fb, fa = E["mean_ratio_before"], E["mean_ratio_after"], E["mean_dsumfn_before"], E["mean_dsumfn_after"]
    return [
        ("E. reversal at iteration 100: lambda unchanged (Fig. 19)", "no change in lambda",
         f"before {fmt(um(wb))}, after {fmt(um(wa))} (stepping)", V.reversal_lambda(wb, wa, E["step"])),
        ("E. tip displacement and normal-force pattern mirrored (Fig. 19-20)", "inverted about the horizontal axis",
         f"mean Ft/Fn {rb:+.3f} before, {ra:+.3f} after; mean change of the summed normal force "
         f"{fb*1e3:+.2f} mN before, {fa*1e3:+.2f} mN after", V.mirrored(rb, ra, fb, fa)),
    ]


# ---------------- F: mesh dependence
MESH_COLUMNS = ("tip_refinement", "dofs", "h_min", "sum_fn", "lambda_stepping", "lambda_event", "period_event")


def write_f(out: Path, F: dict) -> None:
    write_csv(out / "mesh_dependence.csv",
              {k: np.array([np.nan if r[k] is None else r[k] for r in F["rows"]], float) for k in MESH_COLUMNS},
              "rows 1-4: triangle point tips; rows 5-8: rounded tips + rigid 10 um patch")


def rows_f(F: dict) -> list[Row]:
    tri, rnd = F["point"], F["rounded"]
    return [("F. mesh dependence (not in the thesis)", "single mesh",
             "sum Fn at 2 um, point tips: " + ", ".join(f"{r['sum_fn']:.3f}" for r in tri) +
             " N; rounded+patch: " + ", ".join(f"{r['sum_fn']:.3f}" for r in rnd) + " N (tip refinement 0, 2, 4, 6)",
             V.mesh_convergence(F["drift_point"], F["drift_rounded"], rnd[-1]["lambda_event"]))]


# ---------------- the table
def comparison_markdown(rows: list[Row], mesh_rows: list[dict], runs: int, meshes: int, elapsed: float) -> str:
    """``thesis_comparison.md``: the comparison table, the mesh-dependence table and a footer line."""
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
              f"{fmt(um(r['lambda_stepping']), '')} | {fmt(um(r['lambda_event']), '', 3)} | "
              f"{fmt(um(r['period_event']), '', 3)} |" for r in mesh_rows]
    lines += ["", f"{runs} cascade runs, {meshes} meshes, {elapsed:.1f} s."]
    return "\n".join(lines) + "\n"
