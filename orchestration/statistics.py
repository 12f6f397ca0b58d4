"""Estimators over seeds: seed means and seeded percentile-bootstrap intervals (paper section 4
reports seed means; SPEC section 5, "Report").

Pure functions over ``(seeds, phases)`` arrays (rows: independent trials, one per seed;
columns: test phases, or any trailing shape; a ``(seeds,)`` array works the same). No I/O and
no plotting (rliable's split of estimators from figures): the report, the fidelity table and
the sweep summary all estimate through this module.

Seeding. Every function that resamples takes ``seed``: an int, or a tuple of ints and labels
(``(report_seed, "band", "paper", 1, "cmac_model", 1.0)``), turned into one NumPy generator by
:func:`generator`. The same ``seed`` and input give the same interval, whatever else was
estimated before; naming each estimate by what it is (not by when it is drawn) keeps one
cell's interval unchanged when other cells are added to an experiment.

Resampling. Seeds (rows) are resampled with replacement, whole rows at a time, so a band over
phases keeps each trial's phases together. Two samples (a difference of means) are resampled
independently of each other.

Clamping, the one rule: an interval always contains its point estimate. The percentile
bootstrap's quantiles ``[lo, hi]`` are widened to ``[min(lo, mean), max(hi, mean)]``. With few
seeds (or a constant sample) the quantiles can land on the mean itself, and rounding in the
resampled means can then put ``lo`` one ulp above it; a drawn band must contain its line and a
printed ``mean [lo, hi]`` must read in order. The widening never moves an end past the mean, so
whether an interval excludes 0 (:func:`direction`) is the same as without it whenever the mean
is on the interval's side of 0.
"""

from __future__ import annotations

import zlib
from typing import Sequence, Union

import numpy as np

Seed = Union[int, Sequence[Union[int, float, str]]]


def generator(seed: Seed) -> np.random.Generator:
    """A NumPy generator from ``seed``: an int, or a sequence of ints and labels (entropy: a
    non-negative int as it is, anything else the CRC-32 of its ``str``, so ``1.0`` and ``"1.0"``
    are one label and ``1`` another)."""
    if isinstance(seed, (int, np.integer)):
        return np.random.default_rng(int(seed))
    entropy = [int(x) if isinstance(x, (int, np.integer)) and int(x) >= 0 else zlib.crc32(str(x).encode())
               for x in seed]
    return np.random.default_rng(entropy)


def seed_mean(values: np.ndarray) -> np.ndarray:
    """The mean over seeds: float64 (seeds, ...) -> (...)."""
    values = np.asarray(values, np.float64)
    if values.shape[0] == 0:
        raise ValueError("seed_mean: no seeds")
    return values.mean(axis=0)


def bootstrap_means(values: np.ndarray, seed: Seed, n_boot: int) -> np.ndarray:
    """The bootstrap distribution of the seed mean: ``n_boot`` resamples of the seeds (rows,
    with replacement, as many as there are), each one's mean.

    float64 (seeds, ...) -> (n_boot, ...)."""
    values = np.asarray(values, np.float64)
    n = values.shape[0]
    if n == 0:
        raise ValueError("bootstrap_means: no seeds")
    idx = generator(seed).integers(0, n, size=(int(n_boot), n))
    return values[idx].mean(axis=1)


def _clamped(boots: np.ndarray, mean, level: float):
    alpha = (1.0 - level) / 2.0
    lo = np.quantile(boots, alpha, axis=0)
    hi = np.quantile(boots, 1.0 - alpha, axis=0)
    return mean, np.minimum(lo, mean), np.maximum(hi, mean)


def interval(values: np.ndarray, seed: Seed, n_boot: int, level: float = 0.95):
    """The seed mean and its ``level`` percentile-bootstrap interval, clamped to contain the
    mean (module docstring).

    float64 (seeds, ...) -> (mean, lo, hi), each float64 (...); 0-d arrays for a (seeds,) input
    (``float()`` them)."""
    return _clamped(bootstrap_means(values, seed, n_boot), seed_mean(values), level)


def difference_interval(a: np.ndarray, b: np.ndarray, seed: Seed, n_boot: int, level: float = 0.95):
    """``mean(a) - mean(b)`` and its ``level`` percentile-bootstrap interval, the two samples'
    seeds resampled independently (``a`` first, then ``b``, from one generator), clamped.

    a float64 (seeds_a, ...), b (seeds_b, ...) -> (diff, lo, hi), each float64 (...)."""
    rng = generator(seed)
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    if a.shape[0] == 0 or b.shape[0] == 0:
        raise ValueError("difference_interval: no seeds")
    boots = (a[rng.integers(0, a.shape[0], (int(n_boot), a.shape[0]))].mean(axis=1)
             - b[rng.integers(0, b.shape[0], (int(n_boot), b.shape[0]))].mean(axis=1))
    return _clamped(boots, seed_mean(a) - seed_mean(b), level)


def direction(lo: float, hi: float) -> int:
    """+1 if the interval lies above 0, -1 if below, 0 if it holds 0."""
    return 1 if lo > 0 else (-1 if hi < 0 else 0)
