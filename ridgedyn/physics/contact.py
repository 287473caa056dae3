"""Exact per-node unilateral contact with Coulomb friction (kinematic predictor/corrector, lumped mass).

The rigid surface lies *above* the skin's contact nodes: its lower face is at
``y_s(x, t) = Y(t) - z(x - s(t))`` (``Y`` the loading level, ``z`` the
profile, ``s`` the scan position). A node at ``(x, y)`` must satisfy
``y <= y_s(x)``. Coulomb's law is applied in one of two frames (:data:`FRAMES`,
``contact.frame``): ``small_slope`` takes the normal as ``-y`` and the tangent as ``x`` (the
slopes of the profiles of interest are below a few per cent, and the normal force's share along
``x``, ``z' Fn``, is left out); ``surface`` applies it on the surface's own tangent and normal at
the node (:func:`correct_surface_frame`).

After the explicit predictor gives a node's free position ``(x*, y*)`` at
``t_{n+1}``, the corrector (as in Abaqus/Explicit's kinematic contact) applies
the force that the node's own lumped mass needs to meet the constraints
exactly within the step, ``f = m (x_{n+1} - x*) / dt^2``:

* normal: if ``y* > y_s(x*)`` the node is put on the surface, ``Fn = m_y (y* - y_s) / dt^2 >= 0``;
* stick trial: the node keeps the surface material point it touched at ``t_n``,
  ``x_t = x_n + (s_{n+1} - s_n)``, needing ``Ft_t = m_x (x_t - x*) / dt^2``;
* if ``|Ft_t| <= limit`` it sticks (moves with the surface exactly), else it slips with
  ``Ft = limit * sign(Ft_t)`` (radial return: maximal dissipation);
* on a sloped profile the surface height under the node depends on where it ends up, so
  ``Fn`` is re-evaluated at the corrected abscissa ``x_{n+1}`` (a few fixed-point passes):
  the node ends exactly on the surface, ``y_{n+1} = y_s(x_{n+1})``, and ``|Ft| <= limit(Fn)``;
* ``limit = mu * F0 * (Fn / F0)^m``, with ``F0 = p0 * a`` per node (``a`` its tributary contact
  area, ``p0`` the reference pressure), i.e. a local friction stress ``mu p0 (p / p0)^m`` in the
  node's contact pressure ``p = Fn / a``: a law in pressure, so a refined mesh, whose nodes carry
  less force each, gives the same total friction; ``mu = mu_s`` for a node not slipping in the previous
  step, ``mu(v) = mu_k + (mu_s - mu_k) exp(-|v| / v_c)`` (or ``mu_k`` when ``v_c = 0``) for a
  slipping one, ``v`` its slip rate in the previous step.

No penalty stiffness, no regularisation: a sticking node does not creep and the
stable time step is the one of the free skin.
"""
from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ridgedyn.physics.surfaces import profile_slope

SEPARATED, STICK, SLIP = 0, 1, 2

#: ``contact.frame``: the frames Coulomb's law may be applied in (see the module docstring)
FRAMES = ("small_slope", "surface")


class FrictionLaw(eqx.Module):
    """Coulomb friction with optional velocity weakening and sub-linear pressure dependence.

    Attributes
    ----------
    mu_static, mu_kinetic : float
    weakening_velocity : float
        ``v_c`` (m/s); 0 = a plain static/kinetic switch.
    pressure_exponent : float
        ``m`` in ``(0, 1]``; 1 = Coulomb.
    reference_force : float or array (nc,)
        ``F0`` (N) of the sub-linear law, per node: ``p0 * a`` (reference pressure times the
        node's tributary area, see :func:`ridgedyn.solvers.explicit.setup.contact_areas`).
    frame : str
        One of :data:`FRAMES`: the frame the law is applied in (:func:`correct` dispatches on it).
    """

    mu_static: jnp.ndarray = eqx.field(converter=jnp.asarray)
    mu_kinetic: jnp.ndarray = eqx.field(converter=jnp.asarray)
    weakening_velocity: float = eqx.field(static=True, default=0.0)
    pressure_exponent: float = eqx.field(static=True, default=1.0)
    reference_force: jnp.ndarray = eqx.field(converter=jnp.asarray, default=1.0)
    frame: str = eqx.field(static=True, default="small_slope")

    def __check_init__(self):
        if self.frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got {self.frame!r}")

    def mu_slip(self, slip_rate):
        """Friction coefficient of a slipping node at slip rate ``slip_rate`` (m/s)."""
        if self.weakening_velocity > 0:
            return self.mu_kinetic + (self.mu_static - self.mu_kinetic) * jnp.exp(
                -jnp.abs(slip_rate) / self.weakening_velocity)
        return jnp.full_like(slip_rate, self.mu_kinetic)

    def load_term(self, fn):
        """``F0 (Fn / F0)^m`` (N); ``Fn`` itself when ``m = 1``."""
        if self.pressure_exponent == 1.0:
            return fn
        f0 = self.reference_force
        return f0 * jnp.power(jnp.maximum(fn, 0.0) / f0, self.pressure_exponent)


def frame_coefficients(zslope):
    """``(a, b)`` (n,) each, the surface's frame under slopes ``zslope = z'`` (n,): with ``g = -z'`` the slope of its
    lower face and ``c = sqrt(1 + g^2)``, ``a = g / c`` and ``b = 1 / c``, so that a force ``(Fx, -Fn)`` has the
    normal component ``N = a Fx + b Fn`` and the tangential one ``T = b Fx - a Fn`` (:func:`surface_components`)."""
    g = -zslope
    c = jnp.sqrt(1.0 + g * g)
    return g / c, 1.0 / c


def surface_components(fx, fn, zslope):
    """``(T, N)`` (N, (n,) each): the force ``(fx, -fn)`` on a node on the surface's tangent ``(1, g) / c`` and on
    its normal into the skin ``(g, -1) / c`` under slopes ``zslope = z'`` (:func:`frame_coefficients`)."""
    a, b = frame_coefficients(zslope)
    return b * fx - a * fn, a * fx + b * fn


def sliding_normal_work(prev_state, state, fn, dy, dlevel):
    """The normal force's work (J) on the slip relative to the surface in one step of the surface frame's law,
    ``sum fn (dy - dY)`` over the nodes on the surface at both ends of the step.

    On a tilted surface a sliding node's slip has a vertical part, and the contact force ``(Ft, -Fn)`` does the work
    ``-F . slip = mu N |slip|`` on it, of which this is the normal force's share: the solvers book it as sliding
    dissipation rather than as the surface's work (their balance's sum of the two is unchanged). ``prev_state``,
    ``state`` (n,) the contact states at the step's start and end, ``fn`` (n,) (N), ``dy`` (n,) the nodes' vertical
    displacements in the step (m), ``dlevel`` the surface's (m).
    """
    on = (prev_state != SEPARATED) & (state != SEPARATED)
    return jnp.sum(jnp.where(on, fn * (dy - dlevel), 0.0))


def correct(x_pred, y_pred, x_prev, mx, my, dt, level, shift, dshift, height, law: FrictionLaw,
            prev_state, prev_slip_rate, n_iter: int = 8, grip=None):
    """Kinematic contact corrector for all contact nodes at once, in the frame ``law.frame``.

    Parameters
    ----------
    x_pred, y_pred : arrays (nc,)
        Predicted (free) node positions at ``t_{n+1}`` (m).
    x_prev : array (nc,)
        Node x-positions at ``t_n`` (m).
    mx, my : arrays (nc,)
        Lumped masses of the x and y DOFs (kg).
    dt : float
        Time step (s).
    level : float
        ``Y(t_{n+1})`` (m), the height of the surface's reference line.
    shift, dshift : float
        ``s(t_{n+1})`` and ``s(t_{n+1}) - s(t_n)`` (m).
    height : callable
        Profile ``z(xi)`` (m).
    law : FrictionLaw
    prev_state : int array (nc,)
        :data:`SEPARATED`, :data:`STICK` or :data:`SLIP` in the previous step.
    prev_slip_rate : array (nc,)
        Slip rate (m/s) in the previous step.
    n_iter : int
        Fixed-point passes coupling the normal force to the slip abscissa on sloped profiles
        (on a flat profile the first pass is exact).
    grip : array (nc,) or None
        Factor on each node's friction coefficient (None: 1). 0 for a node whose x-DOF is held (a side
        wall): it gets no friction force and keeps its predicted abscissa, so the held DOF never moves.

    Returns
    -------
    x_new, y_new : arrays (nc,)
        Corrected positions (m).
    fn : array (nc,)
        Normal force (N, >= 0), pushing the node in ``-y``.
    ft : array (nc,)
        Tangential force on the node (N, along +x).
    state : int array (nc,)
    slip_rate : array (nc,)
        ``|x_new - x_prev - dshift| / dt`` (m/s).
    """
    if law.frame == "surface":
        return correct_surface_frame(x_pred, y_pred, x_prev, mx, my, dt, level, shift, dshift, height, law,
                                     prev_state, prev_slip_rate, n_iter, grip)
    dt2 = dt * dt
    ys_pred = level - height(x_pred - shift)
    touching = y_pred > ys_pred
    x_stick = x_prev + dshift
    ft_trial = mx * (x_stick - x_pred) / dt2
    mu = jnp.where(prev_state == SLIP, law.mu_slip(prev_slip_rate), law.mu_static)
    if grip is not None:
        mu = mu * grip
    # normal force and slip position are coupled through the surface slope under the node: a few
    # fixed-point passes (each shrinks the mismatch by ~ mu * slope * my / mx, < 1e-2 for the
    # profiles of interest) make Fn consistent with the final abscissa to rounding
    ys_new = ys_pred
    sticks = jnp.ones_like(touching)
    ft = ft_trial
    x_c = x_pred
    for _ in range(n_iter):
        fn_k = jnp.where(touching, jnp.maximum(my * (y_pred - ys_new) / dt2, 0.0), 0.0)
        limit = mu * law.load_term(fn_k)
        sticks = jnp.abs(ft_trial) <= limit
        ft = jnp.where(sticks, ft_trial, jnp.sign(ft_trial) * limit)
        x_c = jnp.where(sticks, x_stick, x_pred + ft * dt2 / mx)
        ys_new = level - height(x_c - shift)
    in_contact = touching & (y_pred > ys_new)
    x_new = jnp.where(in_contact, x_c, x_pred)
    y_new = jnp.where(in_contact, ys_new, y_pred)
    fn = jnp.where(in_contact, my * (y_pred - ys_new) / dt2, 0.0)
    ft = jnp.where(in_contact, ft, 0.0)
    state = jnp.where(in_contact, jnp.where(sticks, STICK, SLIP), SEPARATED).astype(jnp.int32)
    slip_rate = jnp.where(state == SLIP, jnp.abs(x_new - x_prev - dshift) / dt, 0.0)
    return x_new, y_new, fn, ft, state, slip_rate


def correct_surface_frame(x_pred, y_pred, x_prev, mx, my, dt, level, shift, dshift, height, law: FrictionLaw,
                          prev_state, prev_slip_rate, n_iter: int = 8, grip=None):
    """:func:`correct` with Coulomb's law on the surface's own tangent and normal under each node.

    The corrector's forces are still those the node's lumped masses need, ``Fx = m_x (x - x*) / dt^2`` and
    ``Fy = -Fn = m_y (y - y*) / dt^2``, and a touching node still ends on the surface, ``y = y_s(x)``; what
    changes is the law between them. With ``g = dy_s/dx = -z'(x - s)`` the slope of the surface's lower face,
    its unit tangent is ``t = (1, g) / c`` and its normal into the skin ``n = (g, -1) / c``, ``c = sqrt(1 + g^2)``,
    so the force's components are ``N = F.n = (g Fx + Fn) / c`` and ``T = F.t = (Fx - g Fn) / c``.

    * stick trial: the node keeps its surface material point, ``x_t = x_n + (s_{n+1} - s_n)``, with the forces
      that needs; it sticks when ``|T| <= mu L(N)`` there (``L`` the pressure law, :meth:`FrictionLaw.load_term`);
    * slip: the node slides on the surface with ``T = sign(T_trial) mu L(N)``, i.e. ``Fx = g Fn + sign mu c L(N)``
      (for Coulomb ``Fx = Fn (g + sign mu) / (1 - sign mu g)``, in closed form), the abscissa, the normal force and
      the slope under it made consistent by ``n_iter`` fixed-point passes, as in :func:`correct`.

    On a flat surface (``g = 0``) this is :func:`correct` exactly. A node pressed straight onto a plane of slope
    ``g`` sticks when ``|g| <= mu`` and slides down it otherwise (``tests/test_contact_frame.py``). It needs
    ``mu |g| < 1`` in the slip direction (else the surface wedges the node and no sliding solution exists);
    :func:`ridgedyn.physics.preflight.check_surface` refuses a surface and friction that break it.

    Parameters and returns are those of :func:`correct`; ``fn`` is the force's component along ``-y`` and ``ft``
    along ``+x`` (so that the records' sums are the vertical and horizontal forces on the surface, as with the
    small-slope law).
    """
    dt2 = dt * dt

    def surface(x):
        return level - height(x - shift)

    ys_pred = surface(x_pred)
    touching = y_pred > ys_pred
    x_stick = x_prev + dshift
    mu = jnp.where(prev_state == SLIP, law.mu_slip(prev_slip_rate), law.mu_static)
    if grip is not None:
        mu = mu * grip
    ys_stick = surface(x_stick)
    ft_trial = mx * (x_stick - x_pred) / dt2
    fn_trial = jnp.maximum(my * (y_pred - ys_stick) / dt2, 0.0)
    tangential, normal = surface_components(ft_trial, fn_trial, profile_slope(height, x_stick - shift))
    sticks = jnp.abs(tangential) <= mu * law.load_term(jnp.maximum(normal, 0.0))
    sign = jnp.sign(tangential)
    x_c, ys_new, ft_k = x_pred, ys_pred, jnp.zeros_like(x_pred)
    for _ in range(n_iter):
        fn_k = jnp.maximum(my * (y_pred - ys_new) / dt2, 0.0)
        g = -profile_slope(height, x_c - shift)
        if law.pressure_exponent == 1.0:
            ft_k = fn_k * (g + sign * mu) / (1 - sign * mu * g)
        else:
            c = jnp.sqrt(1 + g * g)
            ft_k = g * fn_k + sign * mu * c * law.load_term(jnp.maximum((g * ft_k + fn_k) / c, 0.0))
        x_c = x_pred + ft_k * dt2 / mx
        ys_new = surface(x_c)
    x_c = jnp.where(sticks, x_stick, x_c)
    ys_new = jnp.where(sticks, ys_stick, ys_new)
    in_contact = touching & (y_pred > ys_new)
    x_new = jnp.where(in_contact, x_c, x_pred)
    y_new = jnp.where(in_contact, ys_new, y_pred)
    fn = jnp.where(in_contact, my * (y_pred - ys_new) / dt2, 0.0)
    ft = jnp.where(in_contact, jnp.where(sticks, ft_trial, ft_k), 0.0)
    state = jnp.where(in_contact, jnp.where(sticks, STICK, SLIP), SEPARATED).astype(jnp.int32)
    slip_rate = jnp.where(state == SLIP, jnp.abs(x_new - x_prev - dshift) / dt, 0.0)
    return x_new, y_new, fn, ft, state, slip_rate


def stick_tally(prev, new):
    """Sticking nodes and stick onsets of one step, for the stick-phase diagnostic.

    Parameters
    ----------
    prev, new : (nc,) int
        Contact states (:data:`SEPARATED`, :data:`STICK`, :data:`SLIP`) at the start and at the end of the step.

    Returns
    -------
    sticking, onsets : int
        Nodes sticking at the end of the step, and those among them that did not stick at its start. Summed
        over a run's steps, their ratio is the mean length of a stick phase in time steps
        (:func:`ridgedyn.solvers.run.summarize`).
    """
    stick = new == STICK
    return jnp.sum(stick), jnp.sum(stick & (prev != STICK))
