"""Thesis-run invariants of the cascade on the default (thesis) mesh."""
import numpy as np
import pytest

from ridgedyn.config import Config
from ridgedyn.fem.model import build_model
import quasistatic as qs
from quasistatic.metrics import cascades, slip_events


@pytest.fixture(scope="module")
def thesis():
    cfg = Config()
    model = build_model(cfg)
    return cfg, model, qs.tip_system(cfg, model)


def _sim(thesis, **over):
    cfg, model, sysm = thesis
    c = cfg.replace(**over)
    return c, qs.simulate(c, model, sysm)


def _summary(thesis, **over):
    cfg, model, sysm = thesis
    c = cfg.replace(**over)
    return qs.summary(qs.to_dataset(qs.simulate(c, model, sysm), c))


def test_tips_1_and_n_symmetric_after_compression(thesis):
    _, h = _sim(thesis, **{"quasistatic.iterations": 2})
    fy, fx = h.fy[0], h.fx[0]
    assert np.allclose(fy, fy[::-1], rtol=1e-10, atol=0)
    assert np.allclose(fx, -fx[::-1], rtol=1e-9, atol=1e-12 * np.abs(fy).max())
    # the Poisson push of the compression loads the outer tips sideways (the thesis's transition)
    assert abs(h.ratio[0, 0]) > abs(h.ratio[0, 9])


@pytest.mark.parametrize("curvature", ["flat", "thesis"])
def test_summed_normal_force_linear_in_indentation(thesis, curvature):
    sums = []
    for d in (1e-6, 2e-6, 4e-6):
        _, h = _sim(thesis, **{"quasistatic.iterations": 2, "loading.indentation": d, "loading.curvature": curvature})
        sums.append(h.fy[0].sum())
    assert sums[0] < 0
    assert np.isclose(sums[1] / sums[0], 2.0, rtol=1e-9) and np.isclose(sums[2] / sums[0], 4.0, rtol=1e-9)


def test_lambda_grows_with_mu_and_with_indentation(thesis):
    lam_mu = [_summary(thesis, **{"quasistatic.method": "event", "friction.mu_static": mu, "friction.mu_kinetic": min(mu, 0.2)})["slip_wavelength"]
              for mu in (0.1, 0.2, 0.3)]
    lam_d = [_summary(thesis, **{"quasistatic.method": "event", "loading.indentation": d})["slip_wavelength"]
             for d in (1e-6, 3e-6)]
    assert lam_mu[0] < lam_mu[1] < lam_mu[2]
    assert lam_d[0] < lam_mu[1] < lam_d[1]


def test_stepping_converges_to_event_driven(thesis):
    _, he = _sim(thesis, **{"quasistatic.method": "event", "quasistatic.iterations": 10})  # 4 um of travel
    ee = slip_events(he.slipped, he.travel)
    first = 10
    errs = []
    for step in (0.1e-6, 0.02e-6, 0.004e-6):
        _, hs = _sim(thesis, **{"quasistatic.step": step, "quasistatic.iterations": int(2.0e-6 / step) + 300})
        es = slip_events(hs.slipped, hs.travel)
        assert es.ridge.size >= first
        # the same ridges slip in the same order; stepping finds the first slip within one step after the
        # exact one, and the later ones (whose re-stick states inherit that overshoot) within O(step)
        assert np.array_equal(es.ridge[:first], ee.ridge[:first])
        lag = es.travel[:first] - ee.travel[:first]
        assert -1e-12 <= lag[0] <= step * (1 + 1e-6)
        assert np.abs(lag).max() <= 2 * step
        errs.append(np.abs(lag).max())
    assert errs[0] > errs[1] > errs[2]


def test_event_driven_slips_exactly_at_the_friction_limit(thesis):
    cfg, h = _sim(thesis, **{"quasistatic.method": "event", "quasistatic.iterations": 10})
    mu = cfg.friction.mu_static
    ev = slip_events(h.slipped, h.travel)
    for row, k in zip(ev.row[:20], ev.ridge[:20]):
        if h.advanced[row - 1]:  # the tip that triggered the cascade, in the state where the surface stopped
            assert np.isclose(abs(h.ratio[row - 1, k]), mu, rtol=1e-9)
    # between events no stuck tip exceeds the limit
    stuck_rows = h.advanced
    assert np.abs(h.ratio[stuck_rows]).max() <= mu * (1 + 1e-9)


def test_reversal_keeps_lambda_and_flips_the_drag(thesis):
    cfg, h = _sim(thesis, **{"quasistatic.reverse_at_iteration": 100, "quasistatic.iterations": 260})
    rev = h.travel[99]
    assert np.all(np.diff(h.surface[:100]) >= 0) and np.all(np.diff(h.surface[100:]) <= 0)
    ev = slip_events(h.slipped, h.travel)
    out = {}
    for name, sel, t0 in (("before", ev.travel <= rev, 0.0), ("after", ev.travel > rev, rev)):
        e = qs.metrics.SlipEvents(ev.ridge[sel], ev.row[sel], ev.travel[sel] - t0, ev.surface[sel])
        total = rev if name == "before" else h.travel[-1] - rev
        out[name] = qs.slip_wavelength(e, h.u.shape[1], total, cfg.quasistatic.step)
    assert np.isclose(out["before"].value, out["after"].value, atol=1.01 * cfg.quasistatic.step)
    assert h.ratio[60:100].mean() > 0 > h.ratio[200:].mean()


def test_coulomb_slipped_tips_carry_kinetic_friction(thesis):
    cfg, h = _sim(thesis, **{"friction.law": "coulomb", "friction.mu_kinetic": 0.1})
    sl = h.slipped
    assert sl.any()
    assert np.allclose(np.abs(h.ratio[sl]), 0.1, rtol=1e-9)
    # the kinetic force opposes the slip: slipped tips lag behind where they were held
    assert np.all(np.sign(h.fx[sl]) * (h.u[sl] - h.disp_u[sl]) <= 1e-15)
    # mu_k = 0 Coulomb is the thesis law
    _, h0 = _sim(thesis, **{"friction.law": "coulomb", "friction.mu_kinetic": 0.0})
    _, ht = _sim(thesis)
    assert np.array_equal(h0.slipped, ht.slipped) and np.allclose(h0.fx, ht.fx, rtol=0, atol=1e-15)


def test_coulomb_event_driven_matches_stepping_order(thesis):
    over = {"friction.law": "coulomb", "friction.mu_kinetic": 0.1}
    _, he = _sim(thesis, **over, **{"quasistatic.method": "event", "quasistatic.iterations": 5})
    _, hs = _sim(thesis, **over, **{"quasistatic.step": 0.004e-6, "quasistatic.iterations": 300})
    ee, es = slip_events(he.slipped, he.travel), slip_events(hs.slipped, hs.travel)
    n = 6
    assert np.array_equal(ee.ridge[:n], es.ridge[:n])
    assert np.all(np.abs(ee.travel[:n] - es.travel[:n]) <= 2 * 0.004e-6)


def test_geometric_curvature_unloads_tips_out_of_contact(thesis):
    _, h = _sim(thesis, **{"loading.curvature": "geometric", "quasistatic.iterations": 30})
    out = ~h.in_contact
    assert out.any() and h.in_contact.any()
    tol = 1e-14 * np.abs(h.fy).max()
    assert np.abs(h.fx[:, out]).max() < tol and np.abs(h.fy[:, out]).max() < tol
    # tips out of contact stay below the circle (their gap is the circle's drop minus the indentation)
    cfg, model, _ = thesis
    R, d = cfg.loading.curvature_radius, cfg.loading.indentation
    dx = model.tip_x - model.geometry.width / 2
    drop = R - np.sqrt(R ** 2 - dx ** 2)
    gap = drop - drop.min() - d
    assert np.all(gap[out] > 0)
    assert np.all(h.v[:, out] < gap[out])


def test_regression_pin_default_run(thesis):
    s = _summary(thesis)
    assert s["iterations"] == 200
    assert s["slip_wavelength"] == pytest.approx(2.0e-6, rel=1e-9)
    assert s["slip_pattern_period"] == pytest.approx(2.0e-6, rel=1e-9)
    assert s["cascade_wavelength"] is None
    assert s["transition_distance"] == pytest.approx(5.6e-6, rel=1e-9)
    assert s["sum_normal_force_initial"] == pytest.approx(0.59445, abs=2e-4)  # compression positive
    se = _summary(thesis, **{"quasistatic.method": "event"})
    assert se["slip_wavelength"] == pytest.approx(1.509e-6, rel=2e-3)
    assert se["cascade_wavelength"] == pytest.approx(3.0176e-6, rel=1e-3)
    assert se["slip_pattern_period"] == pytest.approx(se["cascade_wavelength"], rel=1e-6)


def test_cascades_of_the_default_run_split_into_two_groups(thesis):
    _, h = _sim(thesis)
    pos, sets = cascades(h.slipped, h.advanced, h.travel)
    late = sets[pos > 10e-6]
    assert {tuple(np.nonzero(s)[0]) for s in late} == {tuple(range(8)), tuple(range(8, 20))}
