"""The two time loops of the explicit solver, over the same step (:meth:`ExplicitSystem.step`).

* :func:`run_chunk`: a chunk of ``n_samples`` output samples, a :func:`jax.lax.scan` over samples of a
  :func:`jax.lax.while_loop` over the ``n_sub`` steps of each (``dynamic.driver = "scan"``, the default);
  :func:`run_chunk_batch` vmaps it over systems that share one stiffness operator.
* :func:`run_chunk_diffrax`: the same chunk through :func:`diffrax.diffeqsolve`, with the custom solver
  :class:`CentralDifference` (one explicit contact step per diffrax step, constant step size),
  ``SaveAt(ts=...)`` at the samples and diffrax's progress meter (``dynamic.driver = "diffrax"``).

Both stop stepping at the step that flags a blow-up: the state stays frozen there (``state.n == state.bad_step``).
"""
from __future__ import annotations

import warnings

import diffrax
import equinox as eqx
import jax
import jax.numpy as jnp

from ridgedyn.solvers.explicit.integrator import ElementOperator, ExplicitSystem, State


# ---------------------------------------------------------------- scan driver
def _chunk(system: ExplicitSystem, sampler, st: State, n_sub: int, n_samples: int, mean: bool = False):

    def go_on(c):
        return (c[0] < n_sub) & (c[1].bad_step < 0)

    def advance(s):  # up to n_sub steps, stopping at the step that flags a blow-up
        return jax.lax.while_loop(go_on, lambda c: (c[0] + 1, system.step(c[1])), (0, s))[1]

    def advance_mean(s, first):  # the same steps, integrating the sampler's integrand over them
        def body(c):
            k, s, acc, _ = c
            s = system.step(s)
            x = sampler.integrand(system, s)
            return k + 1, s, jax.tree_util.tree_map(jnp.add, acc, x), x

        zero = jax.tree_util.tree_map(jnp.zeros_like, first)
        return jax.lax.while_loop(go_on, body, (0, s, zero, first))

    def one(s, _):
        out = sampler(system, s)
        if not mean:
            return advance(s), out
        first = sampler.integrand(system, s)
        k, s1, acc, last = advance_mean(s, first)
        # the trapezoidal rule over the steps taken: half the values at the interval's ends, the others whole; a
        # blow-up can end the interval early (no step taken: the value at the sample time)
        avg = jax.tree_util.tree_map(lambda a, a0, a1: jnp.where(k > 0, (a + 0.5 * (a0 - a1)) / jnp.maximum(k, 1), a0),
                                     acc, first, last)
        out.update(sampler.signals_of(system, s, avg))
        return s1, out

    return jax.lax.scan(one, st, None, length=n_samples)


@eqx.filter_jit
def run_chunk(system: ExplicitSystem, sampler, st: State, n_sub, n_samples: int, mean: bool = False):
    """``(state, outputs)`` after ``n_samples`` samples of ``n_sub`` steps (jitted; cached per shapes; ``n_sub`` an
    int, compiled in, or an int32 scalar array, traced).

    Each sample records ``sampler(system, state)`` at the start of its interval,
    then advances ``n_sub`` steps; the step that flags a blow-up is the last one
    taken (the state stays frozen there: ``state.n == state.bad_step``). ``mean``: the sampler's
    signals are recorded as their mean over the interval instead, the trapezoidal rule over its steps of the
    sampler's ``integrand`` turned into the signals by its ``signals_of`` (:mod:`ridgedyn.solvers.sampling`). The modal solver's system and sampler run through the same loop.
    """
    return _chunk(system, sampler, st, n_sub, n_samples, mean)


@eqx.filter_jit
def run_chunk_batch(K: ElementOperator, systems: ExplicitSystem, sampler, states: State, n_sub: int, n_samples: int,
                    mean: bool = False):
    """:func:`run_chunk` vmapped over a batch of systems that share the stiffness operator ``K``.

    ``systems`` holds the batched leaves (leading axis = batch) with ``K`` set to ``None``.
    """

    def one(sysb, st):
        sysm = eqx.tree_at(lambda s: s.K, sysb, K, is_leaf=lambda x: x is None)
        return _chunk(sysm, sampler, st, n_sub, n_samples, mean)

    return jax.vmap(one)(systems, states)


def make_chunk_runner(system: ExplicitSystem, sampler, n_sub: int, n_samples: int, mean: bool = False):
    """``run(state) -> (state, outputs)``: :func:`run_chunk` with everything else bound.

    ``n_sub`` is passed as an array, so it is traced rather than compiled in: runs that differ only in their time
    step (a dt-convergence study, a sweep over dt) share one compiled chunk.
    """
    steps = jnp.asarray(n_sub, dtype=jnp.int32)
    return lambda st: run_chunk(system, sampler, st, steps, n_samples, mean)


# ------------------------------------------------------------- diffrax driver
class _NearestInterpolation(diffrax.AbstractLocalInterpolation):
    """Zero-order hold onto the nearest step end (samples fall on steps; states are not blended)."""

    t0: jnp.ndarray
    t1: jnp.ndarray
    y0: State
    y1: State

    def evaluate(self, t0, t1=None, left=True):
        if t1 is not None:
            raise NotImplementedError("increments of the contact state are not defined")
        right = (t0 - self.t0) > 0.5 * (self.t1 - self.t0)
        return jax.tree_util.tree_map(lambda a, b: jnp.where(right, b, a), self.y0, self.y1)


class CentralDifference(diffrax.AbstractSolver):
    """diffrax solver: one explicit contact step of ``args`` (an :class:`ExplicitSystem`) per step.

    Use with ``ConstantStepSize`` and ``dt0 = system.dt``; the term is ignored.
    """

    term_structure = diffrax.AbstractTerm
    interpolation_cls = _NearestInterpolation

    def order(self, terms):
        return 2

    def init(self, terms, t0, t1, y0, args):
        return None

    def step(self, terms, t0, t1, y0, args, solver_state, made_jump):
        # once a blow-up is flagged the state stays frozen at that step
        stepped = args.step(y0)
        frozen = y0.bad_step >= 0
        y1 = jax.tree_util.tree_map(lambda a, b: jnp.where(frozen, b, a), stepped, y0)
        return y1, None, dict(y0=y0, y1=y1), None, diffrax.RESULTS.successful

    def func(self, terms, t0, y0, args):  # pragma: no cover - not an ODE right-hand side
        raise NotImplementedError


@eqx.filter_jit
def run_chunk_diffrax(system: ExplicitSystem, sampler, st: State, n_sub: int, n_samples: int, progress: bool):
    """As :func:`run_chunk`, through :func:`diffrax.diffeqsolve` with :class:`CentralDifference`."""
    T = system.dt * n_sub
    t0 = st.n * system.dt
    ts = t0 + T * jnp.arange(n_samples)
    meter = diffrax.TqdmProgressMeter() if progress else diffrax.NoProgressMeter()
    with warnings.catch_warnings():
        # diffrax pre-fills its output buffers with inf, which NumPy warns about for the integer contact states
        warnings.filterwarnings("ignore", "invalid value encountered in cast", RuntimeWarning)
        sol = _solve(system, sampler, st, t0, ts, T, n_sub, n_samples, meter)
    outs, final = sol.ys
    return jax.tree_util.tree_map(lambda a: a[0], final), outs


def _solve(system, sampler, st, t0, ts, T, n_sub, n_samples, meter):
    return diffrax.diffeqsolve(
        diffrax.ODETerm(lambda t, y, a: y), CentralDifference(), t0=t0, t1=t0 + T * n_samples, dt0=system.dt,
        y0=st, args=system,
        saveat=diffrax.SaveAt(subs=[diffrax.SubSaveAt(ts=ts, fn=lambda t, y, a: sampler(a, y)),
                                    diffrax.SubSaveAt(t1=True)]),
        stepsize_controller=diffrax.ConstantStepSize(), max_steps=n_sub * n_samples + 8,
        progress_meter=meter, throw=False)


def make_diffrax_runner(system: ExplicitSystem, sampler, n_sub: int, n_samples: int, progress: bool):
    """``run(state) -> (state, outputs)`` with :func:`diffrax.diffeqsolve` over ``n_samples`` samples."""
    return lambda st: run_chunk_diffrax(system, sampler, st, n_sub, n_samples, progress)
