"""Thesis-faithful stick/slip stepping (Figure 6 and the MATLAB appendix).

Iteration 0 is the compression step: every tip held at ``u = 0`` and
``v = -disp_v``. Each later iteration looks at the previous solution:

* if ``max |Ft/Fn| <= mu_s`` over the stuck tips, the surface **advances** by
  ``step`` (backwards once the iteration number passes ``reverse_at``,
  the appendix's ``index1 <= numsteps/Frac``): stuck tips' prescribed
  ``disp_u`` moves by the step, tips slipped in the last cascade are re-stuck
  at their current ``u``, and the slipped set is cleared (all
  ``noslipstate = 1``);
* otherwise, without advancing, every stuck tip with ``|Ft/Fn| >= mu_s`` is
  **released** (its tangential load off for the thesis law, ``mu_k |Fn|``
  against its slip for the Coulomb law; the normal load is kept), the slipped
  set carried over (``slipNs(index1,:) = slipNs(index1-1,:)``): the cascade.

Force convention (the appendix's): ``Fx = kstiff (disp_u - u) noslipstate``
and ``Fy = kstiff (-disp_v - v)`` are the forces the surface applies to the
tip, so ``Fy < 0`` presses the skin and ``Ft/Fn = -Fx/Fy``.

Kinetic Coulomb variant (``law = "coulomb"``): a released tip carries
``Fx = sign * mu_k |Fy|`` where ``sign`` is the sign of its stick force at
release; if a later solve of the same cascade would make its total slip since
release point *along* that force (against friction), it has stopped: it
re-sticks at its release position and the state is re-solved. It re-sticks
anyway at the next advance (where it stands), as in the thesis.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quasistatic.tipsystem import FREE, HELD, RELATION, TipSystem


@dataclass(frozen=True)
class FrictionRule:
    """Local friction at the tips.

    Attributes
    ----------
    mu_s : float
        Static coefficient (> 0): a stuck tip slips when ``|Ft/Fn| >= mu_s``.
    mu_k : float
        Kinetic coefficient (``0 <= mu_k <= mu_s``), used by ``law = "coulomb"``.
    law : {"thesis", "coulomb"}
    """

    mu_s: float
    mu_k: float = 0.0
    law: str = "thesis"

    def __post_init__(self):
        if not self.mu_s > 0:
            raise ValueError(f"mu_s must be > 0, got {self.mu_s}")
        if self.law not in ("thesis", "coulomb"):
            raise ValueError(f"law must be 'thesis' or 'coulomb', got {self.law!r}")
        if self.law == "coulomb" and not 0 <= self.mu_k <= self.mu_s:
            raise ValueError(f"mu_k must be in [0, mu_s={self.mu_s}], got {self.mu_k}")

    def slip_ratio(self, sign: np.ndarray) -> np.ndarray:
        """``c`` of ``Fx = c Fy`` for released tips whose stick force had ``sign`` (shape as ``sign``)."""
        if self.law == "thesis":
            return np.zeros(np.shape(sign))
        return -np.asarray(sign, float) * self.mu_k


@dataclass(frozen=True)
class History:
    """Record of a cascade run, one row per solve (``N`` rows, ``n`` ridges), SI.

    Attributes
    ----------
    surface : (N,)  surface displacement disp_u of the driving surface (m)
    travel : (N,)   cumulative surface path length (m)
    disp_u : (N, n) prescribed tangential position of each tip (m)
    u, v : (N, n)   tip displacements (m)
    fx, fy : (N, n) forces the surface applies to the tips (N); ``fy < 0`` presses
    ratio : (N, n)  ``-fx/fy`` (0 for tips out of contact)
    slipped : (N, n) bool, the thesis's slipNs (released in the current cascade)
    advanced : (N,) bool, the surface advanced before this solve (row 0: compression)
    in_contact : (n,) bool
    """

    surface: np.ndarray
    travel: np.ndarray
    disp_u: np.ndarray
    u: np.ndarray
    v: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    ratio: np.ndarray
    slipped: np.ndarray
    advanced: np.ndarray
    in_contact: np.ndarray


def force_ratio(f: np.ndarray, in_contact: np.ndarray) -> np.ndarray:
    """``-fx/fy`` per tip (0 out of contact); ``f`` shape (n, 2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = -f[:, 0] / f[:, 1]
    return np.where(in_contact, r, 0.0)


class _Recorder:
    def __init__(self, n: int, in_contact: np.ndarray):
        self.rows = []
        self.in_contact = in_contact

    def add(self, s, travel, disp_u, u, f, slipped, advanced):
        self.rows.append((s, travel, disp_u.copy(), u[:, 0].copy(), u[:, 1].copy(), f[:, 0].copy(),
                          f[:, 1].copy(), force_ratio(f, self.in_contact), slipped.copy(), advanced))

    def history(self) -> History:
        cols = list(zip(*self.rows))
        arr = [np.array(c) for c in cols]
        return History(arr[0].astype(float), arr[1].astype(float), *arr[2:8], arr[8].astype(bool),
                       arr[9].astype(bool), self.in_contact.copy())


def tip_states(stuck: np.ndarray, in_contact: np.ndarray) -> np.ndarray:
    """State codes (n, 2): stuck -> HELD x; else RELATION x; y HELD in contact, FREE out of it."""
    st = np.empty((stuck.size, 2), dtype=np.int64)
    st[:, 0] = np.where(stuck & in_contact, HELD, RELATION)
    st[:, 1] = np.where(in_contact, HELD, FREE)
    return st


def solve_state(system: TipSystem, disp_u, disp_v, stuck, sign, in_contact, rule: FrictionRule,
                stop_check: bool = True):
    """Solve one loading state; Coulomb tips that would slide against friction re-stick.

    Returns ``(u, f, stuck)`` with ``u``, ``f`` of shape (n, 2) and the (possibly updated) stuck mask.
    """
    stuck = stuck.copy()
    target = np.column_stack([disp_u, -disp_v])
    for _ in range(stuck.size + 1):
        c = np.where(stuck, 0.0, rule.slip_ratio(sign))
        u, f = system.solve(target, tip_states(stuck, in_contact), c)
        if rule.law != "coulomb" or not stop_check:
            break
        # a released tip slides opposite to its friction force: sign * (u - disp_u) <= 0
        wrong = (~stuck) & in_contact & (sign * (u[:, 0] - disp_u) > 1e-12 * max(np.abs(disp_u).max(), 1e-12))
        if not wrong.any():
            break
        stuck |= wrong
    return u, f, stuck


def run_stepping(system: TipSystem, disp_v: np.ndarray, in_contact: np.ndarray, rule: FrictionRule,
                 step: float, iterations: int, reverse_at: int = 0) -> History:
    """The thesis's loop (see the module docstring).

    Parameters
    ----------
    system : TipSystem
    disp_v : ndarray (n,)
        Downward indentation of each tip (m).
    in_contact : bool array (n,)
    rule : FrictionRule
    step : float
        Surface advance per advancing iteration (m), > 0.
    iterations : int
        Number of solves including the compression step (thesis numsteps), >= 2.
    reverse_at : int
        The surface moves backwards in iterations ``i`` with ``i + 1 > reverse_at``
        (0-based ``i``; the appendix's 1-based ``index1 > numsteps/Frac``); 0 = never.

    Returns
    -------
    History
    """
    if not step > 0:
        raise ValueError(f"step must be > 0, got {step}")
    if iterations < 2:
        raise ValueError(f"iterations must be >= 2, got {iterations}")
    n = system.n
    in_contact = np.asarray(in_contact, bool)
    disp_v = np.asarray(disp_v, float)
    disp_u = np.zeros(n)
    stuck = np.ones(n, bool)
    sign = np.zeros(n)
    slipped = np.zeros(n, bool)
    s = travel = 0.0
    rec = _Recorder(n, in_contact)
    u, f, stuck = solve_state(system, disp_u, disp_v, stuck, sign, in_contact, rule)
    rec.add(s, travel, disp_u, u, f, slipped, True)
    for i in range(1, iterations):
        r = force_ratio(f, in_contact)
        active = stuck & in_contact
        if not np.any(np.abs(r[active]) > rule.mu_s):
            d = 1.0 if (reverse_at == 0 or i + 1 <= reverse_at) else -1.0
            s += d * step
            travel += step
            disp_u = np.where(stuck, disp_u + d * step, u[:, 0])
            stuck = np.ones(n, bool)
            slipped = np.zeros(n, bool)
            advanced = True
        else:
            release = active & (np.abs(r) >= rule.mu_s)
            sign = np.where(release, np.sign(f[:, 0]), sign)
            stuck = stuck & ~release
            slipped = slipped | release
            advanced = False
        u, f, stuck = solve_state(system, disp_u, disp_v, stuck, sign, in_contact, rule)
        rec.add(s, travel, disp_u, u, f, slipped, advanced)
    return rec.history()
