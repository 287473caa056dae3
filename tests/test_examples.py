"""Regression detectors of the shipped examples (examples/*.toml): pinned outputs, not verification.

What they detect: any change of the numbers the shipped examples produce, i.e. a change of the physics,
the discretisation or the numerics anywhere on the path from a TOML file to a summary. They do not say
the numbers are right (the verification tests and tests/test_verification.py do that); a failure means
"something changed": find out why before re-pinning (``python tests/test_examples.py`` prints fresh values).

Quasi-static examples run in full; dynamic examples run their first 10 ms (the same configuration
with ``dynamic.duration = 0.01``, on the ``dynamic`` preset the ``ridgedyn dynamic`` command uses) on
the explicit solver, the reference: the modal solver (the default) stops its contact iteration at a
tolerance, so its summaries are reproducible to that tolerance, not to rounding (its agreement with
the explicit solver is verified in tests/test_modal*.py).
Pinned on x86-64, float64 (2026-12-13; dynamic ones re-pinned when the ``dynamic`` preset became
flat-topped ridges in surface contact, and when the signals became interval means, ``dynamic.sampling =
"mean"``: the mean normal force is now the time mean of the force over the steady window, within 0.04 % of the
mean of a record taken at every step, where the mean of the 20 kHz instants was 1.2 % off on
``dynamic_force.toml``), and when the surface's table became a C1 interpolant (cubic Hermite, 2026-12-25: the
random-surface examples' mean normal force moved by +0.043 % and +0.066 % (slip events -9 and +16), the
force-controlled grating's by -0.006 % (one more slip event, of 462), the other gratings' by 6e-7 and 9e-7,
the linear table's own error), and when a random surface's table went from 8 to 32 points per shortest
wavelength (``surface.points_per_lambda_min``, 2026-12-25: the two random-surface examples' mean normal force moved
by +4.0e-5 and +1.5e-5, slip events -3 and +1).

Tolerance (:data:`REL`). How far rounding alone moves these numbers was measured by rerunning every
example with one-ulp changes of its inputs (Young's modulus up and down, the kinetic friction
coefficient up for the dynamic examples, down for the quasi-static ones) and, for the dynamic ones, with XLA's fast-math reassociation switched on
(``XLA_FLAGS=--xla_cpu_enable_fast_math=true``), which reorders the floating-point sums as another
XLA or BLAS version may: the largest relative change of a float was 3.2e-11 (dynamic mean normal
force; quasi-static: 2.8e-13, a slip wavelength), and no count (slip events, stick fraction)
changed. ``REL = 1e-6`` is 3e4 times that spread, and 1e3 times below what a 0.1 % change of a
material or friction parameter does to the forces (in displacement control the normal force is
proportional to the Young's modulus). Counts are compared exactly (slip events) or through a ratio
that moves by at least 1/N ~ 1e-4 when one count changes (stick fraction): none moved.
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
    "dynamic_force.toml": dict(mean_normal_force=0.46726905329157664, stick_fraction=0.5953488372093023, slip_events=462),
    "dynamic_grating.toml": dict(mean_normal_force=1.155168324893648, stick_fraction=0.012688614540466393, slip_events=483),
    "dynamic_random.toml": dict(mean_normal_force=1.0507182352264908, stick_fraction=0.11750599520383694, slip_events=1188),
    "dynamic_reversal.toml": dict(mean_normal_force=1.045578240044797, stick_fraction=0.0015057721264848587, slip_events=167),
    "dynamic_smooth.toml": dict(mean_normal_force=1.3298860210411014, stick_fraction=0.0, slip_events=1021),
    "dynamic_vshape.toml": dict(mean_normal_force=1.3609401564916321, stick_fraction=0.18562681276184337, slip_events=594),
}


def _quasistatic(name):
    import quasistatic

    s = quasistatic.summary(quasistatic.run(load_config(EXAMPLES / name)))
    return {k: s[k] for k in QUASISTATIC[name]}


def _dynamic(name):
    from ridgedyn.solvers.run import run_dynamic, summarize

    cfg = load_config(EXAMPLES / name, overrides={"dynamic.duration": 0.01, "dynamic.solver": "explicit"}, preset="dynamic")
    s = summarize(run_dynamic(cfg, progress=False))
    return {k: s[k] for k in DYNAMIC[name]}


#: Relative tolerance of the pinned floats (see the module docstring for the measured spread it covers).
REL = 1e-6


def _check(got, want):
    for k, v in want.items():
        if v is None or isinstance(v, int):
            assert got[k] == v, k
        else:
            assert got[k] == pytest.approx(v, rel=REL, abs=1e-15), k


def test_regression_pins_cover_every_example():
    shipped = {p.name for p in EXAMPLES.glob("*.toml")}
    assert shipped == set(QUASISTATIC) | set(DYNAMIC)


@pytest.mark.parametrize("name", sorted(QUASISTATIC))
def test_regression_quasistatic_example(name):
    """The summary of a shipped quasi-static example equals its pinned values (a regression detector)."""
    _check(_quasistatic(name), QUASISTATIC[name])


@pytest.mark.parametrize("name", sorted(DYNAMIC))
def test_regression_dynamic_example(name):
    """The first 10 ms of a shipped dynamic example give their pinned summary (a regression detector)."""
    _check(_dynamic(name), DYNAMIC[name])


if __name__ == "__main__":  # print fresh values to re-pin
    for n in sorted(QUASISTATIC):
        print(n, _quasistatic(n))
    for n in sorted(DYNAMIC):
        print(n, _dynamic(n))
