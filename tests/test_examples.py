"""Regression pins of the shipped examples (examples/*.toml).

Quasi-static examples run in full; dynamic examples run their first 10 ms (the same
configuration with ``dynamic.duration = 0.01``, on the ``dynamic`` preset the
``ridgedyn dynamic`` command uses). The pinned numbers were produced by this code
(2026-12-13, x86-64, float64; dynamic ones re-pinned when the ``dynamic`` preset
became flat-topped ridges in surface contact); a change here means the physics or numerics changed:
find out why before re-pinning. Re-pin with ``python tests/test_examples.py``.
"""
from pathlib import Path

import pytest

from ridgedyn.config import load_config

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

QUASISTATIC = {
    "quasistatic_thesis.toml": dict(slip_wavelength=2.0000000000000008e-06, transition_distance=5.6e-06,
                                    sum_normal_force_initial=0.5944494386969081, slip_events=368),
    "quasistatic_exact_curved.toml": dict(slip_wavelength=1.1273038200443708e-06, transition_distance=None,
                                          sum_normal_force_initial=0.5285029318993439, slip_events=1537),
    "quasistatic_converged_coulomb.toml": dict(slip_wavelength=3.2521316370109846e-07,
                                               transition_distance=3.340148613640606e-06,
                                               sum_normal_force_initial=0.7970053685023597, slip_events=5339),
}

DYNAMIC = {
    "dynamic_force.toml": dict(mean_normal_force=0.4732256122385762, stick_fraction=0.5972093023255814, slip_events=461),
    "dynamic_grating.toml": dict(mean_normal_force=1.1542159983030096, stick_fraction=0.012688614540466393, slip_events=483),
    "dynamic_random.toml": dict(mean_normal_force=1.0481150321171653, stick_fraction=0.1141834095882236, slip_events=1175),
    "dynamic_reversal.toml": dict(mean_normal_force=1.0455860142937492, stick_fraction=0.0015057721264848587, slip_events=167),
    "dynamic_smooth.toml": dict(mean_normal_force=1.3303878952759358, stick_fraction=0.0, slip_events=1029),
    "dynamic_vshape.toml": dict(mean_normal_force=1.360947241775903, stick_fraction=0.18562681276184337, slip_events=594),
}


def _quasistatic(name):
    import quasistatic

    s = quasistatic.summary(quasistatic.run(load_config(EXAMPLES / name)))
    return {k: s[k] for k in QUASISTATIC[name]}


def _dynamic(name):
    from ridgedyn.solvers.run import run_dynamic, summarize

    cfg = load_config(EXAMPLES / name, overrides={"dynamic.duration": 0.01}, preset="dynamic")
    s = summarize(run_dynamic(cfg, progress=False))
    return {k: s[k] for k in DYNAMIC[name]}


def _check(got, want):
    for k, v in want.items():
        if v is None or isinstance(v, int):
            assert got[k] == v, k
        else:
            assert got[k] == pytest.approx(v, rel=1e-7, abs=1e-15), k


def test_every_example_is_pinned():
    shipped = {p.name for p in EXAMPLES.glob("*.toml")}
    assert shipped == set(QUASISTATIC) | set(DYNAMIC)


@pytest.mark.parametrize("name", sorted(QUASISTATIC))
def test_quasistatic_example(name):
    _check(_quasistatic(name), QUASISTATIC[name])


@pytest.mark.parametrize("name", sorted(DYNAMIC))
def test_dynamic_example(name):
    _check(_dynamic(name), DYNAMIC[name])


if __name__ == "__main__":  # print fresh values to re-pin
    for n in sorted(QUASISTATIC):
        print(n, _quasistatic(n))
    for n in sorted(DYNAMIC):
        print(n, _dynamic(n))
