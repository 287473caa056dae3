"""``quasistatic.run``: configuration -> cascade -> ``xarray.Dataset`` with provenance."""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from ridgedyn.config import Config
from ridgedyn.files import provenance
from ridgedyn.physics.preflight import check_quasistatic
from ridgedyn.physics.conventions import NORMAL_SIGN_CONVENTION, TANGENTIAL_SIGN_CONVENTION

from quasistatic.cascade import FrictionRule, History, run_stepping
from quasistatic.events import run_events
from quasistatic.loading import indentation_profile
from quasistatic.tipsystem import TipSystem, build_tip_system


#: a contact spring whose compliance is more than this share of the tips' own (:attr:`TipSystem.spring_share`)
#: warns (:class:`SoftSpringWarning`). On the thesis mesh (tip stiffness up to 1.95e4 N/m) the initial
#: normal force is -0.13 % at 1e7 N/m, -1.5 % at 1e6 N/m, -13 % at 1e5 N/m, and the slip wavelength 2.0 -> 1.6 um at 2e5 N/m.
SOFT_SPRING_SHARE = 0.01


class SoftSpringWarning(UserWarning):
    """The thesis's contact spring (kstiff) is soft enough to take up part of the prescribed indentation."""


def check_spring(cfg: Config, system: TipSystem) -> None:
    """Warn (:class:`SoftSpringWarning`) when ``quasistatic.spring_stiffness`` does not impose the tips' displacement."""
    share = system.spring_share
    if share > SOFT_SPRING_SHARE:
        k = cfg.quasistatic.spring_stiffness
        warnings.warn(f"quasistatic.spring_stiffness = {k:g} N/m is within {1 / share:.3g}x of the tips' own stiffness "
                      f"(up to {share * k:.4g} N/m): a held tip falls short of its prescribed displacement "
                      f"by up to about {100 * share / (1 + share):.2g} %; set it above {k * share / SOFT_SPRING_SHARE:.3g} N/m or use "
                      f"quasistatic.tip_load = 'constraint'", SoftSpringWarning, stacklevel=3)


def friction_rule(cfg: Config) -> FrictionRule:
    """The tip friction of ``cfg.friction`` (``law``, ``mu_static``, ``mu_kinetic``)."""
    fr = cfg.friction
    if fr.weakening_velocity != 0.0 or fr.pressure_exponent != 1.0:
        check_quasistatic(cfg)  # raises, naming the key
    return FrictionRule(fr.mu_static, fr.mu_kinetic if fr.law == "coulomb" else 0.0, fr.law)


def tip_system(cfg: Config, model) -> TipSystem:
    """Build the tip system of ``model`` with the backend and tip loading of ``cfg.quasistatic``."""
    q = cfg.quasistatic
    return build_tip_system(model, q.backend, q.tip_load, q.spring_stiffness)


def tip_indentation(cfg: Config, model) -> tuple[np.ndarray, np.ndarray]:
    """``(disp_v (n,), in_contact (n,))`` from ``cfg.loading`` (see :mod:`quasistatic.loading`)."""
    ld = cfg.loading
    return indentation_profile(model.tip_x, model.geometry.width / 2, ld.indentation, ld.curvature,
                               ld.curvature_radius)


def simulate(cfg: Config, model=None, system: TipSystem | None = None) -> History:
    """Run the cascade of ``cfg`` and return the raw :class:`~quasistatic.cascade.History`.

    ``model`` (a :class:`ridgedyn.fem.model.SkinModel`) and ``system`` may be passed to reuse them
    across runs that share the mesh (they must match ``cfg``'s geometry, mesh and material).
    """
    check_quasistatic(cfg)  # tip contact, ridged profile, rate-independent friction, finger radius
    if model is None:
        from ridgedyn.fem.model import build_model
        model = build_model(cfg)
    if system is None:
        system = tip_system(cfg, model)
    check_spring(cfg, system)
    disp_v, contact = tip_indentation(cfg, model)
    rule = friction_rule(cfg)
    q = cfg.quasistatic
    if q.method == "stepping":
        return run_stepping(system, disp_v, contact, rule, q.step, q.iterations, q.reverse_at_iteration)
    return run_events(system, disp_v, contact, rule, q.iterations * q.step, q.reverse_at_iteration * q.step)


def to_dataset(h: History, cfg: Config | None = None, tip_x: np.ndarray | None = None) -> xr.Dataset:
    """Pack a :class:`History` as an ``xarray.Dataset`` (dims ``iteration``, ``ridge``), SI units.

    Sign convention (the same as the dynamic outputs', :data:`ridgedyn.physics.conventions.NORMAL_SIGN_CONVENTION`):
    ``tip_fn`` is compression-positive (> 0: the surface presses on the tip; the thesis appendix's
    Fy is ``-tip_fn``); ``tip_ft`` is the x-component of the force of the surface on the tip;
    ``force_ratio = tip_ft / tip_fn`` (the thesis's ``-Fx/Fy``).
    """
    N, n = h.u.shape
    it = ("iteration",)
    itr = ("iteration", "ridge")
    coords = {"iteration": np.arange(N), "ridge": np.arange(1, n + 1)}
    if tip_x is not None:
        coords["tip_x"] = ("ridge", np.asarray(tip_x), {"units": "m", "long_name": "apex x position"})

    def var(dims, data, units, name, sign=None):
        return (dims, data, {"units": units, "long_name": name, **({"sign_convention": sign} if sign else {})})

    ds = xr.Dataset(
        {
            "surface_displacement": var(it, h.surface, "m", "surface displacement disp_u (uSurf)"),
            "surface_travel": var(it, h.travel, "m", "cumulative surface path length"),
            "advanced": var(it, h.advanced.astype(np.int8), "1", "surface moved before this solve (1) or cascade re-solve (0)"),
            "disp_u": var(itr, h.disp_u, "m", "prescribed tangential position of the tip"),
            "tip_u": var(itr, h.u, "m", "horizontal tip displacement u"),
            "tip_v": var(itr, h.v, "m", "vertical tip displacement v"),
            "tip_ft": var(itr, h.fx, "N", "tangential force of the surface on the tip Ft (x-component)",
                          TANGENTIAL_SIGN_CONVENTION),
            "tip_fn": var(itr, -h.fy, "N", "normal force of the surface on the tip Fn (= -Fy, > 0 presses)",
                          NORMAL_SIGN_CONVENTION),
            "force_ratio": var(itr, h.ratio, "1", "Ft/Fn (the thesis's -Fx/Fy)"),
            "slipped": var(itr, h.slipped.astype(np.int8), "1", "released in the current cascade (thesis slipNs)"),
            "in_contact": var(("ridge",), h.in_contact.astype(np.int8), "1", "tip carries load"),
        },
        coords=coords,
    )
    ds.attrs.update(provenance(cfg) if cfg is not None else provenance())
    ds.attrs["force_sign_convention"] = ("forces applied by the surface on the tips; " + NORMAL_SIGN_CONVENTION +
                                         "; tip_ft: " + TANGENTIAL_SIGN_CONVENTION)
    return ds


def run(cfg: Config | None = None, model=None) -> xr.Dataset:
    """Run the quasi-static cascade described by ``cfg``.

    Parameters
    ----------
    cfg : Config, optional
        Defaults to the thesis configuration. Uses ``geometry``, ``mesh``, ``material``,
        ``contact``, ``friction`` (``law`` "thesis" or "coulomb"), ``loading`` (indentation,
        curvature) and ``quasistatic``.
    model : SkinModel, optional
        A prebuilt model matching ``cfg`` (saves meshing and assembly).

    Notes
    -----
    ``quasistatic.method = "event"`` travels ``iterations * step`` of surface path (the thesis's
    intended 80 um) and reverses after ``reverse_at_iteration * step``; its ``iteration`` dimension
    counts solves (crossings and cascade re-solves), not fixed steps.

    Returns
    -------
    xarray.Dataset
        Dims ``iteration`` (one per solve), ``ridge`` (1..n); variables ``surface_displacement``,
        ``tip_u``, ``tip_v``, ``tip_ft``, ``tip_fn``, ``force_ratio``, ``slipped`` (+ ``disp_u``,
        ``surface_travel``, ``advanced``, ``in_contact``); provenance attributes.
    """
    cfg = cfg or Config()
    if model is None:
        from ridgedyn.fem.model import build_model
        model = build_model(cfg)
    h = simulate(cfg, model)
    return to_dataset(h, cfg, model.tip_x)


def _config_of(ds: xr.Dataset) -> dict:
    import json
    try:
        return json.loads(ds.attrs.get("config", "{}"))
    except ValueError:
        return {}


#: a stepping run whose slip wavelength spans at most this many steps of ``quasistatic.step`` warns
#: (:class:`StepQuantizationWarning`): the events fall on whole steps, so such a wavelength is set by the step. A 1 mm
#: step reported 2000 um, and a contact spring of 1e-30 N/m (no normal force: every tip slips every step) 0.8 um.
QUANTIZED_STEPS = 2


class StepQuantizationWarning(UserWarning):
    """The stepping cascade's slip wavelength is a step or two: the step, not the skin, sets it."""


def summary(ds: xr.Dataset) -> dict:
    """Scalar results of a run (SI), the content of ``summary.json``.

    Keys
    ----
    slip_wavelength, slip_wavelength_spread, slip_wavelength_min, slip_wavelength_max (m)
        Robust steady-state per-ridge slip wavelength (:func:`quasistatic.metrics.slip_wavelength`).
    slip_wavelength_steps (float or None)
        ``slip_wavelength / quasistatic.step`` for the stepping method (None for events): at most
        :data:`QUANTIZED_STEPS` warns (:class:`StepQuantizationWarning`).
    slip_pattern_period (m or None)
        Period after which the whole steady slip pattern repeats.
    cascade_wavelength (m or None)
        The thesis's definition (all ridges slipping at one surface position); None if fewer
        than two such cascades.
    cascade_count : int
        Number of such complete cascades.
    transition_distance (m)
        Surface travel before the steady pattern.
    sum_normal_force_initial (N)
        Sum of the tip normal forces after the compression step (compression positive, > 0: pressing;
        the thesis's sign is the opposite).
    sum_normal_force_mean, sum_normal_force_min, sum_normal_force_max (N)
        Over the whole run.
    slip_frequency (Hz or None)
        ``scan.velocity / slip_wavelength`` (the thesis's frequency estimate).
    iterations, slip_events : int
    surface_travel (m)
    """
    from quasistatic.metrics import cascade_wavelength, slip_events, slip_wavelength

    cfg = _config_of(ds)
    q = cfg.get("quasistatic", {})
    quantum = float(q.get("step", 0.0)) if q.get("method", "stepping") == "stepping" else 0.0
    slipped = ds["slipped"].values.astype(bool)
    travel = ds["surface_travel"].values
    contact = ds["in_contact"].values.astype(bool)
    n = slipped.shape[1]
    ev = slip_events(slipped, travel, ds["surface_displacement"].values)
    w = slip_wavelength(ev, n, float(travel[-1]), quantum, contact)
    cw, cpos = cascade_wavelength(slipped, ds["advanced"].values.astype(bool), travel, contact)
    fsum = ds["tip_fn"].sum("ridge").values
    v = cfg.get("scan", {}).get("velocity")

    def num(x):
        return None if x is None or not np.isfinite(x) else float(x)

    lam = num(w.value)
    steps = lam / quantum if (lam is not None and quantum > 0) else None
    if steps is not None and steps <= QUANTIZED_STEPS * (1 + 1e-9):
        warnings.warn(f"the slip wavelength ({lam * 1e6:.4g} um) spans {steps:.3g} steps of quasistatic.step = "
                      f"{quantum:g} m: stepping puts every slip on a whole step, so the step sets it; lower "
                      f"quasistatic.step or use quasistatic.method = 'event'", StepQuantizationWarning, stacklevel=2)
    return {
        "slip_wavelength": lam,
        "slip_wavelength_spread": num(w.spread),
        "slip_wavelength_min": num(w.minimum),
        "slip_wavelength_max": num(w.maximum),
        "slip_wavelength_steps": steps,
        "slip_pattern_period": num(w.period),
        "cascade_wavelength": num(cw),
        "cascade_count": int(cpos.size),
        "transition_distance": num(w.transition),
        "sum_normal_force_initial": float(fsum[0]),
        "sum_normal_force_mean": float(fsum.mean()),
        "sum_normal_force_min": float(fsum.min()),
        "sum_normal_force_max": float(fsum.max()),
        "slip_frequency": (float(v) / lam) if (v and lam) else None,
        "iterations": int(slipped.shape[0]),
        "slip_events": int(ev.ridge.size),
        "surface_travel": float(travel[-1]),
        "method": q.get("method"),
    }
