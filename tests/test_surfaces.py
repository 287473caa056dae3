"""Surface profiles: analytic sine, exact rms and self-affine spectrum of the random profile, file round trip."""
import numpy as np
import pytest

from ridgedyn.config import ConfigError, SurfaceConfig
from ridgedyn.physics.random_surface import fourier_height, random_selfaffine, selfaffine_modes
from ridgedyn.physics.surfaces import Surface, flat, from_file, make_surface, sine, steepest_slope


def test_flat_is_zero():
    assert np.all(flat().height_np(np.linspace(-1, 1, 7)) == 0)


def test_sine_matches_analytic_and_is_periodic():
    A, lam = 2e-6, 0.3e-3
    s = sine(A, lam)
    x = np.random.default_rng(1).uniform(-5e-3, 5e-3, 500)
    err = np.abs(s.height_np(x) - A * np.sin(2 * np.pi * x / lam)).max()
    assert err <= A * (2 * np.pi / 1024) ** 3 / 60
    np.testing.assert_allclose(s.height_np(x + 7 * lam), s.height_np(x), atol=1e-12 * A)


def test_the_interpolated_sine_converges_at_third_order_in_height_and_second_in_slope():
    """Catmull-Rom interpolation (measured: height error (2 pi / N)^3 / 62, slope error (2 pi / N)^2 / 6; a
    piecewise-linear table gives orders 2 and 1)."""
    x = np.linspace(0.0, 1.0, 100001)
    Ns = np.array([16, 32, 64, 128, 256])
    eh, es = [], []
    for N in Ns:
        s = sine(1.0, 1.0, int(N))
        eh.append(np.abs(s.height_np(x) - np.sin(2 * np.pi * x)).max())
        es.append(np.abs(s.slope_np(x) - 2 * np.pi * np.cos(2 * np.pi * x)).max() / (2 * np.pi))
    h = 2 * np.pi / Ns
    assert np.polyfit(np.log(h), np.log(eh), 1)[0] == pytest.approx(3.0, abs=0.05)
    assert np.polyfit(np.log(h), np.log(es), 1)[0] == pytest.approx(2.0, abs=0.05)
    assert np.all(np.asarray(eh) <= h ** 3 / 60) and np.all(np.asarray(es) <= h ** 2 / 6)


@pytest.mark.parametrize("periodic", [True, False])
def test_the_profile_passes_through_its_samples_with_a_continuous_slope(periodic):
    """A corner at a sample stalls the modal contact solve (docs/theory/modal.md): the slope on either side of
    every inner sample is the same, and the height there is the sample's."""
    z = np.random.default_rng(5).normal(size=64) * 1e-6
    s = Surface(0.0, 1e-5, z, periodic=periodic)
    xs = np.arange(1, 63) * 1e-5
    np.testing.assert_allclose(s.height_np(xs), z[1:63], rtol=0, atol=1e-20)
    eps = 1e-9 * 1e-5
    left, right = s.slope_np(xs - eps), s.slope_np(xs + eps)
    scale = np.abs(np.diff(z)).max() / 1e-5
    assert np.abs(right - left).max() <= 1e-6 * scale
    # the piecewise-linear table's slope jumps by this much at the same samples
    assert np.abs(np.diff(np.diff(z))).max() / 1e-5 > 0.5 * scale


def test_the_steepest_slope_is_that_of_the_interpolant():
    z = np.random.default_rng(6).normal(size=200) * 1e-6
    s = Surface(0.0, 1e-5, z)
    x = np.linspace(0.0, 200 * 1e-5, 400001)
    dense = np.abs(s.slope_np(x))
    slope, where = steepest_slope(s)
    assert dense.max() <= slope * (1 + 1e-12)
    assert slope == pytest.approx(dense.max(), rel=1e-6)
    assert abs(s.slope_np([where])[0]) == pytest.approx(slope, rel=1e-9)


def test_random_rms_mean_seed_and_band():
    kw = dict(rms=0.5e-6, hurst=0.8, lambda_min=50e-6, lambda_max=2e-3, length=0.02)
    a, b, c = random_selfaffine(seed=3, **kw), random_selfaffine(seed=3, **kw), random_selfaffine(seed=4, **kw)
    z = np.asarray(a.z)
    assert np.array_equal(z, np.asarray(b.z))                       # reproducible
    assert not np.allclose(z, np.asarray(c.z))                      # the seed matters
    assert abs(np.sqrt(np.mean(z**2)) - kw["rms"]) < 1e-12 * kw["rms"]
    assert abs(z.mean()) < 1e-12 * kw["rms"]
    n = z.size
    q = 2 * np.pi * np.fft.rfftfreq(n, d=float(a.dx))
    P = np.abs(np.fft.rfft(z)) ** 2
    band = (q >= 2 * np.pi / kw["lambda_max"] * (1 - 1e-9)) & (q <= 2 * np.pi / kw["lambda_min"] * (1 + 1e-9))
    assert P[~band][1:].max() < 1e-20 * P[band].max()               # nothing outside the cut-offs
    slope = np.polyfit(np.log(q[band]), np.log(P[band]), 1)[0]     # |Z(q)|^2 ~ q^-(1+2H)
    assert slope == pytest.approx(-(1 + 2 * kw["hurst"]), abs=1e-9)
    # periodic with the profile length
    x = np.linspace(0, 1e-3, 11)
    np.testing.assert_allclose(a.height_np(x + kw["length"]), a.height_np(x), atol=1e-15)


#: the fingertip preset's texture
FINE = dict(rms=0.5e-6, hurst=0.8, lambda_min=0.1e-3, lambda_max=0.4e-3, length=0.02, seed=0)


def test_the_random_table_holds_its_fourier_series_at_every_resolution():
    """Every table point is the series' height, so tables of any resolution are one profile; its modes carry the
    rms exactly."""
    modes = selfaffine_modes(**FINE)
    assert np.sqrt(np.sum(modes[1] ** 2) / 2) == pytest.approx(FINE["rms"], rel=1e-12)
    coarse, fine = random_selfaffine(**FINE, points_per_lambda_min=8), random_selfaffine(**FINE, points_per_lambda_min=64)
    for s in (coarse, fine):
        x = np.arange(s.z.shape[0]) * float(s.dx)
        np.testing.assert_allclose(np.asarray(s.z), fourier_height(modes, x)[0], rtol=0, atol=1e-12 * FINE["rms"])
    np.testing.assert_allclose(np.asarray(fine.z)[::8], np.asarray(coarse.z), rtol=0, atol=1e-12 * FINE["rms"])


def test_the_random_table_converges_to_its_series_at_third_order_in_height_and_second_in_slope():
    """Measured on this texture: rms errors, relative to the profile's rms height and slope, of 6.7e-4 / 1.3e-2 at
    8 points per lambda_min (the table before surface.points_per_lambda_min) and 8.8e-6 / 8.2e-4 at the default 32."""
    modes = selfaffine_modes(**FINE)
    x = np.random.default_rng(1).uniform(0.0, FINE["length"], 20000)
    z, dz = fourier_height(modes, x)
    ppl = np.array([8, 16, 32, 64, 128])
    eh, es = [], []
    for p in ppl:
        s = random_selfaffine(**FINE, points_per_lambda_min=int(p))
        eh.append(np.std(s.height_np(x) - z) / np.std(z))
        es.append(np.std(s.slope_np(x) - dz) / np.std(dz))
    assert -np.polyfit(np.log(ppl), np.log(eh), 1)[0] == pytest.approx(3.0, abs=0.2)
    assert -np.polyfit(np.log(ppl), np.log(es), 1)[0] == pytest.approx(2.0, abs=0.05)
    assert es[2] < 1e-3 and eh[2] < 1e-5
    assert es[0] > 1e-2                                              # what the 8-point table was off by


def test_random_rejects_bad_cutoffs():
    with pytest.raises(ConfigError, match="surface.lambda_min"):
        random_selfaffine(1e-6, 0.8, 2e-3, 1e-3, 0.02)
    with pytest.raises(ConfigError, match="surface.lambda_max"):
        random_selfaffine(1e-6, 0.8, 1e-4, 0.05, 0.02)
    with pytest.raises(ConfigError, match=r"surface.lambda_min must be in \(0, "):
        random_selfaffine(1e-6, 0.8, -1e-4, 1e-3, 0.02)
    for n in (2, 2000, 32.5):      # the schema's declared range and type, not a copy of it
        with pytest.raises(ConfigError, match=r"surface.points_per_lambda_min must be an integer in \[4, 1024\]"
                           if n == 32.5 else r"surface.points_per_lambda_min must be in \[4, 1024\], got"):
            random_selfaffine(1e-6, 0.8, 1e-4, 1e-3, 0.02, points_per_lambda_min=n)
    assert random_selfaffine(1e-6, 0.8, 1e-4, 1e-3, 0.02, points_per_lambda_min=4.0).z.shape == (1024,)


def test_file_round_trip(tmp_path):
    x = np.linspace(0, 2e-3, 201)
    z = 1e-6 * np.cos(2 * np.pi * x / 1e-3)
    p = tmp_path / "prof.csv"
    np.savetxt(p, np.column_stack([x, z]), delimiter=",", header="x,z")
    s = from_file(p)
    np.testing.assert_allclose(s.height_np(x[1:-1]), z[1:-1], rtol=0, atol=1e-18)   # through every sample
    xq = np.linspace(0, 2e-3, 57)
    # between them, the cosine to the interpolation's order: 100 samples a wavelength, (2 pi / 100)^3 / 60
    np.testing.assert_allclose(s.height_np(xq[1:-1]), 1e-6 * np.cos(2 * np.pi * xq[1:-1] / 1e-3), rtol=0,
                               atol=1e-6 * (2 * np.pi / 100) ** 3 / 60)
    assert s.height_np([-1.0])[0] == pytest.approx(z[0]) and s.height_np([1.0])[0] == pytest.approx(z[-1])
    cfg = SurfaceConfig(kind="file", file=str(p))
    np.testing.assert_allclose(make_surface(cfg).height_np(xq), s.height_np(xq))


def test_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="surface.file"):
        make_surface(SurfaceConfig(kind="file"))
    with pytest.raises(ConfigError, match="surface.file"):
        from_file(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("1.0\n")
    with pytest.raises(ConfigError, match="surface.file"):
        from_file(bad)


def test_a_profile_of_three_columns_is_refused(tmp_path):
    """x, y, z (or x, z, intensity) read as its first two columns would have been a different profile."""
    p = tmp_path / "xyz.csv"
    p.write_text("x,y,z\n" + "\n".join(f"{i * 1e-5!r},{0.0!r},{1e-6 * (i % 3)!r}" for i in range(50)) + "\n")
    with pytest.raises(ConfigError, match=r"has rows of 3 columns; a profile has two, x and z \(m\)"):
        from_file(p)


def test_a_clamped_tables_end_tangents_are_its_end_segments_slopes():
    """A measured profile's table continues its end segments (a half-size end tangent overshot a sine's slope
    by 16 % at its end), and holds its end heights beyond its ends."""
    z = np.random.default_rng(7).normal(size=40) * 1e-6
    dx = 1e-5
    s = Surface(0.0, dx, z, periodic=False)
    eps = 1e-9 * dx
    assert s.slope_np([eps])[0] == pytest.approx((z[1] - z[0]) / dx, rel=1e-6)
    assert s.slope_np([39 * dx - eps])[0] == pytest.approx((z[39] - z[38]) / dx, rel=1e-6)
    assert s.height_np([-1e-3])[0] == z[0] and s.height_np([1.0])[0] == z[-1]
    x = np.linspace(0, 0.03, 3001)
    steep = steepest_slope(Surface(0.0, x[1], 2e-3 * np.sin(2 * np.pi * x / 5e-4), periodic=False))[0]
    assert steep == pytest.approx(2 * np.pi * 2e-3 / 5e-4, rel=(2 * np.pi / 50) ** 2 / 6)
