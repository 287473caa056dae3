"""The slow tier's explicit-solver studies can start: CI checks the configurations it does not run.

``tests/test_dynamics_slow.py`` runs only under ``pytest -m slow``. When the default solver became the modal one,
its studies silently switched solver, and three of them then refused their own keys (``dynamic.dt``,
``dynamic.mass_scaling_dt``), unnoticed until the tier was next run. Here every configuration those studies build
goes through the checks a run makes before meshing (:func:`ridgedyn.physics.preflight.check_dynamic`), in well
under a second, so a change of defaults that would break them fails in CI.
"""
import pytest

import test_dynamics_slow as slow
from ridgedyn.physics.preflight import check_dynamic


def _mass_scaling_targets():
    (mark,) = [m for m in slow.test_selective_mass_scaling_and_the_band_of_interest.pytestmark
               if m.name == "parametrize"]
    return [p.values[0] for p in mark.args[1]]


def _configs():
    step = slow.step_config()
    out = {"time step": step, "time step halved": step.replace(**{"dynamic.dt": 1.5625e-6 / 2})}
    for p in slow.MESH_VARIANTS:
        out[p.id], out[p.id + ", refined"] = slow.mesh_configs(p.values[0])
    thesis = slow.thesis_config()
    out["thesis mesh"] = thesis
    for target in _mass_scaling_targets():
        out[f"thesis mesh, mass-scaled to {target:g} s"] = thesis.replace(**{"dynamic.mass_scaling_dt": target})
    return out


CONFIGS = _configs()


def test_every_study_of_the_file_is_listed():
    # 2 time-step runs, 2 per mesh variant, the thesis mesh and its mass-scaled variants
    assert len(CONFIGS) == 2 + 2 * len(slow.MESH_VARIANTS) + 1 + len(_mass_scaling_targets())
    assert len(_mass_scaling_targets()) == 2


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_the_slow_studies_configurations_pass_the_run_checks(name):
    cfg = CONFIGS[name]
    assert cfg.dynamic.solver == "explicit" and cfg.dynamic.sampling == "instant"   # what the documented values used
    check_dynamic(cfg)
