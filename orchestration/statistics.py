"""Estimators over seeds: seed means, score intervals for bounded means, seeded percentile-bootstrap
intervals, the selection-aware best test phase and stratified aggregates (paper section 4
reports seed means; the rules that use them are declared in ``docs/statistics.md``).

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

Bounded means. Points (0, 1 or 2 a test phase) are a bounded variable, and a percentile
bootstrap of 20 equal values has width 0: it claims no uncertainty at 20 wins of 20.
:func:`bounded_mean_interval` is the Wilson score interval of the mean rescaled to [0, 1]
(any variable in [0, 1] with mean p has variance at most p(1 - p), the Bernoulli one, so the
score interval is the conservative normal interval), honest at 0 and n of n; differences of
two such means use Newcombe's hybrid score interval (:func:`bounded_difference_interval`).
Both are closed forms: no resampling, no Monte-Carlo error.

Means over strata. A mean over several opponents is the mean of the opponents' means, and its
interval combines each opponent's Wilson interval by MOVER (:func:`mover`,
:func:`stratified_mean_interval`, :func:`stratified_difference_interval`): the seeds of two
opponents are two samples, never one, and a 0-of-20 or 20-of-20 opponent keeps its width.

Best phase. The maximum over test phases of a seed mean is chosen on the same seeds that score
it, a winner's curse that grows with the number of phases. :func:`held_out_best` chooses the
phase on one half of the seeds and scores it on the other half, averaged over the ways to
halve them; :func:`argmax_bootstrap` resamples the whole argmax (the paper's own statistic,
with an interval that includes the choice of phase).
"""

from __future__ import annotations

import itertools
import math
import zlib
from typing import Callable, Sequence, Union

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


#: the two-sided 95% normal quantile
Z95 = 1.959963984540054


def _z(level: float) -> float:
    from statistics import NormalDist

    return Z95 if level == 0.95 else NormalDist().inv_cdf(0.5 + level / 2.0)


def wilson(successes: float, n: int, level: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a share ``successes / n`` (``successes`` may be fractional:
    a bounded mean's sum); ``(0, 1)`` for ``n == 0``.

    For 20 of 20: (0.839, 1.0); for 0 of 20: (0.0, 0.161)."""
    if n <= 0:
        return 0.0, 1.0
    z = _z(level)
    p = min(1.0, max(0.0, successes / n))
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def bounded_mean_interval(values, low: float, high: float, level: float = 0.95) -> tuple[float, float, float]:
    """The mean of ``values`` (each in ``[low, high]``) and its Wilson score interval
    (module docstring, "Bounded means"): float (n,) -> (mean, lo, hi); the interval has
    width > 0 for every n >= 1, and contains the mean."""
    x = np.asarray(values, np.float64).ravel()
    if x.size == 0:
        raise ValueError("bounded_mean_interval: no values")
    if np.any(x < low) or np.any(x > high):
        raise ValueError(f"bounded_mean_interval: values outside [{low}, {high}]")
    span = high - low
    p = float(((x - low) / span).mean())
    lo, hi = wilson(p * x.size, x.size, level)
    mean = float(x.mean())
    return mean, min(mean, low + span * lo), max(mean, low + span * hi)


def mover(estimates: Sequence[tuple[float, float, float]], weights: Sequence[float]) -> tuple[float, float, float]:
    """A weighted sum of independent parameters and its MOVER interval (the method of variance
    estimates recovery, Zou & Donner 2008): each parameter's own interval stands in for its
    variance, on the side the weight's sign sends it to.

    ``estimates``: K triples ``(point, lo, hi)``, each interval containing its point;
    ``weights``: K floats. Returns ``(theta, lo, hi)``, ``theta = sum(w_k * point_k)``,
    ``lo = theta - sqrt(sum_{w>0} w^2 (p - l)^2 + sum_{w<0} w^2 (u - p)^2)`` and ``hi`` the
    mirror; the interval contains ``theta``. With two estimates and weights (1, -1) it is
    Newcombe's hybrid score interval of a difference."""
    if len(estimates) != len(weights) or not estimates:
        raise ValueError("mover: one weight per estimate, at least one")
    theta = down = up = 0.0
    for (p, l, u), w in zip(estimates, weights):
        theta += w * p
        below, above = (p - l, u - p) if w >= 0 else (u - p, p - l)
        down += (w * below) ** 2
        up += (w * above) ** 2
    return theta, theta - math.sqrt(down), theta + math.sqrt(up)


def stratified_mean_interval(strata: Sequence, low: float, high: float,
                             level: float = 0.95) -> tuple[float, float, float]:
    """The mean over strata (opponents) of each stratum's mean, every stratum weighing the same,
    and its stratified score interval: each stratum's Wilson interval
    (:func:`bounded_mean_interval`) combined by :func:`mover`. ``strata``: K float (n_k,)
    arrays of values in ``[low, high]`` -> (mean, lo, hi). One stratum: its Wilson interval."""
    if not strata:
        raise ValueError("stratified_mean_interval: no strata")
    return mover([bounded_mean_interval(s, low, high, level) for s in strata], [1.0 / len(strata)] * len(strata))


def stratified_difference_interval(a: Sequence, b: Sequence, low: float, high: float,
                                   level: float = 0.95) -> tuple[float, float, float]:
    """The difference of two stratified means (:func:`stratified_mean_interval` of the strata
    ``a`` minus that of ``b``, all independent) and its MOVER interval: weights ``+1/len(a)`` and
    ``-1/len(b)``. ``a``, ``b``: sequences of float (n_k,) arrays in ``[low, high]`` -> (diff,
    lo, hi). One stratum a side: Newcombe's interval (:func:`bounded_difference_interval`)."""
    if not a or not b:
        raise ValueError("stratified_difference_interval: no strata")
    estimates = [bounded_mean_interval(s, low, high, level) for s in (*a, *b)]
    return mover(estimates, [1.0 / len(a)] * len(a) + [-1.0 / len(b)] * len(b))


def bounded_difference_interval(a, b, low: float, high: float, level: float = 0.95) -> tuple[float, float, float]:
    """``mean(a) - mean(b)`` of two independent samples in ``[low, high]`` and its Newcombe
    hybrid score interval (method 10 of Newcombe 1998: the two Wilson intervals combined,
    ``d - sqrt((pa - la)^2 + (ub - pb)^2)``, ``d + sqrt((ua - pa)^2 + (pb - lb)^2)``: MOVER with
    weights 1 and -1). float (na,), (nb,) -> (diff, lo, hi)."""
    return stratified_difference_interval([a], [b], low, high, level)


def sign_interval(before, after, level: float = 0.95) -> tuple[int, int, float, float]:
    """The paired sign rule: per pair (seed), did ``after`` go up or down from ``before``?
    Returns ``(ups, downs, lo, hi)``, the Wilson interval of the share of ups among the pairs
    that changed (ties say nothing either way; ``(0, 1)`` if none changed): the sign test in
    score form. ``before``, ``after``: float (n,)."""
    d = np.asarray(after, np.float64) - np.asarray(before, np.float64)
    ups, downs = int((d > 0).sum()), int((d < 0).sum())
    lo, hi = wilson(ups, ups + downs, level)
    return ups, downs, lo, hi


def held_out_best(goals_for: np.ndarray, goals_against: np.ndarray, max_splits: int = 2000,
                  seed: Seed = 0) -> dict:
    """The best test phase chosen on one half of the seeds and scored on the other half.

    ``goals_for``, ``goals_against``: float (seeds, phases). For each way to halve the seeds
    (every one where there are at most ``max_splits``, else ``max_splits`` random halvings
    drawn from ``seed``), the phase with the largest seed-mean goal difference on one half (the
    first on ties) is scored on the other half, and each half takes each role; the result is
    the average over all of them: ``{"goals_for", "goals_against", "diff"}`` floats, and
    ``"phase_share"`` float (phases,): how often each phase was chosen. NaN with fewer than 2
    seeds (nothing to hold out)."""
    gf = np.asarray(goals_for, np.float64)
    ga = np.asarray(goals_against, np.float64)
    n, phases = gf.shape
    if n < 2:
        return {"goals_for": math.nan, "goals_against": math.nan, "diff": math.nan,
                "phase_share": np.full(phases, math.nan)}
    half = n // 2
    if math.comb(n, half) <= max_splits:
        first = np.array([[s in c for s in range(n)] for c in itertools.combinations(range(n), half)])
    else:
        rng = generator(seed)
        first = np.argsort(rng.random((max_splits, n)), axis=1) < half
    masks = np.concatenate([first, ~first])  # each half chooses once, scored on its complement
    choose = masks.astype(np.float64)
    score = (~masks).astype(np.float64)
    diff = gf - ga
    k = np.argmax(choose @ diff / choose.sum(axis=1, keepdims=True), axis=1)
    w = score / score.sum(axis=1, keepdims=True)
    out_gf = np.einsum("sn,sn->s", w, gf[:, k].T)
    out_ga = np.einsum("sn,sn->s", w, ga[:, k].T)
    return {"goals_for": float(out_gf.mean()), "goals_against": float(out_ga.mean()),
            "diff": float((out_gf - out_ga).mean()), "phase_share": np.bincount(k, minlength=phases) / k.size}


def argmax_bootstrap(goals_for: np.ndarray, goals_against: np.ndarray, seed: Seed, n_boot: int,
                     level: float = 0.95) -> dict:
    """The paper's best-phase statistic (the phase with the largest seed-mean goal difference,
    first on ties) with percentile-bootstrap intervals that resample the whole choice: each
    resample of the seeds picks its own best phase. ``goals_for``, ``goals_against``: float
    (seeds, phases) -> ``{"phase": int index, "goals_for", "goals_against", "diff": (point, lo,
    hi) each}``, each interval clamped to contain its point."""
    gf = np.asarray(goals_for, np.float64)
    ga = np.asarray(goals_against, np.float64)
    n = gf.shape[0]
    if n == 0:
        raise ValueError("argmax_bootstrap: no seeds")
    k = int(np.argmax(gf.mean(axis=0) - ga.mean(axis=0)))
    idx = generator(seed).integers(0, n, size=(int(n_boot), n))
    bgf = gf[idx].mean(axis=1)
    bga = ga[idx].mean(axis=1)
    kb = np.argmax(bgf - bga, axis=1)
    rows = np.arange(kb.size)
    out = {"phase": k}
    for name, boots, point in (("goals_for", bgf[rows, kb], gf[:, k].mean()),
                               ("goals_against", bga[rows, kb], ga[:, k].mean()),
                               ("diff", bgf[rows, kb] - bga[rows, kb], gf[:, k].mean() - ga[:, k].mean())):
        out[name] = tuple(float(x) for x in _clamped(boots, float(point), level))
    return out


def iqm(values) -> float:
    """The interquartile mean: the mean of the middle 50% of ``values`` (scipy's
    ``trim_mean(values, 0.25)``, as rliable): float (n,) -> float."""
    x = np.sort(np.asarray(values, np.float64).ravel())
    if x.size == 0:
        raise ValueError("iqm: no values")
    cut = int(math.floor(0.25 * x.size))
    return float(x[cut:x.size - cut].mean())


def stratified_interval(strata: Sequence[np.ndarray], statistic: Callable[[np.ndarray], float], seed: Seed,
                        n_boot: int, level: float = 0.95) -> tuple[float, float, float]:
    """An aggregate ``statistic`` over the pooled values of several strata (opponents, say) and
    its stratified percentile-bootstrap interval (rliable's): each resample draws every stratum's
    seeds with replacement within the stratum. ``strata``: float (n_i,) arrays -> (point, lo,
    hi), clamped to contain the point."""
    strata = [np.asarray(s, np.float64).ravel() for s in strata]
    if not strata or any(s.size == 0 for s in strata):
        raise ValueError("stratified_interval: an empty stratum")
    rng = generator(seed)
    draws = [s[rng.integers(0, s.size, (int(n_boot), s.size))] for s in strata]
    pooled = np.concatenate(draws, axis=1)
    boots = np.array([statistic(row) for row in pooled])
    point = float(statistic(np.concatenate(strata)))
    _, lo, hi = _clamped(boots, point, level)
    return point, float(lo), float(hi)


def held_out_bootstrap(goals_for: np.ndarray, goals_against: np.ndarray, seed: Seed, n_boot: int) -> np.ndarray:
    """The bootstrap distribution of :func:`held_out_best`'s goal difference: each resample
    draws the seeds with replacement (as multinomial weights) and halves the *original* seeds
    at random, so that copies of one seed never sit on both sides; the phase is chosen on one
    half's weighted mean and scored on the other's, each half in each role, averaged.
    float (seeds, phases) -> float (n_boot,) (resamples with an empty half left out)."""
    gf = np.asarray(goals_for, np.float64)
    ga = np.asarray(goals_against, np.float64)
    n = gf.shape[0]
    if n < 2:
        return np.full(0, math.nan)
    rng = generator(seed)
    weights = rng.multinomial(n, np.full(n, 1.0 / n), size=int(n_boot)).astype(np.float64)
    first = np.argsort(rng.random((int(n_boot), n)), axis=1) < n // 2
    diff = gf - ga
    out = np.zeros(int(n_boot))
    ok = np.ones(int(n_boot), bool)
    rows = np.arange(int(n_boot))
    for half in (first, ~first):
        wc = weights * half
        ws = weights * ~half
        sc, ss = wc.sum(axis=1), ws.sum(axis=1)
        ok &= (sc > 0) & (ss > 0)
        k = np.argmax(wc @ diff / np.where(sc > 0, sc, 1.0)[:, None], axis=1)
        out += (ws @ diff)[rows, k] / np.where(ss > 0, ss, 1.0) / 2.0
    return out[ok]
