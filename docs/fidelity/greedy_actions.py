"""How fast the CMAC model's greedy policy settles (docs/fidelity.md, "The learner stops scoring").

Trains one CMAC model (default reading, 1 player) against Opponent(1.0) and, after every training
game, asks its greedy policy for an action in 2000 fixed states: the observations of the west
player in a random-vs-random game. Prints the share of each action (and of states with a tie).

    python docs/fidelity/greedy_actions.py [overrides...]   # e.g. reading=nc10

Seeds are fixed (learner 1, training games 7, probe game 3), so the output is reproducible.
"""

import sys

import numpy as np

from learners import _cmac_action as CA
from learners.cmac_model import CMACModel
from orchestration.config import compose
from soccer import Match, Opponent

GAMES = 20
PROBE_STEPS = 2000


def probe_states(opp: Opponent) -> np.ndarray:
    """float64 (PROBE_STEPS, 16): the west player's observations in a random-vs-random game."""
    probe = Match(1, {"t_end": PROBE_STEPS})
    U = probe.uniforms(np.random.default_rng(3))
    out = []
    for t in range(PROBE_STEPS):
        out.append(probe.observe()[0].copy())
        opp.act(probe, 0, U[t])
        opp.act(probe, 1, U[t])
        probe.step(probe.actions, U[t])
    return np.array(out)


def greedy_shares(learner: CMACModel, states: np.ndarray) -> np.ndarray:
    """float64 (5,): share of states whose greedy action is forward / ball / goal / shoot, or tied."""
    qv = np.zeros(4)
    counts = np.zeros(5)
    for x in states:
        CA.q_values(learner.Q, learner.filters.cells(x), qv)
        best = qv == qv.max()
        counts[4 if best.sum() > 1 else int(np.argmax(qv))] += 1
    return counts / len(states)


def main(overrides: list[str]) -> None:
    cfg = compose(["opponent.pr=1"] + overrides)
    match = Match(1, None)
    learner = CMACModel(cfg.learner, match, 0, np.random.default_rng(1), GAMES)
    opp = Opponent(1.0)
    rng = np.random.default_rng(7)
    states = probe_states(opp)
    print("game score restarts | greedy action share: forward ball goal shoot tie")
    for g in range(1, GAMES + 1):
        gf, ga = learner.train_game(match, opp, match.uniforms(rng))
        s = greedy_shares(learner, states)
        print(f"{g:4d} {gf}-{ga} {learner.restarts:8d} | {s[0]:.2f} {s[1]:.2f} {s[2]:.2f} {s[3]:.2f} {s[4]:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
