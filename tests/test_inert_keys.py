"""Keys the configuration switches off (ridgedyn.config.inert): refused with one line, never ignored, and truly inert.

The refusal is only honest if the keys it names really have no effect under their switch: the runs below change
every such key at once and compare the results bit for bit with the unchanged run (the quasi-static cascade, and the
dynamic solver on two opposite variants of the model).
"""
import dataclasses

import numpy as np
import pytest

from cli_capture import run_cli
from ridgedyn.config import PRESETS, SECTIONS, ConfigError, load_config
from ridgedyn.config.inert import RULES, baseline, check_inert, check_job, inert_changes
from ridgedyn.physics.preflight import preflight
from ridgedyn.solvers.run import run_dynamic

import quasistatic


def _other(value):
    """A valid value different from ``value`` for the keys of :data:`RULES`."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, str):
        return "interpolate" if value == "none" else "profile.csv"
    return 0.5 * value if value else 0.01


def _changed(cfg):
    """Every key that ``cfg``'s switches turn off, set to another valid value (``{dotted: value}``)."""
    out = {}
    for rule in RULES:
        if not rule.active(getattr(getattr(cfg, rule.section), rule.switch)):
            out.update({f"{rule.section}.{k}": _other(getattr(getattr(cfg, rule.section), k)) for k in rule.keys})
    return out


def _run(argv):
    """``(exit status, stderr)`` of the command line on ``argv``."""
    rc, _, err = run_cli(argv)
    return rc, err


def test_every_rule_names_real_keys_and_a_real_switch():
    for rule in RULES:
        names = {f.name for f in dataclasses.fields(SECTIONS[rule.section])}
        assert rule.switch in names and set(rule.keys) <= names, rule
        assert rule.switch not in rule.keys


@pytest.mark.parametrize("preset", ["thesis", "dynamic", "fingertip"])
def test_each_switched_off_key_is_refused_naming_it_its_value_and_its_switch(preset):
    base = load_config(preset=preset)
    changed = _changed(base)
    assert len(changed) >= 8, changed   # every preset switches most variants off
    for key, value in changed.items():
        cfg = load_config(preset=preset, overrides={key: value})
        rule = next(r for r in RULES if key in r.names())
        with pytest.raises(ConfigError) as exc:
            preflight(cfg, rule.stages)
        msg = str(exc.value)
        sec, _, name = key.partition(".")
        kept = getattr(getattr(base, sec), name)
        assert msg.startswith(f"{key} must be {kept!r} (its value under preset {preset}"), msg
        assert f"{sec}.{rule.switch} = " in msg and msg.endswith(f"got {value!r}") and "\n" not in msg, msg


def test_a_key_of_the_selected_variant_is_accepted():
    # the same changes with each rule's switch turned on are not refused by the rule
    cfg = load_config(preset="dynamic", overrides={"surface.kind": "sine", "surface.wavelength": 0.5e-3,
                                                    "loading.mode": "force", "loading.normal_force": 1.0,
                                                    "scan.profile": "reverse", "scan.reverse_time": 0.03})
    assert not [k for _, k, _, _ in inert_changes(cfg) if k in ("wavelength", "normal_force", "reverse_time")]
    check_inert(cfg)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_a_resolved_configuration_round_trips_through_the_check(preset, tmp_path):
    # `ridgedyn config show` writes every key at its resolved value: loading it back is never refused
    p = tmp_path / "c.toml"
    p.write_text(load_config(preset=preset).to_toml())
    check_inert(load_config(p))
    # nor is a preset's own value of a key its new switch turns off (fingertip's random cut-offs on a sine)
    check_inert(load_config(p, overrides={"surface.kind": "sine"}))


def test_a_key_is_held_only_by_the_stages_that_read_it():
    # the mesh stage (ridgedyn mesh / modes) reads the core but no surface; the quasi-static stage reads the
    # indentation rule's radius, the dynamic one does not
    check_inert(load_config(overrides={"surface.wavelength": 2e-4}), ["mesh"])
    with pytest.raises(ConfigError, match=r"^core\.fluid_thickness must be"):
        check_inert(load_config(overrides={"core.fluid_thickness": 1e-3}), ["mesh"])
    check_inert(load_config(overrides={"loading.curvature_radius": 1e-2}), ["mesh", "dynamic"])
    with pytest.raises(ConfigError, match=r"^loading\.curvature_radius must be"):
        check_inert(load_config(overrides={"loading.curvature_radius": 1e-2}), ["quasistatic"])


def _main_job(ov):
    """The main job's two configurations and their stages, as ``ridgedyn run`` builds them."""
    return [(load_config(overrides=ov), ("mesh", "quasistatic")),
            (load_config(preset="fingertip_section", overrides=ov), ("dynamic", "spectrum"))]


@pytest.mark.parametrize("ov", [{"core.fluid_thickness": 1e-3}, {"loading.normal_force": 0.1},
                                {"surface.lambda_min": 0.2e-3}, {"geometry.tip_radius": 30e-6},
                                {"material.prony_g1": 0.6}])
def test_the_main_job_takes_a_key_that_one_of_its_stages_reads(ov):
    # the --set goes to the thesis stages' defaults too, which switch these keys off
    assert inert_changes(_main_job(ov)[0][0])
    check_job(_main_job(ov))


@pytest.mark.parametrize("ov", [{"geometry.top_width": 1e-4}, {"loading.curvature_radius": 1e-2},
                                {"surface.wavelength": 2e-4}, {"scan.reverse_time": 0.01}])
def test_the_main_job_refuses_a_key_that_none_of_its_stages_reads(ov, tmp_path):
    (key, value), = ov.items()
    with pytest.raises(ConfigError, match=rf"^{key.replace('.', '[.]')} must be"):
        check_job(_main_job(ov))
    rc, err = _run(["run", "--set", f"{key}={value}", "-o", str(tmp_path / "o")])
    assert rc == 2 and err.count("\n") == 1 and f"{key} must be" in err, err
    assert not (tmp_path / "o").exists()


def test_the_configuration_reference_names_each_keys_switch():
    from ridgedyn.config import reference_table

    rows = {r.split("|")[1].strip().strip("`"): r for r in reference_table().splitlines()[2:]}
    for rule in RULES:
        for name in rule.names():
            assert f"read only when {rule.when}" in rows[name], rows[name]
    assert "read only when" not in rows["surface.kind"]


def test_the_baseline_is_the_presets_configuration():
    assert baseline("fingertip").surface.lambda_min == PRESETS["fingertip"]["surface.lambda_min"]
    assert baseline("").surface.lambda_min == load_config().surface.lambda_min


def test_the_command_line_refuses_with_exit_2_and_one_line_before_any_work(tmp_path):
    rc, err = _run(["dynamic", "--set", "loading.normal_force=1.0", "-o", str(tmp_path / "o")])
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err
    assert lines[0] == ("config error: loading.normal_force must be 0.6 (its value under preset dynamic: it has no "
                        "effect with loading.mode = 'displacement', only when loading.mode = 'force'), got 1.0")
    assert not (tmp_path / "o").exists()


def test_a_sweep_over_a_switched_off_key_is_refused_before_its_first_point(tmp_path):
    rc, err = _run(["sweep", "--mode", "dynamic", "--param", "surface.lambda_min=2e-4,3e-4", "-o", str(tmp_path / "s")])
    assert rc == 2 and "surface.lambda_min must be" in err, err


def _data(ds):
    return {k: np.asarray(ds[k].values) for k in ds.data_vars}


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_the_switched_off_keys_change_nothing_in_the_quasistatic_cascade():
    base = load_config(preset="thesis", overrides={"geometry.n_ridges": 5, "quasistatic.iterations": 40})
    changed = _changed(base)
    assert {"geometry.tip_radius", "geometry.top_width", "loading.curvature_radius", "surface.wavelength"} <= changed.keys()
    _same(_data(quasistatic.run(base)), _data(quasistatic.run(base.replace(**changed))))


SHORT = {"geometry.n_ridges": 2, "dynamic.duration": 4e-3, "loading.ramp_time": 1e-3, "scan.ramp_time": 1e-3,
         "scan.velocity": 0.05}
#: two opposite variants of the model, so that every rule's keys are switched off in one of them
VARIANTS = {
    "sine, displacement, rigid, elastic, trapezoid": {"surface.kind": "sine", "surface.amplitude": 2e-6},
    "random, force, fluid, prony, rounded, reversal": {
        "surface.kind": "random", "loading.mode": "force", "core.model": "fluid", "material.model": "prony",
        "dynamic.damping_ratio": 0.0, "geometry.ridge_profile": "rounded", "scan.profile": "reverse",
        "friction.pressure_exponent": 0.7, "loading.curvature": "geometric"},
}


def test_the_two_dynamic_variants_switch_off_every_key_of_the_rules():
    off = set().union(*(_changed(load_config(preset="dynamic", overrides={**SHORT, **v})) for v in VARIANTS.values()))
    assert off == {f"{r.section}.{k}" for r in RULES for k in r.keys}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_the_switched_off_keys_change_nothing_in_a_dynamic_run(variant, modal_cache):
    base = load_config(preset="dynamic", overrides={**SHORT, **VARIANTS[variant]})
    changed = _changed(base)
    a = run_dynamic(base, progress=False)
    b = run_dynamic(base.replace(**changed), progress=False)
    _same(_data(a), _data(b))
    assert float(np.abs(a["normal_force"].values).max()) > 0   # the run touched: the comparison is not of zeros
