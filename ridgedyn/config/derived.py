"""Quantities derived from configuration values that the validation pass needs (pure math, no FE)."""
from __future__ import annotations

import math


def fillet_drop(width: float, height: float, radius: float) -> tuple[float, float, float]:
    """Geometry of a circular fillet of ``radius`` in the apex of a triangular ridge.

    Parameters
    ----------
    width, height
        Ridge base width and height (m).
    radius
        Fillet radius (m).

    Returns
    -------
    half_tangent : float
        Horizontal distance (m) from the apex axis to the tangent points.
    tangent_drop : float
        Height (m) of the apex above the tangent points.
    apex_drop : float
        How much lower (m) the filleted apex is than the sharp one.
    """
    half = width / 2
    a = math.atan2(half, height)  # half apex angle
    t = radius / math.tan(a)      # tangent length along the flank from the sharp apex
    return t * math.sin(a), t * math.cos(a), radius / math.sin(a) - radius



#: the modal step (s) the dt-convergence study found converged (docs/theory/modal.md): the default step's bound, and
#: a longer explicit ``dynamic.modal_dt`` warns (:class:`ridgedyn.physics.preflight.ModalStepWarning`)
CONVERGED_MODAL_DT = 6.25e-6
#: the default modal step takes at least this many steps a sample
DEFAULT_MODAL_SUBSTEPS = 8


def modal_substeps(sample_rate: float, modal_dt: float) -> int:
    """Modal steps per output sample: the step ``dynamic.modal_dt`` (s) rounded down to divide the sample period
    ``1 / sample_rate`` (Hz), or for ``modal_dt = 0`` the default step, at most :data:`CONVERGED_MODAL_DT` and at
    least :data:`DEFAULT_MODAL_SUBSTEPS` a sample. The set-up steps with it and the preflight warns on it."""
    Ts = 1.0 / sample_rate
    if modal_dt == 0:
        return max(DEFAULT_MODAL_SUBSTEPS, int(math.ceil(Ts / CONVERGED_MODAL_DT * (1 - 1e-12))))
    return max(1, int(math.ceil(Ts / modal_dt * (1 - 1e-12))))
