"""FE core: the ridged-skin geometry, its conforming P2 mesh with named boundary sets, scikit-fem assembly of
K, M and the HRZ-lumped mass, condensation and eigen-solves, and the skin model that ties them together.

Modules: :mod:`~ridgedyn.fem.geometry`, :mod:`~ridgedyn.fem.mesh`, :mod:`~ridgedyn.fem.assembly`,
:mod:`~ridgedyn.fem.model`.
"""
