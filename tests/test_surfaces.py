"""Surface profiles: analytic sine, exact rms and self-affine spectrum of the random profile, file round trip."""
import numpy as np
import pytest

from ridgedyn.config import ConfigError, SurfaceConfig
from ridgedyn.physics.surfaces import flat, from_file, make_surface, random_selfaffine, sine


def test_flat_is_zero():
    assert np.all(flat().height_np(np.linspace(-1, 1, 7)) == 0)


def test_sine_matches_analytic_and_is_periodic():
    A, lam = 2e-6, 0.3e-3
    s = sine(A, lam)
    x = np.random.default_rng(1).uniform(-5e-3, 5e-3, 500)
    err = np.abs(s.height_np(x) - A * np.sin(2 * np.pi * x / lam)).max()
    assert err <= A * (np.pi / 1024) ** 2 / 2 * 1.01
    np.testing.assert_allclose(s.height_np(x + 7 * lam), s.height_np(x), atol=1e-12 * A)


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


def test_random_rejects_bad_cutoffs():
    with pytest.raises(ConfigError, match="surface.lambda_min"):
        random_selfaffine(1e-6, 0.8, 2e-3, 1e-3, 0.02)
    with pytest.raises(ConfigError, match="surface.lambda_max"):
        random_selfaffine(1e-6, 0.8, 1e-4, 0.05, 0.02)


def test_file_round_trip(tmp_path):
    x = np.linspace(0, 2e-3, 201)
    z = 1e-6 * np.cos(2 * np.pi * x / 1e-3)
    p = tmp_path / "prof.csv"
    np.savetxt(p, np.column_stack([x, z]), delimiter=",", header="x,z")
    s = from_file(p)
    xq = np.linspace(0, 2e-3, 57)
    np.testing.assert_allclose(s.height_np(xq), np.interp(xq, x, z), atol=1e-15)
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
