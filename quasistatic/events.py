"""Exact event-driven cascade: no surface-step quantization.

Between slip events the tip system is linear in the surface displacement
``s``: with the stuck set and the released tips' loads fixed, every tip force
is ``f(s0 + d t) = f0 + t g`` where ``g`` is the response to a unit move of all
stuck tips in the direction ``d``. The ratio ``-fx/fy`` of each stuck tip is
then a linear-fractional function of ``t``, and the travel ``t`` at which it
reaches ``+-mu_s`` is the root of a linear equation:
``t = -(fx0 + sigma mu fy0) / (gx + sigma mu gy)``, ``sigma = +-1``.

The loop: solve the compression state and run its cascade; then repeatedly
re-stick every tip where it stands (the thesis's rule on an advance), move the
surface exactly to the next crossing (or to the reversal / the end of travel),
release the crossing tip and run the cascade at that fixed ``s`` with the
thesis's rule (release every stuck tip with ``|Ft/Fn| >= mu_s``, re-solve,
repeat). As the thesis's ``step -> 0`` the stepping loop converges to this.

Coulomb with ``mu_k = mu_s``: a re-stuck tip already at ``|Ft/Fn| = mu_s``
whose ratio would grow keeps sliding through the segment (its load stays
``mu_k |Fn|``), as long as its slip is opposite to its friction force.

Rows recorded: the compression state, the state at each crossing (or segment
end) and each cascade re-solve; ``advanced`` marks rows reached by surface
motion.
"""
from __future__ import annotations

import numpy as np

from quasistatic.cascade import FrictionRule, History, _Recorder, force_ratio, solve_state, tip_states
from quasistatic.tipsystem import TipSystem


def crossing_travel(f0: np.ndarray, g: np.ndarray, mu: float, tmin: float = 0.0) -> np.ndarray:
    """Smallest travel ``t > tmin`` at which ``|-fx/fy| = mu``, per tip (inf if none).

    Parameters
    ----------
    f0, g : ndarray (n, 2)
        Forces (N) at ``t = 0`` and their rate (N/m) along the travel.
    mu : float
    tmin : float
        Roots at or below this travel (m) are ignored.

    Returns
    -------
    ndarray (n,)
        Travel (m).
    """
    out = np.full(f0.shape[0], np.inf)
    for sigma in (1.0, -1.0):
        den = g[:, 0] + sigma * mu * g[:, 1]
        num = -(f0[:, 0] + sigma * mu * f0[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            t = num / den
        ok = np.isfinite(t) & (t > tmin)
        # the normal force must still press at the crossing
        fy = f0[:, 1] + np.where(ok, t, 0.0) * g[:, 1]
        ok &= fy < 0
        out = np.where(ok & (t < out), t, out)
    return out


def run_events(system: TipSystem, disp_v: np.ndarray, in_contact: np.ndarray, rule: FrictionRule,
               travel_total: float, reverse_travel: float = 0.0, max_rows: int = 1_000_000) -> History:
    """Event-driven cascade over a surface path of length ``travel_total``.

    Parameters
    ----------
    system : TipSystem
    disp_v : ndarray (n,)
        Downward indentation of each tip (m).
    in_contact : bool array (n,)
    rule : FrictionRule
    travel_total : float
        Surface path length (m), > 0.
    reverse_travel : float
        Path length after which the surface moves backwards (m); 0 = never.
    max_rows : int
        Safety limit on the number of recorded solves.

    Returns
    -------
    History
    """
    if not travel_total > 0:
        raise ValueError(f"travel_total must be > 0, got {travel_total}")
    n = system.n
    in_contact = np.asarray(in_contact, bool)
    disp_v = np.asarray(disp_v, float)
    mu = rule.mu_s
    disp_u = np.zeros(n)
    stuck = np.ones(n, bool)
    sign = np.zeros(n)
    slipped = np.zeros(n, bool)
    s = travel = 0.0
    rec = _Recorder(n, in_contact)
    tol_t = 1e-12 * travel_total

    def cascade(u, f, stuck, sign, slipped, force=None):
        while True:
            r = force_ratio(f, in_contact)
            release = stuck & in_contact & (np.abs(r) >= mu)
            if force is not None:
                release |= force
                force = None
            if not release.any():
                return u, f, stuck, sign, slipped
            sign = np.where(release, np.sign(f[:, 0]), sign)
            stuck = stuck & ~release
            slipped = slipped | release
            u, f, stuck = solve_state(system, disp_u, disp_v, stuck, sign, in_contact, rule)
            rec.add(s, travel, disp_u, u, f, slipped, False)
            if len(rec.rows) > max_rows:
                raise RuntimeError(f"event-driven cascade exceeded {max_rows} solves")

    u, f, stuck = solve_state(system, disp_u, disp_v, stuck, sign, in_contact, rule)
    rec.add(s, travel, disp_u, u, f, slipped, True)
    u, f, stuck, sign, slipped = cascade(u, f, stuck, sign, slipped)
    kinetic_equal = rule.law == "coulomb" and rule.mu_k >= mu * (1 - 1e-5)
    while travel < travel_total * (1 - 1e-12):
        d = 1.0 if (reverse_travel <= 0 or travel < reverse_travel * (1 - 1e-12)) else -1.0
        seg_end = reverse_travel if (reverse_travel > 0 and travel < reverse_travel * (1 - 1e-12)) else travel_total
        # re-stick every tip where it stands (thesis rule on an advance)
        disp_u = np.where(stuck, disp_u, u[:, 0])
        slipped = np.zeros(n, bool)
        target_rate = np.column_stack([np.full(n, d), np.zeros(n)])
        sliding = np.zeros(n, bool)
        for _ in range(n + 1):
            held = ~sliding
            c = np.where(held, 0.0, rule.slip_ratio(sign))
            st = tip_states(held, in_contact)
            u0, f0 = system.solve(np.column_stack([disp_u, -disp_v]), st, c)
            du, g = system.solve(np.where(held[:, None], target_rate, 0.0), st, c)
            if not kinetic_equal:
                break
            # mu_k = mu_s: a held tip at the limit whose ratio grows keeps sliding
            r0 = force_ratio(f0, in_contact)
            with np.errstate(divide="ignore", invalid="ignore"):
                drdt = -(g[:, 0] * f0[:, 1] - f0[:, 0] * g[:, 1]) / f0[:, 1] ** 2
            at_limit = held & in_contact & (np.abs(r0) >= mu * (1 - 1e-5)) & (np.sign(r0) * drdt > 0)
            sign = np.where(at_limit, np.sign(f0[:, 0]), sign)
            keep = sliding & (sign * (du[:, 0] - d) <= 0)  # slip opposite to its friction force
            new = keep | at_limit
            if np.array_equal(new, sliding):
                break
            sliding = new
        held = ~sliding
        t = crossing_travel(f0, g, mu, tol_t)
        t = np.where(held & in_contact, t, np.inf)
        left = seg_end - travel
        t_star = min(float(t.min()), left)
        hit = (t <= t_star * (1 + 1e-9) + tol_t) if t.min() <= left else np.zeros(n, bool)
        disp_u = np.where(held, disp_u + d * t_star, disp_u)
        s += d * t_star
        travel += t_star
        c = np.where(held, 0.0, rule.slip_ratio(sign))
        u, f = system.solve(np.column_stack([disp_u, -disp_v]), tip_states(held, in_contact), c)
        stuck = held  # sliding tips re-stick where they stand at the next segment
        rec.add(s, travel, disp_u, u, f, slipped, True)
        if len(rec.rows) > max_rows:
            raise RuntimeError(f"event-driven cascade exceeded {max_rows} solves")
        if hit.any():
            u, f, stuck, sign, slipped = cascade(u, f, stuck, sign, slipped, force=hit & stuck & in_contact)
    return rec.history()

