"""The dynamic run's figures keep a readable size however many contact nodes a run has."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from ridgedyn.apps.plots.dynamic import RASTER_HEIGHT, plot_contact_raster  # noqa: E402


def _states(n_nodes: int, n_t: int = 40) -> xr.Dataset:
    rng = np.random.default_rng(0)
    st = rng.integers(0, 3, size=(n_t, n_nodes)).astype(np.int32)
    return xr.Dataset({"contact_state": (("time", "contact"), st)}, coords={"time": np.arange(n_t) * 5e-5})


@pytest.mark.parametrize("n_nodes", [20, 201, 1722])
def test_contact_raster_height_is_bounded(n_nodes):
    fig = plot_contact_raster(_states(n_nodes))
    try:
        height = fig.get_size_inches()[1]
        assert height == pytest.approx(min(0.18 * n_nodes, RASTER_HEIGHT) + 1.8)
        image = fig.axes[0].images[0].get_array()
        assert image.shape[0] == n_nodes            # every node is drawn, in order
    finally:
        plt.close(fig)
