"""What every dynamic solver's set-up holds: the fields and the helpers the run loop reads from either one.

:class:`ridgedyn.solvers.explicit.setup.DynamicSetup` and :class:`ridgedyn.solvers.modal.setup.ModalSetup`
extend :class:`SolverSetup` with their own parts; :func:`ridgedyn.solvers.run.run_dynamic`, the results writer
and the analyses see only these.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ridgedyn.config import Config
from ridgedyn.fem.model import SkinModel
from ridgedyn.physics.sensors import BaseSensor, StressProbes


@dataclass(frozen=True, eq=False)
class SolverSetup:
    """The assembled dynamic problem of one configuration, as far as it does not depend on the solver.

    Attributes
    ----------
    config : Config
    system : equinox module, the solver's system (``ExplicitSystem`` or ``ModalSystem``), with a ``dt`` field.
    model : SkinModel
    contact_dofs : int (nc, 2)
        (x, y) DOFs of the contact nodes, left to right.
    dt, dt_stable : float
        Step used and its stable limit (s; ``inf`` for a solver without one).
    omega_max : float
        Largest angular frequency (rad/s) the solver resolves: of ``M^-1 K`` (explicit), of the retained modes (modal).
    alpha, beta : float
        Rayleigh coefficients (1/s, s).
    n_sub : int
        Steps per output sample; ``sample_period = n_sub * dt``.
    n_samples : int
        Output samples of the whole run.
    base_y : int array
        Vertical base DOFs; ``core_area`` (m^2) = base length x depth.
    probes : StressProbes
    base_sensor : BaseSensor
    field_every : int
        Samples between full-field snapshots (0: none).
    """

    config: Config
    system: Any
    model: SkinModel
    contact_dofs: np.ndarray
    dt: float
    dt_stable: float
    omega_max: float
    alpha: float
    beta: float
    n_sub: int
    n_samples: int
    base_y: np.ndarray
    core_area: float
    probes: StressProbes
    base_sensor: BaseSensor
    field_every: int

    @property
    def sample_period(self) -> float:
        """Output sample period (s)."""
        return self.n_sub * self.dt

    def steady_from(self) -> float:
        """Start (s) of the steady sliding window: after the load and the velocity ramps."""
        c = self.config
        return c.loading.ramp_time + c.scan.ramp_time

    def with_system(self, **changes) -> "SolverSetup":
        """Copy with fields of the system replaced (e.g. ``apex_y=...``, ``dt=...``).

        For tests and studies only: a changed ``dt`` (the set-up's too) bypasses the checks that chose it.
        """
        sysm = self.system
        for k, v in changes.items():
            sysm = eqx.tree_at(lambda s, k=k: getattr(s, k), sysm, jnp.asarray(v))
        extra = {"dt": float(changes["dt"])} if "dt" in changes else {}
        return dataclasses.replace(self, system=sysm, **extra)
