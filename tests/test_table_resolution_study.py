"""The measurement behind the random texture's table resolution (benchmarks/study_table_resolution.py,
docs/theory/surfaces.md), at CI size: on the main job's section the fluid pressure hardly depends on how finely the
texture is tabulated (the table's own convergence to the texture's Fourier series is tests/test_surfaces.py's)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import study_table_resolution as study  # noqa: E402

#: 30 ms of the main job's section: its ramps (7 ms), 8 ms of settling, 15 ms analysed
SHORT = dict(duration=0.03, overrides={"spectrum.start_time": 0.015})


def test_the_sections_pressure_does_not_depend_on_the_tables_resolution():
    """Measured: 8 against 32 points per lambda_min move the pressure's 60-500 Hz power by -0.064 % and the mean
    friction force by -3.4e-7 (over the whole 107 ms: -0.075 % and -3.4e-7); the bounds are 3x those."""
    coarse, fine = (study.run_case("main", p, **SHORT) for p in (8, 32))
    assert coarse["pressure"] == pytest.approx(fine["pressure"], rel=2e-3)
    assert coarse["mean_friction_force"] == pytest.approx(fine["mean_friction_force"], rel=1e-6)
    assert coarse["pressure peak"] == fine["pressure peak"]
