"""Static frictionless indentation of the skin's top surface by a rigid flat: contact patches from the load.

The flat's lower face is at ``y = apex_y - delta``; every top node must stay below it,
``y_i + u_y,i <= apex_y - delta``. The linear-elastic problem with the base fixed is solved by a
primal active set: nodes in contact get ``u_y`` prescribed (x left free: no friction), nodes whose
reaction would pull the flat are released, nodes that penetrate are added, until the set repeats.
Under a prescribed total force the indentation ``delta`` is found by bracketing and Brent's method.

Used to check that a mesh resolves the crests (patch width and summit stiffness converge with
``mesh.contact_spacing``) and to size ``mesh.contact_band`` from a load.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.optimize import brentq
from scipy.sparse.linalg import splu


@dataclass(frozen=True)
class Indentation:
    """Result of one static indentation.

    Attributes
    ----------
    delta : float
        Indentation of the flat below the highest apex (m).
    force : float
        Total normal force on the skin (N, compression positive; ``depth`` included).
    active : bool array (n_top,)
        Top nodes in contact, in the order of ``model.top``.
    halfwidth : ndarray (n_ridges,)
        Half-width (m) of each ridge's contact patch: the mean of the farthest node in contact and
        the nearest node beyond it, measured from the apex axis (0 where the ridge does not touch).
    u : ndarray (ndof,)
        Displacement (m).
    """

    delta: float
    force: float
    active: np.ndarray
    halfwidth: np.ndarray
    u: np.ndarray


def indent(model, delta: float, max_iter: int = 200) -> Indentation:
    """Press a rigid frictionless flat ``delta`` (m) below the highest apex into ``model``'s top surface."""
    fe, g = model.fe, model.geometry
    K = fe.K.tocsr()
    top = model.top
    y0 = fe.basis.doflocs[1, top[:, 1]]
    ytop = max(float(y0.max()), g.apex_y)
    gap = ytop - y0                                  # >= 0
    base = model.base
    active = gap <= delta
    seen = set()
    for _ in range(max_iter):
        key = active.tobytes()
        if key in seen:
            break
        seen.add(key)
        pres = np.concatenate([base, top[active, 1]])
        vals = np.concatenate([np.zeros(base.size), gap[active] - delta])
        u = np.zeros(fe.ndof)
        u[pres] = vals
        free = np.setdiff1d(np.arange(fe.ndof), pres)
        if free.size:
            u[free] = splu(sp.csc_matrix(K[free][:, free])).solve(-(K[free][:, pres] @ vals))
        r = K @ u                                     # reaction: force the flat exerts on the node
        ry = r[top[:, 1]]
        release = active & (ry > 0)                   # the flat would have to pull
        penetrate = ~active & (u[top[:, 1]] > gap - delta + 1e-12 * max(delta, 1e-300))
        if not release.any() and not penetrate.any():
            break
        active = (active & ~release) | penetrate
    force = float(-np.sum(r[top[active, 1]]))
    x = fe.basis.doflocs[0, top[:, 0]]
    hw = np.zeros(g.n_ridges)
    for k, xa in enumerate(g.apex_x):
        on = np.abs(x - xa) < g.ridge_period / 2
        xi = np.abs(x[on] - xa)
        a = active[on]
        if a.any():
            far = xi[a].max()
            beyond = xi[~a & (xi > far)]
            hw[k] = 0.5 * (far + beyond.min()) if beyond.size else far
    return Indentation(float(delta), force, active, hw, u)


def indent_to_force(model, force: float, rtol: float = 1e-6) -> Indentation:
    """Indentation under a total normal force ``force`` (N, > 0), found by Brent's method on ``delta``."""
    if not force > 0:
        raise ValueError(f"force must be > 0, got {force!r}")
    g = model.geometry
    d0 = d = g.ridge_height * 1e-3
    while indent(model, d).force < force:
        d *= 2
        if d > g.skin_thickness + g.ridge_height:
            raise ValueError("the load needs an indentation beyond the skin's thickness")
    dd = brentq(lambda s: indent(model, s).force - force, d / 2 if d > d0 else 0.0, d, rtol=rtol)
    return indent(model, dd)
