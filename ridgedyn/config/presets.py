"""Named configurations: each preset is a set of dotted-key overrides of the defaults."""
from __future__ import annotations

from typing import Any

from ridgedyn.config.schema import INCH

#: Named configurations. ``thesis`` is the default (empty: the defaults are the thesis);
#: ``converged`` spreads the tip load over a rounded apex so forces converge with the mesh;
#: ``dynamic`` is the default of dynamic texture runs: flat-topped ridges in surface contact on the
#: coarse mesh (a usable stable time step; the 60-500 Hz band is mesh-converged);
#: ``dynamic_sharp`` keeps the thesis's sharp apexes in point contact on that mesh (not mesh-converged
#: in amplitude: the point load's compliance grows as log(1/h)).
PRESETS: dict[str, dict[str, Any]] = {
    "thesis": {},
    "converged": {
        "geometry.ridge_profile": "rounded",
        "geometry.tip_radius": 40e-6,
        "contact.patch_halfwidth": 10e-6,
        "mesh.tip_refinement": 4,
    },
    "dynamic": {
        "geometry.ridge_profile": "trapezoid",
        "geometry.top_width": INCH / 128,
        "contact.nodes": "surface",
        "mesh.tip_refinement": 0,
        "quasistatic.tip_load": "constraint",
    },
    "dynamic_sharp": {
        "mesh.tip_refinement": 0,
        "quasistatic.tip_load": "constraint",
    },
}
