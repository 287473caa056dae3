"""Scan and load protocols: position is the exact integral of velocity; reversal and to-and-fro shapes."""
import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from ridgedyn.config import ConfigError, load_config
from ridgedyn.physics.scan import ScanProtocol, make_load, make_scan, smooth_ramp


def _cfg(**kw):
    base = {"dynamic.duration": 0.1, "loading.ramp_time": 5e-3, "scan.ramp_time": 2e-3, "scan.velocity": 0.02}
    base.update(kw)
    return load_config(overrides=base)


@pytest.mark.parametrize("profile", ["constant", "reverse", "vshape"])
def test_position_is_integral_of_velocity(profile):
    sp = make_scan(_cfg(**{"scan.profile": profile}))
    t = np.linspace(0, 0.12, 240001)
    v = np.asarray(sp.velocity(t))
    s = np.asarray(sp.position(t))
    np.testing.assert_allclose(s, cumulative_trapezoid(v, t, initial=0.0), atol=1e-12)


def test_constant_profile_values():
    sp = make_scan(_cfg())
    assert float(sp.velocity(4e-3)) == 0.0 and float(sp.position(4e-3)) == 0.0   # rest while loading
    assert float(sp.velocity(6e-3)) == pytest.approx(0.01)                       # mid-ramp
    assert float(sp.velocity(0.05)) == pytest.approx(0.02)
    assert float(sp.position(0.05)) == pytest.approx(0.02 * (0.05 - 5e-3 - 1e-3))


def test_reverse_and_vshape():
    sp = make_scan(_cfg(**{"scan.profile": "reverse", "scan.reverse_time": 0.05}))
    assert float(sp.velocity(0.049)) == pytest.approx(0.02)
    assert float(sp.velocity(0.06)) == pytest.approx(-0.02)
    vs = make_scan(_cfg(**{"scan.profile": "vshape", "scan.reverse_time": 0.02}))
    t0 = 5e-3
    assert float(vs.velocity(t0 + 0.01)) == pytest.approx(0.02)       # peak speed mid half-period
    assert float(vs.velocity(t0 + 0.03)) == pytest.approx(-0.02)      # coming back
    assert float(vs.position(t0 + 0.04)) == pytest.approx(0.0, abs=1e-15)  # back where it started
    assert float(vs.position(t0 + 0.02)) == pytest.approx(0.5 * 0.02 * 0.02)


def test_reverse_before_ramps_refused():
    with pytest.raises(ConfigError, match="scan.reverse_time"):
        make_scan(_cfg(**{"scan.profile": "reverse", "scan.reverse_time": 1e-3}))


def test_knots_validation():
    with pytest.raises(ValueError):
        ScanProtocol.from_knots([1.0, 2.0], [0.0, 1.0])


def test_smooth_ramp_and_load():
    r = np.asarray(smooth_ramp(np.array([-1.0, 0.0, 0.5, 1.0, 2.0]), 1.0))
    np.testing.assert_allclose(r, [0, 0, 0.5, 1, 1], atol=1e-15)
    ld = make_load(_cfg(**{"loading.mode": "force", "loading.normal_force": 0.3}))
    assert ld.force and float(ld.value(1.0)) == pytest.approx(0.3)
    ld = make_load(_cfg(**{"loading.indentation": 3e-6}))
    assert not ld.force and float(ld.value(2.5e-3)) == pytest.approx(1.5e-6)
