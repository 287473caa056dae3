"""Dynamic sliding runs: set up the explicit system from a Config, run it in chunks, return an xarray Dataset.

``run_dynamic(cfg)`` is the entry point. The time loop is jitted per chunk of
``dynamic.chunk_samples`` output samples; between chunks (in Python, never per
step) it updates the progress bar, checks for blow-up, writes wall-clock
checkpoints and honours SIGINT/SIGTERM. Resuming from a checkpoint replays
exactly the same chunks, so the output is bit-identical to an uninterrupted run.
"""
from __future__ import annotations

import dataclasses
import math
import os
import signal
import time
import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import xarray as xr

from ridgedyn import interrupts
from ridgedyn.solvers.checkpoint import checkpoint_extra, checkpoint_key, load_checkpoint, save_checkpoint
from ridgedyn.config import Config, ConfigError
from ridgedyn.errors import ModelLimitExceeded, NumericalBlowUp, RunInterrupted
from ridgedyn.physics import strain
from ridgedyn.physics.contact import SLIP, STICK
from ridgedyn.physics.conventions import NORMAL_SIGN_CONVENTION, PRESSURE_SIGN_CONVENTION, TANGENTIAL_SIGN_CONVENTION
from ridgedyn.solvers.explicit.setup import DynamicSetup, build_setup, element_operator, make_sampler  # noqa: F401 (re-exported)
from ridgedyn.solvers.explicit.drivers import make_chunk_runner, make_diffrax_runner, run_chunk_batch
from ridgedyn.solvers.explicit.integrator import State
from ridgedyn.fem.model import SkinModel, build_model
from ridgedyn.solvers import compiled, resolution
from ridgedyn.solvers.modal import slots





def build_any_setup(cfg: Config, model: SkinModel | None = None, progress: bool = False):
    """The set-up of ``cfg.dynamic.solver``: :class:`DynamicSetup` (explicit) or a modal set-up.

    ``progress``: bars on stderr through the modal set-up's long phases (modes, residual flexibility) when they
    are not cached.
    """
    if cfg.dynamic.solver == "modal":
        from ridgedyn.solvers.modal.setup import build_modal_setup

        return build_modal_setup(cfg, model, progress=progress)
    return build_setup(cfg, model)


def _concat(chunks: list[dict], n: int, field_every: int) -> dict:
    out = {}
    for k in chunks[0]:
        a = np.concatenate([c[k] for c in chunks], axis=0)[:n]
        if k.startswith("field_"):
            a = a[::field_every]
        out[k] = a
    return out


#: ``long_name`` and ``sign_convention`` of the force and pressure variables (one convention with the
#: quasi-static outputs: :data:`ridgedyn.physics.conventions.NORMAL_SIGN_CONVENTION`).
_VARIABLE_ATTRS = {
    "pressure": dict(long_name="fluid-pressure proxy: total base reaction / (base length x depth)",
                     sign_convention=PRESSURE_SIGN_CONVENTION),
    "base_sensor_pressure": dict(long_name="base sensor: normal traction averaged over its patch of the base",
                                 sign_convention=PRESSURE_SIGN_CONVENTION),
    "normal_force": dict(long_name="total normal contact force of the surface on the skin",
                         sign_convention=NORMAL_SIGN_CONVENTION),
    "contact_fn": dict(long_name="normal contact force per contact node", sign_convention=NORMAL_SIGN_CONVENTION),
    "friction_force": dict(long_name="total tangential contact force of the surface on the skin",
                           sign_convention=TANGENTIAL_SIGN_CONVENTION),
    "contact_ft": dict(long_name="tangential contact force per contact node", sign_convention=TANGENTIAL_SIGN_CONVENTION),
    "stick_node_steps": dict(long_name="node-steps in stick since t = 0 (every time step, not only the samples)"),
    "stick_onsets": dict(long_name="stick onsets since t = 0: steps at whose end a node sticks that did not at its start"),
}


def to_dataset(setup: DynamicSetup, outs: dict, complete: bool, final: State | None = None) -> xr.Dataset:
    """Arrange sampled outputs into the documented Dataset (dims ``time``, ``contact``, ``probe``, ...).

    Forces and pressures follow one sign convention with the quasi-static outputs: normal forces
    and pressures are compression-positive, tangential forces are the x-component of the force
    of the surface on the skin (each variable's ``sign_convention`` attribute says so). The base
    sensor (``base_sensor_pressure``) is described by the attributes ``base_sensor_centre``,
    ``base_sensor_width`` (m) and ``base_sensor_area`` (m^2).
    """
    n = outs["pressure"].shape[0]
    T = setup.sample_period
    t = np.arange(n) * T
    locs = setup.model.fe.basis.doflocs
    cd = setup.contact_dofs
    units = dict(pressure="Pa", base_sensor_pressure="Pa", normal_force="N", friction_force="N", contact_fn="N",
                 contact_ft="N", contact_state="0 separated, 1 stick, 2 slip", surface_position="m", kinetic="J",
                 strain="J", damping_dissipated="J", friction_dissipated="J", external_work="J", penetration="m",
                 body_work="J", impact_dissipated="J", viscous_dissipated="J", viscous_work="J", viscous_stored="J",
                 fluid_energy="J", solver_residual="N", solver_iterations="-", solver_factorizations="-",
                 core_position="m", stick_node_steps="-", stick_onsets="-", probe_sxx="Pa", probe_syy="Pa",
                 probe_sxy="Pa", field_u="m", field_v="m/s")
    data = {}
    for k, a in outs.items():
        if k.startswith("field_"):
            dims = ("field_time", "dof")
        elif k.startswith("probe_"):
            dims = ("time", "probe")
        elif k.startswith("contact_"):
            dims = ("time", "contact")
        else:
            dims = ("time",)
        data[k] = xr.Variable(dims, a, attrs={"units": units.get(k, ""), **_VARIABLE_ATTRS.get(k, {})})
    coords = dict(time=("time", t, {"units": "s"}),
                  contact_x=("contact", locs[0, cd[:, 0]], {"units": "m"}),
                  contact_y=("contact", locs[1, cd[:, 1]], {"units": "m"}),
                  probe_x=("probe", setup.probes.points[0], {"units": "m"}),
                  probe_y=("probe", setup.probes.points[1], {"units": "m"}))
    if "field_u" in outs:
        coords["field_time"] = ("field_time", t[::setup.field_every], {"units": "s"})
    cfg = setup.config
    attrs = dict(dt=setup.dt, dt_stable=setup.dt_stable, omega_max=setup.omega_max, steps_per_sample=setup.n_sub,
                 steps=int(n * setup.n_sub),
                 rayleigh_alpha=setup.alpha, rayleigh_beta=setup.beta, sample_rate=1.0 / T,
                 steady_from=setup.steady_from(), complete=int(complete), loading_mode=cfg.loading.mode,
                 contact_nodes=cfg.contact.nodes, surface_kind=cfg.surface.kind, seed=cfg.surface.seed,
                 initial_energy=float(final.e0) if final is not None else 0.0,
                 core_area=setup.core_area, base_sensor_area=setup.base_sensor.area,
                 base_sensor_centre=setup.base_sensor.centre, base_sensor_width=setup.base_sensor.width,
                 ndof=int(setup.model.fe.ndof),
                 added_mass_fraction=setup.mass_scaling.added_mass_fraction if setup.mass_scaling else 0.0,
                 mass_scaled_elements=setup.mass_scaling.n_scaled if setup.mass_scaling else 0,
                 material_model=cfg.material.model, core_model=cfg.core.model,
                 prony_g_inf=setup.prony.g_inf if getattr(setup, "prony", None) is not None else 1.0,
                 fluid_kappa=getattr(setup, "fluid_kappa", 0.0), solver=getattr(setup, "solver", "explicit"),
                 sampling=cfg.dynamic.sampling,
                 max_compression=strain.compression_share(cfg, outs.get("core_position", np.zeros(0)), outs["pressure"]))
    if attrs["solver"] == "modal":
        attrs.update(n_modes=int(setup.basis.n_modes), modal_cutoff=float(cfg.dynamic.modal_cutoff),
                     contact_candidates=int(setup.candidates.size), modal_setup_seconds=float(setup.setup_seconds),
                     contact_slots=int(setup.system.slots if setup.system.slotted else setup.candidates.size),
                     modal_cache_hit=int(setup.basis.cached))
    return xr.Dataset(data, coords=coords, attrs=attrs)


#: Testing hook: ``RIDGEDYN_TEST_SIGNAL_AFTER_CHUNK="k"`` (or ``"k:SIGTERM"``) makes :func:`run_dynamic`
#: raise that signal (default SIGINT) in its own process right after chunk ``k`` (1-based, counted from
#: the start of the run, resumed or not) has finished, so the interrupt/checkpoint/resume path is
#: exercised at a known point instead of racing a signal sent from outside. Unset: no effect. For
#: tests only; not a user setting.
TEST_SIGNAL_ENV = "RIDGEDYN_TEST_SIGNAL_AFTER_CHUNK"


def _test_signal_hook() -> tuple[int, int] | None:
    """``(chunk, signum)`` from :data:`TEST_SIGNAL_ENV`, or None when it is unset."""
    spec = os.environ.get(TEST_SIGNAL_ENV)
    if not spec:
        return None
    chunk, _, name = spec.partition(":")
    return int(chunk), int(getattr(signal, name or "SIGINT"))


def make_runner(setup: DynamicSetup, progress: bool = False):
    """The jitted chunk runner of ``setup`` (driver from ``dynamic.driver``), explicit or modal."""
    if getattr(setup, "solver", "explicit") == "modal":
        sampler = setup.sampler
    else:
        sampler = make_sampler(setup, fields=setup.field_every > 0)
    S = min(setup.config.dynamic.chunk_samples, setup.n_samples)
    if setup.config.dynamic.driver == "diffrax":
        return make_diffrax_runner(setup.system, sampler, setup.n_sub, S, progress), S
    return make_chunk_runner(setup.system, sampler, setup.n_sub, S, _interval_means(setup)), S


def _interval_means(setup: DynamicSetup) -> bool:
    """Whether ``setup`` records its signals as interval means (:mod:`ridgedyn.solvers.sampling`)."""
    return setup.config.dynamic.sampling == "mean"


def run_dynamic(cfg: Config, *, model: SkinModel | None = None, progress: bool = True,
                checkpoint_path: str | Path | None = None, resume: bool = False,
                setup: DynamicSetup | None = None, initial_state: State | None = None,
                warn_stick: bool = True) -> xr.Dataset:
    """Run a dynamic sliding simulation.

    Parameters
    ----------
    cfg : Config
    model : SkinModel, optional
        Reuse an assembled model of ``cfg``.
    progress : bool
        Show a progress bar (simulated ms, rate, ETA) on stderr.
    checkpoint_path : path, optional
        Where checkpoints go (every ``output.checkpoint_interval`` s of wall time and on a signal).
    resume : bool
        Continue from ``checkpoint_path``.
    setup, initial_state : optional
        A prebuilt :class:`DynamicSetup` and a start state (tests, free vibration).
    warn_stick : bool
        End with a :class:`ridgedyn.solvers.resolution.StickResolutionWarning` when the run's stick phases are
        too short for its step (:func:`ridgedyn.solvers.resolution.unresolved`); a sweep passes False and
        reports its points in one warning (:func:`ridgedyn.apps.sweep.warn_short_stick_phases`).

    Returns
    -------
    xarray.Dataset
        See :func:`to_dataset`; ``attrs["complete"] = 1``. A modal run that outgrows its contact
        slots runs the chunk where it did again on 1.25x as many (:func:`ridgedyn.solvers.modal.slots.grow`, at
        most every candidate), with a :class:`ridgedyn.solvers.modal.slots.ContactSlotsWarning`; the answer does
        not depend on the slots.

    Raises
    ------
    RunInterrupted
        On SIGINT/SIGTERM, after writing the checkpoint; carries the partial Dataset.
    NumericalBlowUp
        NaN or energy growth; carries the Dataset up to the last good sample.
    ModelLimitExceeded
        (a :class:`NumericalBlowUp`) In force control, a skin compressed beyond small strain
        (:func:`ridgedyn.physics.strain.over_compressed`); carries the Dataset up to that sample.
    """
    compiled.release_if_crowded()   # a long-lived process stays clear of the kernel's memory-map limit
    setup = setup or build_any_setup(cfg, model, progress=progress)

    def runner_of(su):
        return make_runner(su, progress=progress and cfg.dynamic.driver == "diffrax")

    runner, S = runner_of(setup)
    n_chunks = math.ceil(setup.n_samples / S)
    ckpt = Path(checkpoint_path) if checkpoint_path is not None else None
    chunks: list[dict] = []
    start = 0
    state = initial_state if initial_state is not None else setup.system.initial_state()
    if resume:
        if ckpt is None:
            raise ConfigError("--resume needs a checkpoint path")
        held = checkpoint_extra(ckpt).get("contact_slots")
        if initial_state is None and held is not None and getattr(setup.system, "slots", held) != held:
            setup = dataclasses.replace(setup, system=dataclasses.replace(setup.system, slots=int(held)))  # grown slots
            runner, S = runner_of(setup)
            state = setup.system.initial_state()
        start, state, outs = load_checkpoint(ckpt, checkpoint_key(cfg.hash()), like=state)
        if outs:
            chunks.append(outs)
    bar = None
    if progress and cfg.dynamic.driver == "scan":
        from tqdm import tqdm
        # the span simulated: the duration rounded to whole samples (a total below the bar's count breaks its format)
        bar = tqdm(total=round(setup.n_samples * setup.sample_period * 1e3, 6), unit="ms", desc="simulated", leave=False,
                   bar_format="{desc}: {n:.2f}/{total:.2f} ms |{bar}| [{elapsed}<{remaining}, {rate_fmt}]")

    def advance(samples_done):   # to the samples done, never past the total (a float sum one ulp over made tqdm warn)
        if bar is not None:
            bar.update(min(samples_done * setup.sample_period * 1e3, bar.total) - bar.n)

    advance(min(start * S, setup.n_samples))
    last_ckpt = time.monotonic()
    hook = _test_signal_hook()

    def outputs_so_far():
        return {k: np.concatenate([c[k] for c in chunks], axis=0) for k in chunks[0]} if chunks else {}

    def save(chunk_done):
        if ckpt is not None:
            save_checkpoint(ckpt, key=checkpoint_key(cfg.hash()), chunk=chunk_done, state=state,
                            outputs=outputs_so_far(), extra={"contact_slots": int(getattr(setup.system, "slots", 0))})

    try:
        with interrupts.polling():
            c = start
            while c < n_chunks:
                before = state
                state, out = runner(state)
                bad = int(state.bad_step)
                if bad >= 0 and slots.outgrown(setup.system, state):
                    setup, state = _grow_slots(setup, before)     # the chunk again, from its start, on more slots
                    runner, S = runner_of(setup)
                    continue
                out = jax.device_get(out)
                chunks.append(out)
                if bad >= 0:
                    keep = max(0, (bad - 1) // setup.n_sub) if bad > 0 else 0
                    allouts = outputs_so_far()
                    partial = {k: v[:keep + 1] for k, v in allouts.items()}
                    ds = to_dataset(setup, _concat([partial], keep + 1, max(setup.field_every, 1)), False)
                    raise NumericalBlowUp(blowup_message(setup, bad, state), ds)
                # force control: the skin within small strain (the chunk's samples only; all of them on a stop)
                done = sum(len(ch["core_position"]) for ch in chunks[:-1])
                limit = _compression_limit(setup, out, done, outputs_so_far)
                if limit is not None:
                    ds, why = limit
                    raise ModelLimitExceeded(why, ds)
                advance(min((c + 1) * S, setup.n_samples))
                if hook is not None and c + 1 == hook[0]:
                    signal.raise_signal(hook[1])       # the testing hook (TEST_SIGNAL_ENV)
                if interrupts.received() is not None:
                    save(c + 1)
                    n_done = min((c + 1) * S, setup.n_samples)
                    ds = to_dataset(setup, _concat(chunks, n_done, max(setup.field_every, 1)), False, state)
                    raise RunInterrupted(ds, interrupts.received(), ckpt)
                if ckpt is not None and time.monotonic() - last_ckpt >= cfg.output.checkpoint_interval:
                    save(c + 1)
                    last_ckpt = time.monotonic()
                c += 1
    finally:
        if bar is not None:
            bar.close()
    ds = to_dataset(setup, _concat(chunks, setup.n_samples, max(setup.field_every, 1)), True, state)
    if warn_stick:
        resolution.warn_unresolved_stick(summarize(ds), ds.attrs["solver"])
    return ds


def _grow_slots(setup, state):
    """``(setup, state)`` on more contact slots (:func:`ridgedyn.solvers.modal.slots.grow`), with a warning."""
    sysm = setup.system
    grown, state = slots.grow(sysm, state)
    warnings.warn(slots.ContactSlotsWarning(
        f"more contact candidates touched at once than the {sysm.slots} slots of dynamic.modal_contact_slots = "
        f"{setup.config.dynamic.modal_contact_slots:g} hold (of {sysm.n_cand} candidates) in the chunk from "
        f"t = {int(state.n) * setup.dt * 1e3:.4g} ms: running that chunk again on {grown.slots} (the answer does not change; "
        f"set it higher to save the repeated chunk)"), stacklevel=3)
    return dataclasses.replace(setup, system=grown), state


def _batch_key(setup: DynamicSetup):
    """Setups with equal keys can share one vmapped loop: same mesh/operator, shapes, static switches, steps."""
    rest = eqx.tree_at(lambda s: s.K, setup.system, None, is_leaf=lambda x: x is None)
    leaves, tree = jax.tree_util.tree_flatten(rest)
    return (tree, tuple((np.shape(x), np.asarray(x).dtype.str) for x in leaves), setup.n_sub, setup.n_samples,
            setup.field_every, id(setup.model), setup.config.dynamic.chunk_samples, setup.config.dynamic.sampling)


def run_batch(cfgs, *, model: SkinModel | None = None, progress: bool = False,
              warn_stick: bool = True) -> list[xr.Dataset]:
    """Run many configurations, batching with :func:`jax.vmap` those that differ only in non-shape parameters.

    Configurations sharing the mesh (geometry, mesh and material sections), the contact node set, the
    static switches (loading mode, friction-law form, surface table size, output fields) and the time
    grid (same ``dt`` sub-stepping and sample count) run as one vmapped loop; the others run one by
    one. Typical batchable sweeps: friction coefficients, indentation or normal force, scan velocity,
    surface amplitude, damping ratio at fixed anchors when ``dt`` stays the same.

    Parameters
    ----------
    cfgs : sequence of Config
    model : SkinModel, optional
        Shared model, valid for every configuration (same geometry/mesh/material).
    progress, warn_stick : bool
        As :func:`run_dynamic`'s, for every run.

    Returns
    -------
    list of xarray.Dataset
        In the order of ``cfgs``; each as :func:`run_dynamic` returns it. A run that blew up is
        returned up to the last good sample with ``attrs["complete"] = 0`` and the message
        :func:`run_dynamic` would have raised in ``attrs["blowup"]``.
    """
    cfgs = list(cfgs)
    compiled.release_if_crowded()
    models: dict = {}

    def model_for(c):
        key = json_key(c)
        if model is not None:
            return model
        if key not in models:
            models[key] = build_model(c)
        return models[key]

    def json_key(c):
        d = c.to_dict()
        return str({k: d[k] for k in ("geometry", "mesh", "material", "contact")})

    setups = [build_any_setup(c, model_for(c)) for c in cfgs]
    groups: dict = {}
    # modal runs go one by one: under vmap the contact solve's branches (keep / Woodbury-update / invert the
    # Jacobian) become selects that evaluate every branch, and a batch of 4 ran 9x slower than one by one
    for i, su in enumerate(setups):
        key = ("modal", i) if getattr(su, "solver", "explicit") == "modal" else _batch_key(su)
        groups.setdefault(key, []).append(i)
    results: list = [None] * len(cfgs)
    for idx in groups.values():
        if len(idx) == 1:
            i = idx[0]
            try:
                results[i] = run_dynamic(cfgs[i], setup=setups[i], progress=progress, warn_stick=warn_stick)
            except NumericalBlowUp as exc:   # returned as the batched runs' failures are, not raised
                results[i] = exc.dataset
                results[i].attrs["blowup"] = str(exc)
            continue
        sus = [setups[i] for i in idx]
        K = sus[0].system.K
        rest = [eqx.tree_at(lambda s: s.K, su.system, None, is_leaf=lambda x: x is None) for su in sus]
        systems = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *rest)
        states = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *[su.system.initial_state() for su in sus])
        sampler = make_sampler(sus[0], fields=sus[0].field_every > 0)
        S = min(sus[0].config.dynamic.chunk_samples, sus[0].n_samples)
        chunks = []
        for _ in range(math.ceil(sus[0].n_samples / S)):
            states, out = run_chunk_batch(K, systems, sampler, states, sus[0].n_sub, S, _interval_means(sus[0]))
            chunks.append(jax.device_get(out))
        bad = np.asarray(states.bad_step)
        for j, i in enumerate(idx):
            own = [{k: v[j] for k, v in c.items()} for c in chunks]
            final = jax.tree_util.tree_map(lambda a: a[j], states)
            limit = _compression_limit(sus[j], _concat(own, sus[j].n_samples, 1)) if bad[j] < 0 else None
            if bad[j] >= 0:
                keep = max(0, (int(bad[j]) - 1) // sus[j].n_sub) + 1
                results[i] = to_dataset(sus[j], _concat(own, keep, max(sus[j].field_every, 1)), False)
                results[i].attrs["blowup"] = blowup_message(sus[j], int(bad[j]), final)  # a failed run, not a result
            elif limit is not None:
                results[i], results[i].attrs["blowup"] = limit[0], limit[1]
            else:
                results[i] = to_dataset(sus[j], _concat(own, sus[j].n_samples, max(sus[j].field_every, 1)), True,
                                        final)
                if warn_stick:
                    resolution.warn_unresolved_stick(summarize(results[i]), results[i].attrs["solver"])
    return results


def _compression_limit(setup: DynamicSetup, chunk: dict, done: int = 0, everything=None
                       ) -> tuple[xr.Dataset, str] | None:
    """``(dataset up to it, message)`` if the samples of ``chunk`` compress the skin beyond small strain
    (:func:`ridgedyn.physics.strain.over_compressed`; force control only), else None.

    ``chunk`` holds the samples from number ``done`` on; ``everything()`` returns all the samples so far (called only
    on a stop; default: ``chunk`` is all of them).
    """
    n = max(0, min(len(chunk["core_position"]), setup.n_samples - done))
    over = strain.over_compressed(setup.config, {k: chunk[k][:n] for k in ("core_position", "pressure",
                                                                              "normal_force")}) if n else None
    if over is None:
        return None
    i = done + over[0]
    outs = everything() if everything is not None else chunk
    ds = to_dataset(setup, _concat([outs], i + 1, max(setup.field_every, 1)), False)
    return ds, f"the run stopped at t = {(i + 1) * setup.sample_period:.6g} s: {over[1]}. Results up to it were kept."


def _modal_causes(setup: DynamicSetup, state) -> list[str]:
    """The failures :meth:`ModalSystem.failure` reads off the frozen ``state``, as clauses."""
    dyn = setup.config.dynamic
    why = setup.system.failure(state)
    causes = []
    if why["reach"]:
        causes.append(f"a contact node outside dynamic.modal_reach = {dyn.modal_reach:g} m touched the surface "
                      f"({why['pen_other']:.3g} m into it): raise dynamic.modal_reach, or 0 for every contact node")
    if why["unconverged"]:
        causes.append(f"the contact solve left {why['resid']:.3g} N of {why['load']:.3g} N unresolved after "
                      f"dynamic.modal_max_iter = {dyn.modal_max_iter} iterations")
    if why["energy"] or not causes:
        causes.append(f"the kinetic energy became NaN/inf or exceeded {dyn.blowup_factor:g} x the energy put in")
    return causes


def blowup_message(setup: DynamicSetup, bad_step: int, state) -> str:
    """One line on why a run stopped at ``bad_step``, ``state`` the state frozen there (the modal solver names the
    causes it finds in it)."""
    if getattr(setup, "solver", "explicit") == "modal":
        return (f"numerical failure detected at step {bad_step} (t = {bad_step * setup.dt:.6g} s) of the modal solver: "
                f"{'; and '.join(_modal_causes(setup, state))}. "
                f"Results up to t = {max(0, (bad_step - 1) // setup.n_sub) * setup.sample_period:.6g} s were kept.")
    return (f"numerical blow-up detected at step {bad_step} (t = {bad_step * setup.dt:.6g} s): the kinetic energy "
            f"became NaN/inf or exceeded {setup.config.dynamic.blowup_factor:g} x the energy put in. Likely cause: "
            f"the time step (dt = {setup.dt:.4g} s, stable limit {setup.dt_stable:.4g} s: lower dynamic.dt or "
            f"dynamic.safety) or a contact node driven through the surface (penetration: check loading.indentation, "
            f"surface amplitude and friction against the mesh). Results up to t = "
            f"{max(0, (bad_step - 1) // setup.n_sub) * setup.sample_period:.6g} s were kept.")


def summarize(ds: xr.Dataset) -> dict:
    """Headline numbers of a dynamic run.

    Returns
    -------
    dict
        ``mean_normal_force`` (N), ``mean_friction_force`` (N), ``mean_pressure`` (Pa) and
        ``stick_fraction`` (of in-contact node samples) over the steady window
        (``t >= attrs['steady_from']``); ``slip_events`` (stick -> slip transitions, all
        nodes, whole run); ``energy_balance_error`` (``|E + D_damp + D_visc + D_fric + D_impact - W_ext - E0|``
        at the end, relative to the total dissipation ``D_damp + D_visc + D_fric + D_impact``) and
        ``max_energy_balance_error`` (worst over time, same scale). This balance is computed from terms accumulated
        independently (none is defined as its residual): ``D_impact`` (``impact_dissipated``) from
        the contact corrector's impulses and velocities, ``sum 1/2 m (v - v_pred) . (v - v_prev)``
        over the contact DOFs (the loss ``1/2 m w^2`` of a node stopped within one step: an
        inelastic impact, Abaqus/Explicit's ALLCCDW), and ``D_visc`` (``viscous_dissipated``) the
        Maxwell arms' dissipation integrated in closed form over each step; ``impact_fraction`` is
        the impact's share of the dissipation. ``energy_identity_error`` is the discrete energy identity of central difference,
        ``E* + D_damp + W_arms = W_body + E0`` (``W_body``: centred work of the contact and core forces
        on the body, ``W_arms``: of the body on the Maxwell arms, ``E*`` the energy of ``g_inf K``), which
        holds to round-off when the integrator and its energies are consistent (same scale); energies (J);
        ``max_penetration`` (m, after the first step) and ``initial_overlap`` (m, of the undeformed skin
        with the surface at t = 0); ``dt``, ``dt_stable`` (s), ``steps``, ``samples``, ``complete``;
        ``added_mass_fraction`` (selective mass scaling, 0 when off); ``max_compression``, the skin's largest
        compression as a share of the slab's height (:func:`ridgedyn.physics.strain.compression_share`);
        ``stick_phase_steps``, the mean stick phase in
        time steps over the steady window, and ``stick_onsets`` there (:func:`ridgedyn.solvers.resolution.stick_phase_steps`).
    """
    t = ds["time"].values
    steady = t >= float(ds.attrs.get("steady_from", 0.0))
    if not steady.any():
        steady = np.ones_like(t, bool)
    st = ds["contact_state"].values
    inc = st[steady] > 0
    stick_fraction = float((st[steady] == STICK).sum() / inc.sum()) if inc.sum() else float("nan")
    slip_events = int(((st[:-1] != SLIP) & (st[1:] == SLIP)).sum()) if st.shape[0] > 1 else 0
    e0 = float(ds.attrs.get("initial_energy", 0.0))
    pen = ds["penetration"].values
    d_impact = ds["impact_dissipated"].values
    zero = np.zeros_like(t)
    d_visc = ds["viscous_dissipated"].values if "viscous_dissipated" in ds else zero
    bal = ds["kinetic"].values + ds["strain"].values + ds["damping_dissipated"].values + d_visc \
        + ds["friction_dissipated"].values + d_impact - ds["external_work"].values - e0
    diss = ds["damping_dissipated"].values + d_visc + ds["friction_dissipated"].values + d_impact
    scale = max(float(diss[-1]), 1e-300)
    # the identity: E* (strain less the arms' stored energy) + D_damp + W_arms - W_body - E*_0
    arms = ds["viscous_stored"].values if "viscous_stored" in ds else zero
    w_arms = ds["viscous_work"].values if "viscous_work" in ds else zero
    ident = ds["kinetic"].values + ds["strain"].values - arms + ds["damping_dissipated"].values + w_arms \
        - ds["body_work"].values - (e0 - arms[0])
    return dict(
        mean_normal_force=float(ds["normal_force"].values[steady].mean()),
        mean_friction_force=float(ds["friction_force"].values[steady].mean()),
        mean_pressure=float(ds["pressure"].values[steady].mean()),
        stick_fraction=stick_fraction, slip_events=slip_events,
        energy_balance_error=float(abs(bal[-1]) / scale),
        max_energy_balance_error=float(np.max(np.abs(bal)) / scale),
        energy_identity_error=float(np.max(np.abs(ident)) / scale),
        impact_dissipated=float(d_impact[-1]), impact_fraction=float(d_impact[-1] / scale),
        viscous_dissipated=float(d_visc[-1]),
        external_work=float(ds["external_work"].values[-1]),
        damping_dissipated=float(ds["damping_dissipated"].values[-1]),
        friction_dissipated=float(ds["friction_dissipated"].values[-1]),
        min_friction_dissipation_increment=float(np.min(np.diff(ds["friction_dissipated"].values))) if t.size > 1 else 0.0,
        # the undeformed summits may overlap the surface's bumps at t = 0 (the surface's reference
        # line starts at the apex height); the first step's corrector removes that overlap (booked
        # as impact work), after which no node is inside the surface
        max_penetration=float(pen[t > 0].max()) if (t > 0).any() else 0.0,
        initial_overlap=float(pen[0]) if t[0] == 0 else 0.0,
        dt=float(ds.attrs["dt"]), dt_stable=float(ds.attrs["dt_stable"]), steps=int(ds.attrs["steps"]),
        samples=int(t.size), complete=bool(ds.attrs.get("complete", 1)),
        added_mass_fraction=float(ds.attrs.get("added_mass_fraction", 0.0)),
        max_compression=float(ds.attrs.get("max_compression", float("nan"))),
        **dict(zip(("stick_phase_steps", "stick_onsets"), resolution.stick_phase_steps(ds, steady))),
    )


