"""One trial: one seed of one configuration, trained and tested (paper section 4; docs/reading.md §3).

:func:`run_trial` is pure: (trial spec, seed) -> result record, the same bit for bit on any
worker. It imports neither Ray nor MLflow; it reports each test phase through a callback.
Streams: ``SeedSequence(seed).spawn(3)`` -> training games, test games (one child per test
phase), learner.
"""

from __future__ import annotations

import time
from typing import Callable, Optional

import numpy as np
from learners import make_learner
from learners.base import pack_policy
from orchestration.identity import BEHAVIOUR
from orchestration.spec import TrialSpec
from soccer.opponents import Opponent
from soccer.sim import Match


def points(goals_for: int, goals_against: int) -> int:
    """2 for a win, 1 for a tie, 0 for a loss (paper section 4)."""
    return 2 if goals_for > goals_against else (1 if goals_for == goals_against else 0)


def run_trial(spec: TrialSpec, seed: int, report: Optional[Callable[[dict], None]] = None,
              keep_policies: str = "none") -> dict:
    """Train and test one team of ``spec`` (a checked configuration,
    :func:`orchestration.config.validate`) with ``seed``; returns the result record.

    Record: ``seed``, ``behaviour`` (:data:`BEHAVIOUR`), ``learner``, ``opponent_pr``,
    ``team_size``, ``trial_key``, ``phases`` (one dict per test phase: ``games`` trained so
    far, ``goals_for``, ``goals_against`` summed over the phase's test games, ``points``,
    ``restarts`` so far), ``train`` (goals for/against of every training game, int lists),
    ``restarts``, ``wall_s``.
    ``report(phase_dict)`` is called after every test phase as it happens.
    ``keep_policies``: "final" adds ``policies = {"final": npz bytes}`` (the policy the last
    test phase played), "every_phase" one entry per test phase (keyed by games), "none" nothing.
    """
    t0 = time.perf_counter()
    seed = int(seed)  # (a numpy integer would not go into the record's JSON)
    match = Match(spec.team_size, spec.sim)
    opponent = Opponent(spec.opponent_pr)
    train_ss, test_ss, learner_ss = np.random.SeedSequence(seed).spawn(3)
    train_rng = np.random.default_rng(train_ss)
    n_train, every = spec.schedule.train_games, spec.schedule.test_every
    n_phases = n_train // every + (1 if spec.test_at_start else 0)
    phase_seeds = iter(test_ss.spawn(n_phases))
    learner = make_learner(spec.learner, match, spec.side, np.random.default_rng(learner_ss), n_train)
    key = spec.trial_key(seed)
    phases: list[dict] = []
    policies: dict = {}
    train_for: list[int] = []
    train_against: list[int] = []

    def test_phase(games: int) -> None:
        rng = np.random.default_rng(next(phase_seeds))
        gf = ga = 0
        for _ in range(spec.test_games):
            f, a = learner.test_game(match, opponent, match.uniforms(rng))
            gf += f
            ga += a
        phase = {"games": games, "goals_for": gf, "goals_against": ga, "points": points(gf, ga),
                 "restarts": learner.restarts}
        phases.append(phase)
        if keep_policies == "every_phase":
            policies[games] = pack_policy(learner.policy_state())
        if report is not None:
            report(dict(phase, trial_key=key, seed=seed))

    if spec.test_at_start:
        test_phase(0)
    for game in range(1, n_train + 1):
        f, a = learner.train_game(match, opponent, match.uniforms(train_rng))
        train_for.append(int(f))
        train_against.append(int(a))
        if game % every == 0:
            test_phase(game)
    if keep_policies == "final":
        policies["final"] = pack_policy(learner.policy_state())
    return {
        "seed": seed,
        "trial_key": key,
        "behaviour": BEHAVIOUR,
        "learner": spec.learner.name,
        "opponent_pr": spec.opponent_pr,
        "team_size": spec.team_size,
        "phases": phases,
        "train": {"goals_for": train_for, "goals_against": train_against},
        "restarts": learner.restarts,
        "wall_s": time.perf_counter() - t0,
        "policies": policies,
    }
