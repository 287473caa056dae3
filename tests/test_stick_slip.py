"""Stick episodes of a contact-state record (ridgedyn.analysis.stick_slip)."""
import numpy as np
import pytest

from ridgedyn.analysis.stick_slip import stick_episodes
from ridgedyn.physics.contact import SEPARATED, SLIP, STICK


def _by_loop(states):
    """Episodes and gaps walked sample by sample, node by node: the reference."""
    lengths, gaps = [], []
    for node in np.asarray(states).T:
        run, last_end = 0, None
        for k, s in enumerate(node):
            if s == STICK:
                if run == 0 and last_end is not None:
                    gaps.append(k - last_end)
                run += 1
            elif run:
                lengths.append(run)
                last_end, run = k, 0
        if run:
            lengths.append(run)
    return lengths, gaps


def test_a_periodic_cycle_gives_its_period():
    cycle = [SLIP] * 11 + [STICK] * 4                      # 15 samples: stick 4, slip 11
    node0 = np.array(cycle * 10)
    node1 = np.full(150, SLIP)
    node1[-3:] = STICK                                     # one episode cut by the record's end
    node2 = np.full(150, SEPARATED)
    e = stick_episodes(np.stack([node0, node1, node2], axis=1), fs=1e5)
    assert e.lengths.tolist() == [4] * 10 + [3]
    assert e.gaps.tolist() == [11] * 9                     # no gap between different nodes
    assert e.cycle == pytest.approx((43 / 11 + 11) / 1e5, rel=1e-14)
    assert e.mean_duration == pytest.approx(43 / 11 / 1e5, rel=1e-14)
    assert e.histogram(5).tolist() == [0, 0, 1, 10, 0]


def test_episodes_match_a_sample_by_sample_walk():
    rng = np.random.default_rng(3)
    states = rng.choice([SEPARATED, STICK, SLIP], size=(300, 17), p=[0.2, 0.35, 0.45])
    states[:, 4] = STICK                                   # a node that sticks throughout
    lengths, gaps = _by_loop(states)
    e = stick_episodes(states, fs=20e3)
    assert sorted(e.lengths.tolist()) == sorted(lengths) and sorted(e.gaps.tolist()) == sorted(gaps)
    assert 300 in e.lengths.tolist()


def test_no_sticking_and_bad_shape():
    e = stick_episodes(np.full((10, 3), SLIP), fs=1.0)
    assert e.lengths.size == 0 and np.isnan(e.cycle) and np.isnan(e.mean_duration)
    with pytest.raises(ValueError, match="samples, nodes"):
        stick_episodes(np.full(10, SLIP), fs=1.0)
