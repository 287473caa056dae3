"""Test configuration: float64 in JAX everywhere, a non-interactive matplotlib backend."""
import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("JAX_PLATFORMS", "cpu") if os.environ.get("RIDGEDYN_TEST_GPU") is None else None

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)
