"""Cost of the modal contact solve's dense algebra against the carried inverse's size and precision.

The modal solver's contact Jacobian inverse (``2n x 2n`` for ``n`` candidates) is carried from step to
step and updated by Woodbury blocks of :data:`ridgedyn.solvers.modal.woodbury.MAX_RANK` rows
(``ridgedyn/solvers/modal/contact.py``). On large contact sets these blocks set the step's cost. This
script times, each inside one compiled ``lax.fori_loop`` so that dispatch does not count:

* one Woodbury block, :func:`ridgedyn.solvers.modal.woodbury.fold_rows` (the product ``D J^-1`` of the
  changed rows, the small solve, the rank-``r`` rewrite of the inverse), as the solver calls it;
* the same block with its rank-``r`` correction written as one ``(2n, r) @ (r, 2n)`` matrix product
  (:func:`fold_rows_matmul`), which the solver's summed outer products replace (XLA's CPU matrix
  product is slow for so thin an inner dimension);
* one Newton step ``J^-1 R``;

for several inverse sizes in double and single precision (``dynamic.modal_inverse``). Sizes: 1720
(the ``fingertip`` preset's 860 candidates), 1640 (the summit-refined mesh's 820), 1200, 600 (about
the touching nodes' normal rows plus the sticking nodes' tangential rows there, the size of a contact
system over the touching nodes only), and 300.

Run: python benchmarks/bench_contact_inverse.py [--sizes 1720 600] [--reps 40] [--write-docs]
"""
from __future__ import annotations

import argparse
import timeit

import jax
import jax.numpy as jnp
import numpy as np

import ridgedyn
from ridgedyn.solvers.modal import contact, dense, woodbury

ridgedyn.enable_x64()


def _best(f, rounds: int = 3) -> float:
    """Best wall seconds of ``rounds`` calls of ``f``, each waited for (JAX dispatches asynchronously)."""
    return min(timeit.repeat(lambda: jax.block_until_ready(f()), number=1, repeat=rounds))


def fold_rows_matmul(Ji, D, idx):
    """:func:`ridgedyn.solvers.modal.woodbury.fold_rows` with its correction as one matrix product (the reference)."""
    D = D.astype(Ji.dtype)
    V = D @ Ji
    X = dense.gauss_jordan_solve(jnp.eye(idx.shape[0], dtype=Ji.dtype) + V[:, idx], V)
    return Ji - Ji[:, idx] @ X


def time_block_and_step(m: int, dtype, reps: int) -> tuple[float, float, float]:
    """Seconds for one Woodbury block (the solver's, and as one matrix product) and for one ``J^-1 R`` with an
    ``(m, m)`` inverse of ``dtype``."""
    rng = np.random.default_rng(0)
    r = woodbury.MAX_RANK
    Ji = jnp.asarray(np.eye(m) + 1e-3 * rng.standard_normal((m, m)), dtype)
    R = jnp.asarray(rng.standard_normal(m))

    def block(fold):
        def one(k, Ji):
            idx = (jnp.arange(r) * 37 + k * 11) % m
            D = jnp.full((r, m), 1e-3).at[:, 0].set(k * 1e-3)
            return fold(Ji, D, idx)
        return jax.jit(lambda Ji: jax.lax.fori_loop(0, reps, one, Ji))

    blocks, products = block(woodbury.fold_rows), block(fold_rows_matmul)
    steps = jax.jit(lambda Ji, R: jax.lax.fori_loop(0, reps, lambda k, x: 0.5 * woodbury.newton_step(Ji, x) + R, R))
    for f in (lambda: blocks(Ji), lambda: products(Ji), lambda: steps(Ji, R)):
        jax.block_until_ready(f())
    a, b = blocks(Ji), products(Ji)
    scale = float(jnp.max(jnp.abs(b)))
    assert float(jnp.max(jnp.abs(a - b))) <= 1e3 * float(jnp.finfo(dtype).eps) * scale, "the two folds disagree"
    return (_best(lambda: blocks(Ji)) / reps, _best(lambda: products(Ji)) / reps,
            _best(lambda: steps(Ji, R)) / reps)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[1720, 1640, 1200, 600, 300], help="inverse sizes 2n")
    ap.add_argument("--reps", type=int, default=40, help="blocks / steps per timed loop")
    a = ap.parse_args()
    print(f"Woodbury block of {woodbury.MAX_RANK} rows and Newton step J^-1 R against the carried inverse "
          f"(best of 3 loops of {a.reps}):")
    print("| size 2n | precision | inverse (MB) | Woodbury block (ms) | as one matrix product (ms) | product / block "
          "| J^-1 R (ms) | block: double / single |")
    print("|---|---|---|---|---|---|---|---|")
    for m in a.sizes:
        t = {}
        for prec in ("double", "single"):
            dtype = jnp.dtype(contact.INVERSE_DTYPES[prec])
            t[prec] = time_block_and_step(m, dtype, a.reps)
            ratio = f"{t['double'][0] / t['single'][0]:.2f}" if prec == "single" else ""
            blk, prod, step = t[prec]
            print(f"| {m} | {prec} | {m * m * dtype.itemsize / 1e6:.1f} | {blk * 1e3:.2f} | {prod * 1e3:.2f} | "
                  f"{prod / blk:.2f} | {step * 1e3:.3f} | {ratio} |", flush=True)


if __name__ == "__main__":
    import _report

    _report.run(main, "bench_contact_inverse", "Modal contact solve: the carried inverse's cost")
