"""Whether a run's time step resolves its stick phases: the stick-phase diagnostic of a dynamic run.

Both dynamic solvers count, at every time step, the contact nodes that stick at its end and the stick onsets
among them (:func:`ridgedyn.physics.contact.stick_tally`; the run's ``stick_node_steps`` and ``stick_onsets``,
cumulative). Their ratio over the steady window is the mean length of a stick phase in time steps. The output
samples cannot give it: a node that rides a 10 kHz stick-slip cycle sticks for about 20 us, less than one
50 us sample.

A stick phase a few steps long is not resolved in time: the step decides when it ends, so the stick fraction,
the slip events and the friction force's stick-slip content move with the step, while the phase's duration in
seconds does not. Measured with the modal solver (docs/theory/modal.md, section "Stick phases and the time
step"): on the ``dynamic`` preset (its flat surface, 0.1 s) 6.09, 12.4 and 24.2 steps a phase at dt = 6.25, 3.125 and
1.5625 us (38-39 us each time), stick fraction 0.0554, 0.0610, 0.0638 (the explicit solver: 26.1 steps,
0.0629); on the whole ``fingertip`` preset 3.57 and 7.77 steps at 6.25 and 3.125 us, stick fraction 0.116
and 0.151. A run whose stick phases are shorter than :data:`STICK_PHASE_MIN_STEPS` steps, while sticking is
not negligible, ends with a :class:`StickResolutionWarning` naming the step to halve, and on the modal solver the
cutoff to double with it: on the whole fingertip preset in the surface frame a step halved alone moved its 10.3 kHz
stick-slip cycle to the 20 kHz cutoff (4.17 steps, 13 us a phase at 3.125 us), while with the cutoff at 40 kHz the
phases lasted 22.1 and 22.9 us at 6.25 and 3.125 us (docs/studies-fingertip.md, section 6).
"""
from __future__ import annotations

import warnings

import numpy as np

from ridgedyn.physics.contact import STICK

#: a run whose stick phases last fewer time steps than this, on average over the steady window, is warned
#: (:class:`StickResolutionWarning`). Below it the measured stick fractions were 11-43 % below their value
#: at a quarter of the step (6.1-9.8 steps a phase), and the whole fingertip's at 7.77 steps still moves
#: with the step; from 12.4 steps they were 3-5 % below (docs/theory/modal.md, section "Stick phases and the
#: time step")
STICK_PHASE_MIN_STEPS = 10.0
#: ... unless the sampled stick fraction of the steady window is below this: a few short sticks in a sliding
#: run move none of its results
STICK_FRACTION_FLOOR = 0.01


class StickResolutionWarning(UserWarning):
    """A dynamic run's stick phases last only a few time steps: its stick-slip results depend on the step."""


def unresolved(steps, stick_fraction):
    """Whether stick phases of ``steps`` time steps (NaN: none counted) with a stick fraction ``stick_fraction`` are
    too short for the step (:data:`STICK_PHASE_MIN_STEPS`) and frequent enough to matter
    (:data:`STICK_FRACTION_FLOOR`); element-wise on arrays (a sweep's points)."""
    return (np.asarray(steps, float) < STICK_PHASE_MIN_STEPS) & (np.asarray(stick_fraction, float) >= STICK_FRACTION_FLOOR)


def stick_phase_steps(ds, steady) -> tuple[float, int]:
    """Mean stick phase (time steps) and stick onsets over the steady window of a dynamic run.

    Parameters
    ----------
    ds : xarray.Dataset
        A run's ``dynamic.nc`` (:func:`ridgedyn.solvers.run.to_dataset`), with ``stick_node_steps`` and
        ``stick_onsets`` (cumulative counts, one per sample; shape (n_samples,)).
    steady : (n_samples,) bool
        The samples of the steady window (:func:`ridgedyn.solvers.run.summarize`'s).

    Returns
    -------
    steps : float
        Node-steps in stick per stick phase from the first steady sample to the last, the phases being the
        onsets there and the phases already running at the window's start (``contact_state`` there): NaN
        without a phase, or for a file written without the counts. (Per onset alone, a run whose nodes stuck
        from before the window reported phases of 18 800 steps in a 1920-step run.)
    onsets : int
        Stick onsets over that window (0 without the counts).
    """
    if "stick_node_steps" not in ds or "stick_onsets" not in ds:
        return float("nan"), 0
    idx = np.flatnonzero(steady)
    first, last = max(idx[0] - 1, 0), idx[-1]
    sticking = int(ds["stick_node_steps"].values[last]) - int(ds["stick_node_steps"].values[first])
    onsets = int(ds["stick_onsets"].values[last]) - int(ds["stick_onsets"].values[first])
    running = int(np.sum(ds["contact_state"].values[first] == STICK)) if "contact_state" in ds else 0
    phases = onsets + running
    return (sticking / phases if phases else float("nan")), onsets


def resolution_message(summary: dict, solver: str) -> str | None:
    """The :class:`StickResolutionWarning` text for a run of ``solver`` from its summary
    (:func:`ridgedyn.solvers.run.summarize`), or None when its stick phases are resolved, too rare to matter or not
    counted (:func:`unresolved`)."""
    steps, fraction, dt = summary["stick_phase_steps"], summary["stick_fraction"], summary["dt"]
    if not unresolved(steps, fraction):
        return None
    key = "dynamic.modal_dt" if solver == "modal" else "dynamic.dt"
    # the modal solver holds the modes above its cutoff static: with the step refined alone, the whole fingertip
    # preset's 10.3 kHz cycle moved to its 20 kHz cutoff, and it stayed put only with the cutoff doubled too
    # (docs/studies-fingertip.md, section 6)
    also = (" and double dynamic.modal_cutoff with it (refined alone, the step moved the fingertip preset's 10 kHz "
            "stick-slip cycle to the 20 kHz cutoff)") if solver == "modal" else ""
    return (f"the stick phases last {steps:.2f} time steps on average ({steps * dt * 1e6:.3g} us at dt = {dt:.4g} s, "
            f"{summary['stick_onsets']} onsets over the steady window), fewer than {STICK_PHASE_MIN_STEPS:g}: the stick "
            f"fraction ({fraction:.3f}), the slip events and the stick-slip content of the forces depend on the step "
            f"here. Halve {key}{also} to see how much")


def warn_unresolved_stick(summary: dict, solver: str, stacklevel: int = 2) -> None:
    """Issue a :class:`StickResolutionWarning` when :func:`resolution_message` has one."""
    msg = resolution_message(summary, solver)
    if msg is not None:
        warnings.warn(StickResolutionWarning(msg), stacklevel=stacklevel + 1)
