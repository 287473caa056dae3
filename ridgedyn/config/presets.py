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
#: ``fingertip`` is the physical fingertip (docs/theory/fingertip-geometry.md gives each value's source
#: and certainty): rounded crests in surface contact on a contact band resolving 50 um textures,
#: viscoelastic skin on a fluid core, 0.75 N in force control, 50 mm/s, a fine random texture
#: (0.1-0.4 mm: 125-500 Hz at 50 mm/s), with Coulomb's law in the surface's frame (its tangential force carries the
#: normal force's share along the texture's slopes, which dominates its vibration where every node slides). It is not the default: with the explicit solver its stable
#: step is tiny, and with the modal solver the dense contact solve of its 860 candidates, on 430 slots that
#: grow as the patch does, costs 3.2-10 ms a step (more as nodes stick), about 6 min per 0.25 s
#: (docs/studies-fingertip.md). Its stick fraction is not converged at the default modal step: from
#: about 20 ms some 50 nodes ride a 10.3 kHz stick-slip cycle of the almost lossless (above 1 kHz)
#: Prony skin, resolved better, with more stick, as dt falls or the cutoff rises, so its band is known to
#: about 4 % (docs/studies-fingertip.md, section 6).
#: ``fingertip_section`` is the main job's dynamic run: :data:`SECTION_RIDGES` ridges of ``fingertip``
#: carrying their share of its normal force and of its core mass (the core's bounce on the skin then
#: keeps the frequency it has under the whole finger), with the modal solver, short ramps and
#: :data:`SECTION_ANALYSED` s analysed after :data:`SECTION_SETTLE` s of settling: the converged
#: sub-section of docs/studies-fingertip.md, in about 15 s.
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
    "fingertip": {
        # crest radius = curvature radius P^2 / (2 pi^2 h) of a sinusoid of the ridge's period and height
        "geometry.ridge_profile": "rounded",
        "geometry.tip_radius": 40e-6,
        "contact.nodes": "surface",
        "contact.frame": "surface",           # Coulomb's law on the texture's own tangent and normal (slopes to 0.05)
        "mesh.tip_refinement": 0,
        "mesh.contact_spacing": 6.25e-6,      # 8 P2 node spacings per 50 um wavelength
        "mesh.contact_band": 100e-6,          # covers the static patch (15-71 um half-width) under 0.75 N
        "material.model": "prony",
        "dynamic.damping_ratio": 0.0,         # the Prony series is the loss; Rayleigh's beta would cut dt 29x
        "material.youngs_modulus": 0.57e6,    # instantaneous E_0: E(1 s) = g(1 s) E_0 = TouchSim's 50 kPa
        "material.poissons_ratio": 0.4,
        "material.depth": 10e-3,              # contact length across the finger (unverified, ~1 cm)
        "core.model": "fluid",
        "dynamic.modal_contact_slots": 0.5,   # 300-414 of the 860 touch in the first 100 ms, then more: the run grows them
        "loading.mode": "force",
        "loading.normal_force": 0.75,
        "scan.velocity": 0.05,
        "surface.kind": "random",
        "surface.lambda_min": 0.1e-3,
        "surface.lambda_max": 0.4e-3,
        "quasistatic.tip_load": "constraint",
    },
    "fingertip_section": {},  # filled below from ``fingertip``
    "dynamic_sharp": {
        "mesh.tip_refinement": 0,
        "quasistatic.tip_load": "constraint",
    },
}

#: Ridges of the ``fingertip`` preset's section (the schema's default ``geometry.n_ridges``) and of
#: ``fingertip_section``; the defaults' core mass (kg), of which the section carries its share.
FINGERTIP_RIDGES = 20
FINGERTIP_CORE_MASS = 1e-3
SECTION_RIDGES = 2
#: Load and scan ramps (s), settling after them (s) and analysed record (s) of ``fingertip_section``: the
#: ramps set the core bouncing, and its ringing decays about 2.8x per 10 ms (a 1.4-1.8 % damping ratio
#: at 930 Hz), so 50 ms of settling leave the texture's response, not the ramp's, in the record.
SECTION_RAMPS = {"loading.ramp_time": 5e-3, "scan.ramp_time": 2e-3}
SECTION_SETTLE = 50e-3
SECTION_ANALYSED = 50e-3
#: contact slots of ``fingertip_section``: its 86 candidates are few enough for the step to be bound by dispatch,
#: not by the solve, so it holds enough to never grow them (docs/theory/modal.md, contact slots)
SECTION_SLOTS = 0.75


def _section(base: dict[str, Any]) -> dict[str, Any]:
    share = SECTION_RIDGES / FINGERTIP_RIDGES
    start = sum(SECTION_RAMPS.values()) + SECTION_SETTLE
    return {**base, "geometry.n_ridges": SECTION_RIDGES, "loading.normal_force": base["loading.normal_force"] * share,
            "loading.core_mass": FINGERTIP_CORE_MASS * share, **SECTION_RAMPS, "dynamic.solver": "modal",
            "dynamic.modal_contact_slots": SECTION_SLOTS,
            "dynamic.duration": start + SECTION_ANALYSED, "spectrum.start_time": start}


PRESETS["fingertip_section"] = _section(PRESETS["fingertip"])
