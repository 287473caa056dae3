"""Solvers: the explicit dynamic solver (:mod:`ridgedyn.solvers.explicit`), the reduced-order modal solver
(:mod:`ridgedyn.solvers.modal`), the chunked run loop with checkpoints and progress
(:mod:`ridgedyn.solvers.run`). The quasi-static thesis cascade is the top-level package :mod:`quasistatic`.
"""
