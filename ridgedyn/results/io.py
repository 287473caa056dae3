"""Result files: netCDF datasets and figures, written atomically with provenance."""
from __future__ import annotations

from pathlib import Path

from ridgedyn.files import atomic_write, provenance

def write_netcdf(ds, path: str | Path, config=None, **extra) -> Path:
    """Atomically write an ``xarray.Dataset`` to netCDF4 (h5netcdf engine) with provenance attributes."""
    ds = ds.copy()
    ds.attrs.update(provenance(config, **extra))
    return atomic_write(path, lambda p: ds.to_netcdf(p, engine="h5netcdf"))


def read_netcdf(path: str | Path):
    """Open a netCDF file fully into memory (the file is closed on return)."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def save_figure(fig, path: str | Path, dpi: int = 130) -> Path:
    """Atomically save a matplotlib figure (PNG by extension) and close it."""
    import matplotlib.pyplot as plt

    fmt = Path(path).suffix.lstrip(".") or "png"
    try:
        return atomic_write(path, lambda p: fig.savefig(p, dpi=dpi, format=fmt, bbox_inches="tight"))
    finally:
        plt.close(fig)
