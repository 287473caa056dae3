"""Stick episodes of a contact-state record: how long the nodes stick, and how often.

A run's ``contact_state`` holds one state per output sample and contact node (separated, stick,
slip: :data:`ridgedyn.physics.contact.STICK` and its siblings). A node that rides a stick-slip cycle
sticks for a few samples and slips for a few, over and over; its cycle is the mean stick episode
plus the typical gap between two episodes. Sampled at every step (``dynamic.sample_rate = 1 /
dynamic.modal_dt``), the episodes show whether the step resolves the stick phase
(docs/studies-fingertip.md, section 6).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ridgedyn.physics.contact import STICK


@dataclass(frozen=True)
class StickEpisodes:
    """The stick episodes of a record.

    Attributes
    ----------
    lengths : ndarray of int, shape (n_episodes,)
        Length of each episode (consecutive sticking samples of one node), in samples.
    gaps : ndarray of int, shape (n_gaps,)
        Samples between the end of an episode and the start of the same node's next one.
    fs : float
        Sample rate of the record, Hz.
    """

    lengths: np.ndarray
    gaps: np.ndarray
    fs: float

    @property
    def mean_duration(self) -> float:
        """Mean episode duration, s (NaN without episodes)."""
        return float(self.lengths.mean()) / self.fs if self.lengths.size else float("nan")

    @property
    def cycle(self) -> float:
        """Period of the stick-slip cycle, s: the mean episode plus the median gap (NaN without gaps)."""
        if not self.gaps.size:
            return float("nan")
        return (float(self.lengths.mean()) + float(np.median(self.gaps))) / self.fs

    def histogram(self, longest: int) -> np.ndarray:
        """Number of episodes 1, 2, ..., ``longest`` samples long, shape (longest,)."""
        return np.bincount(self.lengths, minlength=longest + 1)[1:longest + 1]


def stick_episodes(states, fs: float) -> StickEpisodes:
    """The stick episodes of a contact-state record.

    Parameters
    ----------
    states : array_like of int, shape (n_samples, n_nodes)
        Contact states, one row per sample (a run's ``contact_state``).
    fs : float
        Sample rate of the record, Hz.

    Returns
    -------
    StickEpisodes
        Every node's episodes, in node order; an episode cut by the record's start or end counts
        with the samples the record holds.
    """
    stick = np.asarray(states) == STICK
    if stick.ndim != 2:
        raise ValueError(f"states must be (samples, nodes), got shape {stick.shape}")
    edges = np.diff(np.pad(stick.T.astype(np.int8), ((0, 0), (1, 1))), axis=1)   # (nodes, samples + 1)
    node_on, on = np.nonzero(edges == 1)
    _, off = np.nonzero(edges == -1)          # row-major: each node's starts and ends in the same order
    lengths = off - on
    same_node = node_on[1:] == node_on[:-1]
    gaps = (on[1:] - off[:-1])[same_node]
    return StickEpisodes(lengths=lengths.astype(int), gaps=gaps.astype(int), fs=float(fs))
