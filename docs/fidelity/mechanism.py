"""Why the paper's single-component CMAC model fails here (docs/fidelity.md, round 3).

Trains the default CMAC model (1 player, vs Opponent(1.0), the paper's rules) on ``SEEDS``
seeds of ``GAMES`` training games each, then, in the states of a greedy probe game, splits every
greedy margin Q(x, a*) - Q(x, a2) (best minus runner-up action; Q(x, a) = mean over filters of
Q_k(f_k, a)) into the parts of the world model's Bellman backup of each filter's entry:

    Q_k(c, a) = sum_j P(j | c, a) R(c, a, j)        immediate reward
              + P(c | c, a) gamma V_k(c)             self-loop (the action leaves the cell unchanged)
              + sum_{j != c} P(j | c, a) gamma V_k(j) continuation

(``residual``: what the last sweep left out of date). It prints each part's share of the summed
margins, and the share carried by entries tried fewer than 10 times. Then the goal-event trace
of seed 0: per training game its score, which action the player took at each goal (read off the
model's counts into the terminal cell), and the greedy shares of the actions in the probe game.

    python docs/fidelity/mechanism.py [SEEDS [GAMES]]      # defaults 8 60; output: mechanism.txt

A seed whose probe game has no greedy margin at all (every state a tie, as after a restart at
the last training game) has nothing to decompose: it is left out, and the output says which.
About 2.5 minutes on one core for the defaults.

Seeds are fixed (learner and training streams from the seed, probe game seed 3): reproducible.
"""

import sys

import numpy as np

from learners import _cmac_action as CA
from learners import _world_model as WM
from learners.cmac_model import CMACModel
from orchestration.config import compose
from soccer import Match, Opponent

ACTIONS = ("go_forward", "turn_to_ball", "turn_to_goal", "shoot")
PROBE_STEPS = 2000


def greedy_probe(lrn: CMACModel, steps: int = PROBE_STEPS, seed: int = 3):
    """The cells (steps, z) of the west player in a greedy game of ``lrn`` vs Opponent(1.0),
    stepped from Python (the same rules as a compiled test game), and its actions."""
    m = Match(1, {"t_end": steps})
    U = m.uniforms(np.random.default_rng(seed))
    opp, qv = Opponent(1.0), np.zeros(4)
    cells_seq, acts = [], []
    for t in range(steps):
        cells = lrn.filters.cells(m.observe()[0])
        CA.q_values(lrn.Q, cells, qv)
        a = CA.max_random(qv, 0.0, U[t, 0, 2], 1.0)
        opp.act(m, 1, U[t])
        m.actions[0] = a
        m.step(m.actions, U[t])
        cells_seq.append(cells)
        acts.append(a)
    return np.array(cells_seq), np.array(acts)


def parts(lrn: CMACModel, k: int, c: int, a: int) -> np.ndarray:
    """float64 (4,): immediate, self-loop, continuation and residual of Q_k(c, a)."""
    gamma = WM.LP.values(lrn.lp).gamma
    js, counts, rewards = WM.successors(lrn.model, k, c, a)
    n = counts.sum()
    if n == 0:
        return np.array([0.0, 0.0, 0.0, lrn.Q[k, c, a]])
    p = counts / n
    imm = rewards.sum() / n
    same = js == c
    self_loop = float((p[same] * gamma * lrn.model.V[k, js[same]]).sum())
    cont = float((p[~same] * gamma * lrn.model.V[k, js[~same]]).sum())
    return np.array([imm, self_loop, cont, lrn.Q[k, c, a] - imm - self_loop - cont])


def decompose(lrn: CMACModel, cells_seq: np.ndarray):
    """Summed margin parts (4,), the same summed in absolute value per filter (4,), the summed
    margin, and the part of it from entries tried < 10 times."""
    z = lrn.filters.z
    total_parts, abs_parts, total, rare = np.zeros(4), np.zeros(4), 0.0, 0.0
    qv = np.zeros(4)
    for cells in cells_seq:
        CA.q_values(lrn.Q, cells, qv)
        order = np.argsort(-qv, kind="stable")
        best, second = int(order[0]), int(order[1])
        margin = qv[best] - qv[second]
        if margin <= 0:
            continue  # a tie: no margin to explain
        total += margin
        for k in range(z):
            d = (parts(lrn, k, cells[k], best) - parts(lrn, k, cells[k], second)) / z
            total_parts += d
            abs_parts += np.abs(d)
            if min(lrn.model.n_ia[k, cells[k], best], lrn.model.n_ia[k, cells[k], second]) < 10:
                rare += d.sum()
    return total_parts, abs_parts, total, rare


def goal_actions(lrn: CMACModel, before: np.ndarray) -> np.ndarray:
    """int (4,): goal transitions per action since ``before`` (the counts into the terminal cell,
    summed over the model's rows of filter 0, whose cells partition every state)."""
    term = lrn.Q.shape[1] - 1
    succ, lst = WM.succ_rows(lrn.model)[0], WM.lst_rows(lrn.model)[0]  # (C, A, S[, N_L]): by row
    used = np.arange(succ.shape[-1]) < lrn.model.succ_n[0][..., None]
    into = np.where(used & (succ == term), lst[..., WM.L_COUNT], 0.0).sum(axis=(0, 2))
    return (into - before).round().astype(int), into


def main(seeds: int = 8, games: int = 60) -> None:
    cfg = compose(["learner=cmac_model", "team.size=1", "opponent.pr=1"])
    shares, tied = [], []
    for seed in range(seeds):
        m = Match(1)
        lrn = CMACModel(cfg.learner, m, 0, np.random.default_rng(seed), games)
        rng = np.random.default_rng(1000 + seed)
        trace = []
        before = np.zeros(4)
        for g in range(1, games + 1):
            restarts = lrn.restarts
            gf, ga = lrn.train_game(m, Opponent(1.0), m.uniforms(rng))
            if seed != 0:
                continue
            if lrn.restarts != restarts:  # the restart emptied the counts this game added to
                at_goal, before = None, np.zeros(4)
            else:
                at_goal, before = goal_actions(lrn, before)
            _, acts = greedy_probe(lrn, 500)
            trace.append((g, gf, ga, at_goal, np.bincount(acts, minlength=4) / len(acts), lrn.restarts))
        cells_seq, _ = greedy_probe(lrn)
        p, pa, total, rare = decompose(lrn, cells_seq)
        if total > 0:
            shares.append((p / total, rare / total, pa / pa.sum()))
        else:  # every probe state a tie (a restart after the last game empties the model): nothing to split
            tied.append(seed)
        if seed == 0:
            print("goal-event trace of seed 0 (training game: score; goal transitions by the action taken"
                  " [forward ball goal shoot]; greedy shares in a 500-step probe game; restarts)")
            for g, gf, ga, at_goal, share, rs in trace:
                print(f"  game {g:3d}: {gf:2d}-{ga:2d}  at goals {'(restart)' if at_goal is None else [int(v) for v in at_goal]}  greedy "
                      + " ".join(f"{a[5:] if a.startswith('turn_') else a[:5]}={s:.2f}" for a, s in zip(ACTIONS, share))
                      + f"  restarts {rs}")
    if not shares:
        print(f"\nno seed of {seeds} has a greedy margin in its probe game")
        return
    arr = np.array([s[0] for s in shares])
    rare = np.array([s[1] for s in shares])
    absolute = np.array([s[2] for s in shares])
    left_out = f" (left out: seed {', '.join(map(str, tied))}, every probe state a tie)" if tied else ""
    print(f"\ngreedy-margin decomposition over {len(shares)} of {seeds} seeds{left_out} x {games} training games,"
          f" in a {PROBE_STEPS}-step"
          " greedy probe game per seed; median [min, max] over seeds of: the part's share of the summed"
          " margin (signed: self-loop and continuation can cancel), and its share of the parts' summed sizes"
          " (|part| per filter and state)")
    for name, col, acol in zip(("immediate reward", "self-loop", "continuation", "residual (stale)"), arr.T, absolute.T):
        print(f"  {name:18s} signed {np.median(col):+.3f} [{np.min(col):+.3f}, {np.max(col):+.3f}]"
              f"   size {np.median(acol):.3f} [{np.min(acol):.3f}, {np.max(acol):.3f}]")
    print(f"  from entries tried < 10 times: signed {np.median(rare):+.3f} [{np.min(rare):+.3f}, {np.max(rare):+.3f}]")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
