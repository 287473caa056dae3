"""run_batch: vmapped configurations give the same numbers as one-by-one runs; shape changes are not batched."""
import numpy as np

from ridgedyn.config import load_config
from ridgedyn.solvers.run import _batch_key, build_setup, run_batch, run_dynamic
from ridgedyn.fem.model import build_model

BASE = {"geometry.n_ridges": 2, "dynamic.duration": 1.5e-3, "loading.ramp_time": 5e-4, "scan.ramp_time": 2e-4,
        "scan.velocity": 0.05}


def test_batch_equals_one_by_one():
    cfgs = [load_config(preset="dynamic", overrides={**BASE, "friction.mu_static": mu, "loading.indentation": d})
            for mu, d in ((0.3, 2e-6), (0.6, 3e-6))]
    model = build_model(cfgs[0])
    assert _batch_key(build_setup(cfgs[0], model)) == _batch_key(build_setup(cfgs[1], model))
    batched = run_batch(cfgs, model=model)
    for c, b in zip(cfgs, batched):
        a = run_dynamic(c, model=model, progress=False)
        for v in ("pressure", "contact_fn", "contact_state", "friction_dissipated", "kinetic"):
            # rounding of XLA's batched vs unbatched fusion: 1.35e-13 N on contact forces of up to ~1e-3 N
            np.testing.assert_allclose(b[v].values, a[v].values, rtol=1e-10,
                                       atol=max(1e-10 * float(np.abs(a[v].values).max()), 1e-25), err_msg=v)
    assert not np.allclose(batched[0]["normal_force"].values, batched[1]["normal_force"].values)


def test_shape_changing_configs_are_not_grouped():
    a = load_config(preset="dynamic", overrides=BASE)
    b = load_config(preset="dynamic", overrides={**BASE, "surface.kind": "sine"})
    model = build_model(a)
    assert _batch_key(build_setup(a, model)) != _batch_key(build_setup(b, model))
