"""Speed of CMAC-Q(lambda) games (learner in :mod:`learners.cmac_q`).

Figures (``L`` is ``1v1`` or ``3v3``; the CMAC-Q team plays west against ``Opponent(0.5)``,
with the paper's settings from ``conf/learner/cmac_q.yaml``, after ``WARMUP_GAMES`` training
games so that compile time is excluded and the tables are no longer all zero):

* ``learner.cmac_q.L.s_per_train_game`` (best of several repeats) and ``..._median``: one
  whole compiled training game (sensing, action selection, fast online Q(lambda) learning for
  every player), the per-game uniform draw included, as in :mod:`benchmarks.sim`.
* ``learner.cmac_q.L.ms_per_test_game``: a test game (the same without learning).
* ``learner.cmac_q.L.ref_ms_per_game_sensing``: the reference measured here in the same run,
  interleaved with the CMAC-Q games: a scripted ``Opponent(0.5)`` vs ``Opponent(0.5)`` game with
  every player's observation computed every step (what ``sim.L.ms_per_game_sensing`` measures).
* ``learner.cmac_q.L.train_over_sensing``: the ratio of the two (target: <= 1.5).
* ``learner.cmac_q.L.plain_over_fast``: a training game with the plain reference (every trace
  updated every step) over one with the lazy form, on the same learner state and uniforms.
"""

from __future__ import annotations


from benchmarks.measure import best_and_median, timed
from benchmarks.registry import at_most, benchmark

PR = 0.5
SEED = 4242
WARMUP_GAMES = 5

FULL = dict(t_end=None, repeats=7, plain_repeats=2)
QUICK = dict(t_end=200, repeats=1, plain_repeats=1)


def _speed(team_size: int, quick: bool) -> dict[str, float]:
    import numpy as np

    from learners import _cmac_q as QK
    from learners.cmac_q import CMACQ
    from soccer import Match, Opponent

    cfg = QUICK if quick else FULL
    label = f"learner.cmac_q.{team_size}v{team_size}"
    match = Match(team_size, {"t_end": cfg["t_end"]} if cfg["t_end"] else None)
    rng = np.random.default_rng(SEED)
    learner = CMACQ(CMACQ.Conf(), match, 0, np.random.default_rng(SEED + 1), 200)
    opp = Opponent(PR)

    def train_game():
        learner.train_game(match, opp, match.uniforms(rng))

    def test_game():
        learner.test_game(match, opp, match.uniforms(rng))

    def sensing_game():
        match.play_scripted(opp, opp, rng, sense=True)

    for _ in range(WARMUP_GAMES):  # compiles or loads the cache; the tables fill
        train_game()
    test_game()
    sensing_game()
    train_s, test_s, sens_s = [], [], []
    for _ in range(cfg["repeats"]):  # interleaved, so slow drift hits all alike
        train_s.append(timed(train_game))
        test_s.append(timed(test_game))
        sens_s.append(timed(sensing_game))
    # plain vs fast on the same state and uniforms
    state = [a.copy() for a in learner.tables]
    fast_s, plain_s = [], []
    for _ in range(cfg["plain_repeats"]):
        U = match.uniforms(rng)
        for mode, out in ((QK.Traces.fast.value, fast_s), (QK.Traces.plain.value, plain_s)):
            for a, b in zip(learner.tables, state):
                a[...] = b
            learner.mode = mode
            out.append(timed(lambda: learner.play(match, opp, U, True, learner.p_max())))
    learner.mode = QK.Traces.fast.value
    train_best, train_median = best_and_median(train_s)
    sens_best, _ = best_and_median(sens_s)
    return {
        f"{label}.s_per_train_game": train_best,
        f"{label}.s_per_train_game_median": train_median,
        f"{label}.ms_per_test_game": 1e3 * min(test_s),
        f"{label}.ref_ms_per_game_sensing": 1e3 * sens_best,
        f"{label}.train_over_sensing": train_best / sens_best,
        f"{label}.plain_over_fast": min(plain_s) / min(fast_s),
    }


@benchmark("learner", name="cmac_q.1v1", targets={"learner.cmac_q.1v1.train_over_sensing": at_most(1.5)})
def cmac_q_1v1(*, quick: bool = False) -> dict[str, float]:
    """CMAC-Q(lambda) 1v1 training games, relative to a sensing test game."""
    return _speed(1, quick)


@benchmark("learner", name="cmac_q.3v3", targets={"learner.cmac_q.3v3.train_over_sensing": at_most(1.5)})
def cmac_q_3v3(*, quick: bool = False) -> dict[str, float]:
    """CMAC-Q(lambda) 3v3 training games, relative to a sensing test game."""
    return _speed(3, quick)
