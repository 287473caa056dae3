"""Boundary DOF pairs come from scikit-fem's DOF selection; they equal the coordinate-rounding pairing they replace."""
import numpy as np
import pytest

from ridgedyn.config import load_config
from ridgedyn.fem.model import boundary_dof_pairs, build_model
from ridgedyn.physics.sensors import base_y_dofs


def _pairs_by_rounded_location(fe, dofs):
    """The former pairing: group DOFs sharing a location rounded to 1e-12 m, sort by (x, y)."""
    groups = {}
    for d, (x, y) in zip(dofs, fe.basis.doflocs[:, dofs].T):
        groups.setdefault((round(x * 1e12), round(y * 1e12)), []).append(int(d))
    return np.array([sorted(groups[k]) for k in sorted(groups)], dtype=np.int64)


@pytest.mark.parametrize("preset", [None, "thesis", "dynamic", "converged"])
def test_top_and_base_pairs_equal_the_rounding_pairing(preset):
    m = build_model(load_config(preset=preset))
    fe = m.fe
    for boundary in ("top", "base"):
        exact = boundary_dof_pairs(fe, boundary)
        old = _pairs_by_rounded_location(fe, fe.dofs_on(boundary))
        assert exact.shape == old.shape and np.array_equal(exact, old)
    assert np.array_equal(m.top, _pairs_by_rounded_location(fe, fe.dofs_on("top")))
    assert np.array_equal(base_y_dofs(m), _pairs_by_rounded_location(fe, m.base)[:, 1])


def test_pairs_are_the_two_components_of_one_node():
    fe = build_model().fe
    p = boundary_dof_pairs(fe, "top")
    loc = fe.basis.doflocs
    assert np.array_equal(loc[:, p[:, 0]], loc[:, p[:, 1]])      # same node
    assert np.all(np.diff(loc[0, p[:, 0]]) > 0)                   # strictly left to right on the top
    assert np.unique(p).size == p.size == fe.dofs_on("top").size  # every top DOF exactly once
