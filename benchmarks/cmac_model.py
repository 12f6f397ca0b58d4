"""Speed of CMAC model games (learner in :mod:`learners.cmac_model`, kernels in
:mod:`learners._cmac_loop` and the modules it imports).

Figures (``L`` is ``1v1`` or ``3v3``; the CMAC-model team plays west against ``Opponent(1.0)``,
the random opponent, with the paper's settings from ``conf/learner/cmac_model.yaml``: U_max =
1000, non-pessimistic values for 3 players):

* ``learner.cmac_model.L.s_per_train_game``: seconds per whole training game (5000 steps:
  sensing, actions, the world-model update and a prioritized sweep after every learning
  player's action), the per-game uniform draw included, averaged over ``train_games`` games
  that follow ``warmup_games`` training games of the same learner (compile time and the
  nearly empty model of the first game excluded). ``..._max`` is the slowest of them.
* ``learner.cmac_model.L.ps_updates_per_s``: prioritized-sweeping predecessor updates made in
  those games per second of them; ``...ps_updates_per_sweep`` the mean updates per sweep.
* ``learner.cmac_model.L.ms_per_test_game``: a greedy test game (no learning), averaged.
* ``learner.cmac_model.1v1.s_per_paper_trial_estimate``: 200 training games and 20 test phases
  of 20 test games (the paper's protocol, section 4) at those rates: 200 x s_per_train_game + 400 x test game.
  Training games later in a trial cost more than these early ones (the model grows, the sweeps
  with it): in 3 players the estimate undercounted ~3x (65 s estimated, 117-185 s measured for
  three seeds vs Opponent(1.0)), so there is none for 3v3. The measured whole trials are ``learner.cmac_model.{1v1,3v3}.
  s_per_paper_trial`` of :mod:`benchmarks.grid` (``--only grid``).

Targets: 1v1 <= 0.25 s and 3v3 <= 0.8 s per training game, a 1v1
paper trial <= 1 minute.
"""

from __future__ import annotations

import time

from benchmarks.registry import at_most, benchmark

PR = 1.0
SEED = 777
PAPER_TRAIN_GAMES = 200
PAPER_TEST_GAMES = 20 * 20

FULL = {1: dict(t_end=None, warmup_games=2, train_games=10, test_games=10),
        3: dict(t_end=None, warmup_games=1, train_games=4, test_games=4)}
QUICK = {1: dict(t_end=200, warmup_games=1, train_games=1, test_games=1),
         3: dict(t_end=200, warmup_games=1, train_games=1, test_games=1)}


def _speed(team_size: int, quick: bool) -> dict[str, float]:
    import numpy as np

    from learners.cmac_model import CMACModel
    from orchestration.config import compose
    from soccer import Match, Opponent

    cfg = (QUICK if quick else FULL)[team_size]
    label = f"learner.cmac_model.{team_size}v{team_size}"
    lcfg = compose([f"team.size={team_size}", "learner=cmac_model"]).learner
    match = Match(team_size, {"t_end": cfg["t_end"]} if cfg["t_end"] else None)
    learner = CMACModel(lcfg, match, 0, np.random.default_rng(SEED), PAPER_TRAIN_GAMES)
    learner.restart_enabled = False  # a restart would empty the model in the middle of the timing
    opp = Opponent(PR)
    rng = np.random.default_rng(SEED + 1)
    for _ in range(cfg["warmup_games"]):  # compiles or loads the cache; the model fills a little
        learner.train_game(match, opp, match.uniforms(rng))
    learner.test_game(match, opp, match.uniforms(rng))
    train_s = []
    updates0 = learner.updates
    for _ in range(cfg["train_games"]):
        t0 = time.perf_counter()
        learner.train_game(match, opp, match.uniforms(rng))
        train_s.append(time.perf_counter() - t0)
    updates = learner.updates - updates0
    test_s = []
    for _ in range(cfg["test_games"]):
        t0 = time.perf_counter()
        learner.test_game(match, opp, match.uniforms(rng))
        test_s.append(time.perf_counter() - t0)
    per_train = sum(train_s) / len(train_s)
    per_test = sum(test_s) / len(test_s)
    sweeps = cfg["train_games"] * match.t_end * team_size
    out = {
        f"{label}.s_per_train_game": per_train,
        f"{label}.s_per_train_game_max": max(train_s),
        f"{label}.ps_updates_per_s": updates / sum(train_s),
        f"{label}.ps_updates_per_sweep": updates / sweeps,
        f"{label}.ms_per_test_game": 1e3 * per_test,
    }
    if team_size == 1:  # in 3 players the early games undercount a trial too much (see above)
        out[f"{label}.s_per_paper_trial_estimate"] = PAPER_TRAIN_GAMES * per_train + PAPER_TEST_GAMES * per_test
    return out


@benchmark("learner", name="cmac_model.1v1", targets={
    "learner.cmac_model.1v1.s_per_train_game": at_most(0.25),
    "learner.cmac_model.1v1.s_per_paper_trial_estimate": at_most(60.0),
})
def cmac_model_1v1(*, quick: bool = False) -> dict[str, float]:
    """CMAC model 1v1 training and test games vs Opponent(1.0); paper-trial estimate."""
    return _speed(1, quick)


@benchmark("learner", name="cmac_model.3v3", targets={
    "learner.cmac_model.3v3.s_per_train_game": at_most(0.8),
})
def cmac_model_3v3(*, quick: bool = False) -> dict[str, float]:
    """CMAC model 3v3 training and test games vs Opponent(1.0) (non-pessimistic values)."""
    return _speed(3, quick)
