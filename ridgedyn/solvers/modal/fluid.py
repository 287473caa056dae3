"""The lumped fluid layer of ``core.model = "fluid"`` as one more load of the modal system.

The layer (:mod:`ridgedyn.physics.fluid_core`) is acoustically compact in the band, so its pressure is one
number, ``p = -K_f dV / V``. In the modal system it is a load column like a contact force, whose
"displacement" is the volume change; eliminating the end-of-step pressure leaves a constant rank-one
correction of the contact operator (:class:`FluidCoupling`).
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp


class FluidCoupling(eqx.Module):
    """The lumped fluid layer as one more load of the modal system (:mod:`ridgedyn.physics.fluid_core`).

    Its load vector is ``B = (b, -A)`` (the last load column) with magnitude the pressure ``p``, and its
    "displacement" along ``B`` is the volume change ``s``, so ``p = -kappa s``. Over a step
    ``s1 = s_free + Wc . f + Wss p1`` (``f`` the candidates' forces); eliminating ``p1`` gives
    ``p1 = -c (s_free + Wc . f)``, ``c = kappa / (1 + kappa Wss)``, and the contact operator
    ``W_cc - c Wc Wc^T``: a rank-one, constant correction. The pressure held over the step loses
    ``kappa (s1 - s0)^2 / 2`` against a linear one (booked with the contact's hold loss, as ``impact``).

    Attributes
    ----------
    Wc : (2n,) the candidates' step response to a unit pressure (m/Pa).
    Wss : the volume change per unit end pressure over the step (m^3/Pa).
    kappa : ``K_f / V`` (Pa/m^3); ``c`` (Pa/m^3); ``volume`` ``V`` (m^3).
    """

    Wc: jnp.ndarray
    Wss: jnp.ndarray = eqx.field(converter=jnp.asarray)
    kappa: jnp.ndarray = eqx.field(converter=jnp.asarray)
    c: jnp.ndarray = eqx.field(converter=jnp.asarray)
    volume: jnp.ndarray = eqx.field(converter=jnp.asarray)

    @classmethod
    def build(cls, W_all, n2: int, kappa: float, volume: float) -> "FluidCoupling":
        """From the step operator ``W_all`` (nL, nL) of every load (the fluid's column last), ``n2 = 2n``."""
        Wss = float(W_all[-1, -1])
        return cls(jnp.asarray(W_all[:n2, -1]), Wss, kappa, kappa / (1.0 + kappa * Wss), volume)

    def energy(self, p):
        """Stored energy ``p^2 / (2 kappa)`` (J) at pressure ``p`` (Pa)."""
        return 0.5 * p * p / self.kappa
