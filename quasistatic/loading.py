"""Normal loading of the tips: the indentation profile across the ridges (curvature rules).

Three rules for the downward displacement ``disp_v`` (m, positive = into the
skin) prescribed at each apex, given the indentation ``delta`` of the middle
tip(s):

``flat``
    every tip is indented by ``delta`` (flat skin on a flat surface).
``thesis``
    the appendix's rule ``disp_v = delta * sqrt(R^2 - (x - x_c)^2) / R``
    (the appendix code omits the ``/R`` because it uses ``radcurve = 1`` m,
    where the two coincide). With the text's R = 5 mm the outer tips of the
    20-ridge section get about 66 % of the middle indentation, i.e. *less*
    normal load at the outer tips: this is what the Results' discussion says
    ("lower vertical force at the outer tips"), and the opposite of the
    Figure 7 caption ("outer ridges have the maximum load"). It is not the
    geometry of a circle either: a rigid circle of R = 5 mm drops by 1.7 mm
    over the same 3.8 mm.
``geometric``
    a rigid circle of radius R pressed so that the middle tip(s) are indented
    by ``delta``: ``disp_v = delta - [(R - sqrt(R^2 - dx^2)) - (R - sqrt(R^2 - dx_m^2))]``.
    Tips with ``disp_v <= 0`` are out of contact and carry no load. At
    R = 5 mm and 2 um only the two middle ridges touch.

Here ``x_c = n_ridges * ridge_period / 2`` is the section centre (the
appendix's ``ax = (Num/2)*pwd``).
"""
from __future__ import annotations

import numpy as np

from ridgedyn.config import ConfigError

RULES = ("flat", "thesis", "geometric")


def indentation_profile(tip_x: np.ndarray, x_center: float, indentation: float, rule: str = "flat",
                        radius: float = 5e-3) -> tuple[np.ndarray, np.ndarray]:
    """Prescribed downward displacement of each tip and its contact state.

    Parameters
    ----------
    tip_x : ndarray, shape (n,)
        Apex x-coordinates (m), left to right.
    x_center : float
        Centre of the finger's curvature (m).
    indentation : float
        Downward displacement of the middle tip(s) (m), >= 0.
    rule : {"flat", "thesis", "geometric"}
    radius : float
        Finger radius of curvature R (m), > 0.

    Returns
    -------
    disp_v : ndarray, shape (n,)
        Downward displacement (m, positive into the skin); 0 where out of contact.
    in_contact : ndarray of bool, shape (n,)
        False for tips that carry no load (``geometric`` rule only).
    """
    tip_x = np.asarray(tip_x, dtype=float)
    if rule not in RULES:
        raise ConfigError(f"loading.curvature must be one of {', '.join(map(repr, RULES))}, got {rule!r}")
    dx = tip_x - x_center
    if rule == "flat":
        return np.full(tip_x.shape, float(indentation)), np.ones(tip_x.shape, bool)
    if np.any(np.abs(dx) >= radius):
        raise ConfigError(f"loading.curvature_radius must be in ({np.abs(dx).max():.4g}, 10] (wider than the "
                          f"half-section) for the {rule!r} rule, got {radius!r}")
    if rule == "thesis":
        return indentation * np.sqrt(radius ** 2 - dx ** 2) / radius, np.ones(tip_x.shape, bool)
    drop = radius - np.sqrt(radius ** 2 - dx ** 2)
    dv = indentation - (drop - drop.min())
    contact = dv > 0
    return np.where(contact, dv, 0.0), contact
