"""Verdicts of the thesis comparison: pure functions of the computed numbers (SI units), one per table row.

Each returns the text of the table's verdict column. The thresholds are module constants, stated
with the claim they test; the explanatory clauses that follow a verdict are chosen by the numbers
too, so a verdict never says "agrees" (or "converges", "exact", "far above") unless the numbers do.
"""
from __future__ import annotations

import math

import numpy as np

#: Thesis: slip wavelength (cascade spacing) 2.4-2.8 um (Figs. 8-9, 17).
THESIS_LAMBDA = (2.4e-6, 2.8e-6)
#: Thesis: summed tip normal force at 6 um, about 1.8 N pressing (Fig. 11; the thesis writes -1.8 N).
THESIS_SUM_FN_6UM = 1.8
#: Thesis: 0.26-1.29 N of human exploration correspond to 1-2.5 um of indentation.
THESIS_EXPLORATION_FORCE = (0.26, 1.29)
THESIS_EXPLORATION_INDENTATION = (1e-6, 2.5e-6)
#: Upper edge (Hz) of the Pacinian band (60-500 Hz).
PACINIAN_HIGH = 500.0
#: A deviation from linearity / mirror symmetry below this (relative) is round-off: "exact".
ROUND_OFF = 1e-10
#: Agreement with a single thesis number: within this relative band.
SCALE_BAND = 0.10
#: Agreement of the indentation range with the thesis text: both ends within this relative band.
RANGE_BAND = 0.20
#: "grows": rank correlation above this (0.5-STRONG_TREND: "partly").
STRONG_TREND, WEAK_TREND = 0.8, 0.5
#: "insensitive" / "same": relative range below these.
INSENSITIVE, SAME_LAMBDA, INSENSITIVE_WIDTH = 0.25, 0.25, 0.3
#: Mesh convergence: the last refinement (h / 4) changes the summed force by less than this.
CONVERGED = 0.05


def in_band(v, band) -> bool:
    """``band[0] <= v <= band[1]`` (False for None)."""
    return v is not None and band[0] <= v <= band[1]


def slip_wavelength_a(cascade_stepping, cascade_event) -> str:
    """Row A1: the thesis's lambda is a cascade spacing; agrees if either method's cascade spacing is in 2.4-2.8 um."""
    ok = in_band(cascade_event, THESIS_LAMBDA) or in_band(cascade_stepping, THESIS_LAMBDA)
    return (("agrees" if ok else "differs") +
            ": the thesis's lambda is a cascade spacing quantized to 0.4 um steps on a mesh-dependent point-load "
            "model; stepping at 0.4 um merges a travelling slip front into cascades, the exact event-driven "
            "cascade shows single-ridge slips (see F for mesh dependence)")


def transition_present(distance) -> str:
    """Row A2: a transition before the regular pattern exists (distance > 0)."""
    return "agrees" if (distance or 0) > 0 else "differs"


def slip_frequency(f_stepping: float, f_event: float, f_thesis: float, band_high: float = PACINIAN_HIGH) -> str:
    """Row A3: same order of magnitude as the thesis (|log10 ratio| < 0.5 for both), and where both lie w.r.t. the band."""
    fs = [f for f in (f_stepping, f_event) if f is not None and np.isfinite(f) and f > 0]
    if len(fs) < 2:
        return "differs: no slip frequency (no steady slip wavelength)"
    same = all(abs(math.log10(f / f_thesis)) < 0.5 for f in fs)
    head = "same order" if same else f"differs by up to {max(max(f / f_thesis, f_thesis / f) for f in fs):.1f}x"

    def where(f):
        return "far above" if f > 10 * band_high else "above" if f > band_high else "within or below"

    places = {where(f) for f in fs}
    tail = (f"{places.pop()} the Pacinian band either way" if len(places) == 1
            else "stepping " + where(fs[0]) + ", event " + where(fs[1]) + " the Pacinian band")
    return f"{head}: {tail}"


def relative_error_text(err: float) -> str:
    """A relative deviation as the table prints it: ``"1.2e-03"``, or ``"round-off (< 1e-10)"`` at or below
    :data:`ROUND_OFF`, whose digits depend on the platform's floating-point summation order and say nothing."""
    return f"round-off (< {ROUND_OFF:.0e})" if err <= ROUND_OFF else f"{err:.1e}"


def proportional(linearity_error: float) -> str:
    """Row B1: tip normal force proportional to indentation (deviation from the line through 0 at round-off)."""
    if linearity_error <= ROUND_OFF:
        return "agrees (linear elasticity, exact)"
    return f"differs: {linearity_error:.1e} from a line through 0 (linear elasticity would be exact)"


def tips_overlap(symmetry_error: float, symmetry_error_curved: float) -> str:
    """Row B2: first and last tip carry the same force (mirror symmetry at round-off, flat and curved)."""
    if max(symmetry_error, symmetry_error_curved) <= ROUND_OFF:
        return "agrees (the mesh is mirror-symmetric by construction)"
    return "differs: the end tips carry different forces (the mesh should be mirror-symmetric)"


def force_scale(sum_6um: float) -> str:
    """Row B3: summed force at 6 um within 10 % of the thesis's 1.8 N (magnitudes: sign conventions differ)."""
    if abs(abs(sum_6um) / THESIS_SUM_FN_6UM - 1) <= SCALE_BAND:
        return ("agrees by construction: E = 80 kPa was calibrated to the thesis's force scale (E and the depth are "
                "not stated in the thesis); not an independent check")
    return (f"differs: {abs(sum_6um):.3f} N against 1.8 N, although E = 80 kPa was calibrated to the thesis's force "
            "scale (check material.youngs_modulus and material.depth)")


def exploration_indentation(d_low: float, d_high: float) -> str:
    """Row B4: 0.26-1.29 N <-> our indentations ``d_low``-``d_high`` (m) against the thesis text's 1-2.5 um.

    The thesis's own Fig. 11 slope (1.8 N at 6 um) is reported too, so the row says whether the
    text and the figure of the thesis agree with each other.
    """
    lo, hi = THESIS_EXPLORATION_INDENTATION
    ours_ok = abs(d_low / lo - 1) <= RANGE_BAND and abs(d_high / hi - 1) <= RANGE_BAND
    slope = THESIS_SUM_FN_6UM / 6e-6  # N/m
    t_lo, t_hi = (f / slope for f in THESIS_EXPLORATION_FORCE)
    fig_ok = abs(t_lo / lo - 1) <= RANGE_BAND and abs(t_hi / hi - 1) <= RANGE_BAND
    fig = (f"the thesis's own Fig. 11 slope (-1.8 N at 6 um, {slope * 1e-6:.1f} N/um) "
           f"{'also ' if not ours_ok else ''}gives {t_lo * 1e6:.1f}-{t_hi * 1e6:.1f} um")
    if ours_ok:
        return "agrees; " + fig
    return ("differs: " + fig + ("; the text's 1-2.5 um is inconsistent with its figure" if not fig_ok else
                                 "; the thesis is consistent, ours is not"))


def grows(rank_stepping: float, rank_event: float) -> str:
    """Row C1: lambda grows with mu (rank correlation of both methods)."""
    return ("agrees" if rank_stepping > STRONG_TREND and rank_event > STRONG_TREND
            else "partly" if max(rank_stepping, rank_event) > WEAK_TREND else "differs")


def curved_below_flat(curved_event, flat_event, mus, geometric_ridges: int) -> str:
    """Row C2: curved lambda below flat for mu < 0.3 (None counts as 0)."""
    low = [i for i, m in enumerate(mus) if m < 0.3]
    less_low = all((curved_event[i] or 0) < (flat_event[i] or 0) for i in low)
    return (("agrees" if less_low else "differs") + " for mu < 0.3; the thesis rule gives the outer tips less "
            "load (as the discussion says), contradicting the Figure 7 caption; a geometric circle of 5 mm "
            f"touches only {geometric_ridges} ridges at 2 um")


def grows_with_indentation(rank_flat_event: float, curved_event, flat_event) -> str:
    """Row C3: lambda grows with indentation, and curved below flat at every indentation."""
    below = all((c or 0) < (f or 0) for c, f in zip(curved_event, flat_event))
    return (("agrees" if rank_flat_event > STRONG_TREND else "differs") + " on the growth; " +
            ("agrees" if below else "differs") + " on curved < flat")


def flat_above_curved(mean_flat: float, mean_curved: float) -> str:
    """Row C4: the summed normal force is larger in magnitude for the flat than the curved indentation."""
    return (("agrees" if abs(mean_flat) > abs(mean_curved) else "differs") +
            f" on the order; the difference is {abs(mean_flat / mean_curved - 1):.0%}"
            " (the thesis: 'barely noticeable')")


def relative_range(values) -> float:
    """(max - min) / mean of the finite values."""
    v = np.asarray(values, float)
    return float((np.nanmax(v) - np.nanmin(v)) / np.nanmean(v))


def insensitive(range_fraction: float, tol: float = INSENSITIVE) -> str:
    """Rows D1: lambda insensitive (relative range below ``tol``)."""
    return "agrees" if range_fraction < tol else "differs"


def same_lambda(max_difference: float) -> str:
    """Row D2: 8 and 20 ridges give the same lambda (max relative difference below 25 %)."""
    return "agrees" if max_difference < SAME_LAMBDA else "differs"


def transition_trends(t20, t8) -> str:
    """Row D3: transition non-increasing with thickness (20 ridges, first three), longer for 20 than 8 ridges (thin)."""
    return (("agrees" if (t20[0] >= t20[1] >= t20[2]) else "differs") + " on thickness; " +
            ("agrees" if np.nanmean(t20[:2]) > np.nanmean(t8[:2]) else "differs") + " on 20 vs 8 ridges")


def period_insensitive(event_lambda) -> str:
    """Row D4: lambda insensitive to the ridge period (relative range below 30 %); the level as in row A."""
    return (("insensitive, agrees on the trend" if relative_range(event_lambda) < INSENSITIVE_WIDTH
             else "differs: sensitive to the width") + "; the level differs as in row A")


def reversal_lambda(before, after, step: float) -> str:
    """Row E1: lambda unchanged by the reversal (within one surface step)."""
    return "agrees" if np.isfinite(after) and abs(after - before) <= 1.01 * step else "differs"


def mirrored(ratio_before: float, ratio_after: float, dsum_before: float, dsum_after: float) -> str:
    """Row E2: Ft/Fn flips sign after the reversal; whether the change of the summed normal force does too."""
    head = "agrees on Ft/Fn (sign flips)" if ratio_before * ratio_after < 0 else "differs on Ft/Fn (no sign flip)"
    return head + ("; agrees on the normal force" if dsum_before * dsum_after < 0 else
                   "; the summed normal force change keeps its sign (it is "
                   "even in the drag direction on a symmetric skin)")


def mesh_convergence(drift_point: float, drift_rounded: float, lambda_rounded) -> str:
    """Row F: whether each tip kind's summed force converges (last refinement changes it by < 5 %)."""

    def kind(name, drift, extra=""):
        if drift < CONVERGED:
            return f"{name} converge ({drift:.1%}){extra}"
        return f"{name} do not converge (last refinement changes Fn by {drift:.0%}" + \
            (", log singularity)" if name == "point tips" else ")")

    lam = "none" if lambda_rounded is None or not np.isfinite(lambda_rounded) else f"{lambda_rounded * 1e6:.3f} um"
    return kind("point tips", drift_point) + "; " + kind("rounded tips", drift_rounded, f" to lambda {lam} (event)")
