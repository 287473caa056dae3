"""Verdicts of ``reproduce thesis`` are pure functions of the numbers: each gives both answers for suitable numbers."""
import numpy as np
import pytest

from ridgedyn.apps.reproduce import verdicts as V
from ridgedyn.apps.reproduce.experiments import last_change, normal_force_numbers, rank_trend


def test_slip_wavelength_a():
    assert V.slip_wavelength_a(None, 2.6e-6).startswith("agrees:")
    assert V.slip_wavelength_a(2.8e-6, 3.02e-6).startswith("agrees:")
    assert V.slip_wavelength_a(None, 3.02e-6).startswith("differs:")


def test_transition_present():
    assert V.transition_present(5.6e-6) == "agrees"
    assert V.transition_present(None) == V.transition_present(0.0) == "differs"


def test_slip_frequency():
    thesis = 0.02 / 2.8e-6
    assert V.slip_frequency(10000, 13255, thesis) == "same order: far above the Pacinian band either way"
    assert V.slip_frequency(10000, 40000, thesis).startswith("differs by up to 5.6x")
    assert V.slip_frequency(300, 900, thesis).endswith("stepping within or below, event above the Pacinian band")
    assert V.slip_frequency(None, 900, thesis).startswith("differs")


def test_round_off_is_printed_as_round_off_so_the_committed_table_does_not_depend_on_the_platform():
    # 0.0 on one machine and 1.2e-16 on another print alike; anything above the threshold keeps its digits
    assert V.relative_error_text(0.0) == V.relative_error_text(1.2e-16) == V.relative_error_text(V.ROUND_OFF)
    assert "round-off" in V.relative_error_text(9.2e-15)
    assert V.relative_error_text(2 * V.ROUND_OFF) == "2.0e-10"
    assert V.relative_error_text(3.456e-3) == "3.5e-03"


def test_proportional_and_overlap():
    assert V.proportional(0.0) == "agrees (linear elasticity, exact)"
    assert V.proportional(3e-3).startswith("differs")
    assert V.tips_overlap(9.2e-15, 3.7e-15) == "agrees (the mesh is mirror-symmetric by construction)"
    assert V.tips_overlap(9.2e-15, 1e-4).startswith("differs")


@pytest.mark.parametrize("s", [1.783, -1.783])
def test_force_scale_compares_magnitudes(s):
    assert V.force_scale(s).startswith("agrees by construction")
    assert V.force_scale(s * 1.5).startswith("differs")


def test_exploration_indentation():
    differs = V.exploration_indentation(0.87e-6, 4.34e-6)
    assert differs == ("differs: the thesis's own Fig. 11 slope (-1.8 N at 6 um, 0.3 N/um) also gives 0.9-4.3 um; "
                       "the text's 1-2.5 um is inconsistent with its figure")
    assert V.exploration_indentation(1.05e-6, 2.4e-6).startswith("agrees; ")


def test_trends():
    assert V.grows(1.0, 0.9) == "agrees"
    assert V.grows(0.6, 0.9) == "partly"
    assert V.grows(0.2, -1.0) == "differs"
    mus = [0.1, 0.2, 0.3]
    assert V.curved_below_flat([1, 2, 9], [2, 3, 1], mus, 2).startswith("agrees for mu < 0.3")
    assert V.curved_below_flat([1, 4, 9], [2, 3, 1], mus, 2).startswith("differs for mu < 0.3")
    assert "touches only 2 ridges" in V.curved_below_flat([1, 4, 9], [2, 3, 1], mus, 2)
    assert V.grows_with_indentation(1.0, [1, 2], [2, 3]) == "agrees on the growth; agrees on curved < flat"
    assert V.grows_with_indentation(0.1, [3, 2], [2, 3]) == "differs on the growth; differs on curved < flat"


def test_flat_above_curved():
    assert V.flat_above_curved(-0.578, -0.514).startswith("agrees on the order; the difference is 12%")
    assert V.flat_above_curved(-0.5, -0.6).startswith("differs on the order")


def test_thickness_ridges_transition_and_period():
    assert V.insensitive(V.relative_range([1.48, 1.51, 1.38, 1.31])) == "agrees"
    assert V.insensitive(V.relative_range([1.0, 2.0, 1.5])) == "differs"
    assert V.same_lambda(0.81) == "differs" and V.same_lambda(0.1) == "agrees"
    t20, t8 = np.array([2.4, 5.6, 3.6, 3.6]), np.array([2.4, 5.2, 2.0, 5.6])
    assert V.transition_trends(t20, t8) == "differs on thickness; agrees on 20 vs 8 ridges"
    assert V.transition_trends(np.array([6.0, 5.0, 4.0, 3.0]), np.array([9.0, 9.0, 1, 1])) == \
        "agrees on thickness; differs on 20 vs 8 ridges"
    assert V.period_insensitive(np.array([2.65, 2.29, 1.68, 1.51, 1.41])).startswith("differs: sensitive")
    assert V.period_insensitive(np.array([2.5, 2.6, 2.7])).startswith("insensitive, agrees on the trend")


def test_reversal():
    step = 0.4e-6
    assert V.reversal_lambda(2.0e-6, 2.0e-6, step) == "agrees"
    assert V.reversal_lambda(2.0e-6, 2.8e-6, step) == "differs"
    assert V.reversal_lambda(2.0e-6, float("nan"), step) == "differs"
    assert V.mirrored(0.08, -0.079, 17.65e-3, 15.05e-3).startswith("agrees on Ft/Fn (sign flips); the summed")
    assert V.mirrored(0.08, -0.079, 1e-3, -1e-3) == "agrees on Ft/Fn (sign flips); agrees on the normal force"
    assert V.mirrored(0.08, 0.079, 1e-3, -1e-3).startswith("differs on Ft/Fn")


def test_mesh_convergence():
    assert V.mesh_convergence(0.15, 0.011, 1.369e-6) == (
        "point tips do not converge (last refinement changes Fn by 15%, log singularity); "
        "rounded tips converge (1.1%) to lambda 1.369 um (event)")
    assert V.mesh_convergence(0.01, 0.2, None) == (
        "point tips converge (1.0%); rounded tips do not converge (last refinement changes Fn by 20%)")
    rows = [{"sum_fn": -0.506}, {"sum_fn": -0.442}]
    assert last_change(rows) == pytest.approx(0.064 / 0.442)


def test_derived_numbers():
    depths = np.arange(4) * 1e-6
    f = np.outer(depths, [1.0, 2.0, 1.0]) * 1e5   # exactly linear and mirror-symmetric
    n = normal_force_numbers(depths, {"flat": f, "thesis": f})
    assert n["linearity_error"] < 1e-12 and n["symmetry_error"] == 0
    assert n["indentation_026N"] == pytest.approx(0.26 / 4e5)
    f2 = f.copy()
    f2[:, 0] *= 1.1
    assert normal_force_numbers(depths, {"flat": f2, "thesis": f})["symmetry_error"] > 0.01
    assert rank_trend([1, 2, 3, 4], [1, 2, 3, 5]) == pytest.approx(1.0)
    assert rank_trend([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert np.isnan(rank_trend([1, 2], [1, 2]))
