"""Why the project's PIPE plays near-random (docs/fidelity.md, round 4): a PIPE trial measured
generation by generation.

Trains PIPE (1 player, vs Opponent(1.0) and Opponent(0.75), the two opponents the paper's PIPE
beats; the paper's 1000 training games: 100 generations of
10 by default) on ``SEEDS`` seeds of each reading named, with the learner's own code path
(:meth:`learners.pipe.PIPE.train_game`), and records at every ``CHECK_EVERY`` training games, of
the latest completed generation:

* ``size``: nodes of the generation's best program (all trees), and the population's mean;
* ``pmax``: the policy's largest action probability, averaged over the steps of the
  generation's ten training games (0.25 = uniform over the 4 actions, 1 = deterministic);
* ``age``: generations since the elitist PROG_el was last replaced;
* ``fit_el`` / ``fit_b``: the elitist's and the generation's best one-game fitness (goals against
  - goals for; lower is better);
* ``lr_eff``: the learning rate this generation's update was made at, lr * (eps + FIT(el)) /
  (eps + FIT(b)) on the learner's fitness scale (:func:`learners.pipe.fitness_ratio`);
* ``replay_el`` / ``replay_b``: the elitist's and the test program's mean goal difference (for -
  against) over ``REPLAY_GAMES`` fresh games (their own seeded stream: replays never touch the
  training stream).

It prints the medians over seeds per checkpoint, one block per reading, and draws
``pipe_mechanism.png`` (one panel per measure, a line per reading).

    python docs/fidelity/pipe_mechanism.py [SEEDS [READING ...]]   # defaults: 10 default
    # output: docs/fidelity/pipe_mechanism.txt (stdout), docs/fidelity/pipe_mechanism.png

About 5 s of one core per seed and reading. Seeds are fixed (learner and training streams from
the seed; replay games from 10_000 + seed): reproducible.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from learners import make_learner
from learners import pipe as P
from learners import ppt as PPT
from orchestration.config import compose
from soccer import Match, Opponent

GAMES = 1000
CHECK_EVERY = 100  # training games between checkpoints (10 generations of the default)
REPLAY_GAMES = 20
OPPONENTS = (1.0, 0.75)
MEASURES = ("size_best", "size_mean", "pmax", "age", "fit_el", "fit_b", "lr_eff")


def replay(lrn: P.PIPE, prog: PPT.Program, m: Match, opp: Opponent, rng: np.random.Generator) -> float:
    """Mean goal difference (for - against) of ``prog`` over REPLAY_GAMES games."""
    diffs = [gf - ga for gf, ga in (lrn.play(m, opp, m.uniforms(rng), prog) for _ in range(REPLAY_GAMES))]
    return float(np.mean(diffs))


def trace(reading: str, seed: int, pr: float = 1.0) -> dict[str, np.ndarray]:
    """One trial's measures at each checkpoint: float64 (GAMES // CHECK_EVERY,) per MEASURES
    entry, ``replay_el`` and ``replay_b``."""
    cfg = compose(["learner=pipe", f"reading={reading}", "team.size=1", f"opponent.pr={pr}"])
    m, opp = Match(1), Opponent(pr)
    lrn = make_learner(cfg.learner, m, 0, np.random.default_rng(seed), GAMES)
    s = lrn.setup
    train, rep = np.random.default_rng(1000 + seed), np.random.default_rng(10_000 + seed)
    checks = GAMES // CHECK_EVERY
    out = {k: np.full(checks, np.nan) for k in MEASURES + ("replay_el", "replay_b")}
    elitist, age, row, pmax, pop = None, 0, None, [], list(lrn.population)
    for game in range(1, GAMES + 1):
        generations = lrn.generations
        lrn.train_game(m, opp, m.uniforms(train))
        pmax.append(lrn.last_pmax)
        if lrn.generations > generations:  # a generation completed: its measures
            best = lrn.best_of_last
            age = 0 if lrn.elitist is not elitist else age + 1
            elitist = lrn.elitist
            row = {"size_best": best.size, "size_mean": np.mean([p.size for p in pop]), "pmax": np.mean(pmax),
                   "age": age, "fit_el": elitist.fitness, "fit_b": best.fitness,
                   "lr_eff": s.cfg.lr * PPT.fitness_ratio(best.fitness, elitist.fitness, s)}
            pmax, pop = [], list(lrn.population)
        if game % CHECK_EVERY == 0 and row is not None:
            c = game // CHECK_EVERY - 1
            for k, v in row.items():
                out[k][c] = v
            out["replay_el"][c] = replay(lrn, elitist, m, opp, rep)
            out["replay_b"][c] = replay(lrn, lrn.best_of_last, m, opp, rep)
    return out


def main(seeds: int = 10, readings: tuple[str, ...] = ("default",)) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = ("size_best", "pmax", "age", "lr_eff", "replay_el", "replay_b")
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), constrained_layout=True)
    print(f"PIPE, 1 player vs Opponent(Pr), {GAMES} training games; at every {CHECK_EVERY}th game, of the latest"
          f" generation: medians over {seeds} seeds (replay_el also [min, max]); replays: mean goal difference"
          f" (for - against) a game over {REPLAY_GAMES} fresh games")
    summary = []
    colours = {r: f"C{i}" for i, r in enumerate(readings)}
    for reading, pr in ((r, pr) for r in readings for pr in OPPONENTS):
        runs = [trace(reading, seed, pr) for seed in range(seeds)]
        med = {k: np.median(np.array([r[k] for r in runs]), axis=0) for k in runs[0]}
        print(f"\nreading {reading}, Opponent({pr:g})")
        print("  games  size_best size_mean  pmax   age  fit_el  fit_b  lr_eff | replay_el [min, max]      replay_b")
        for c in range(GAMES // CHECK_EVERY):
            el = np.array([r["replay_el"][c] for r in runs])
            print(f"  {(c + 1) * CHECK_EVERY:5d}  {med['size_best'][c]:9.1f} {med['size_mean'][c]:9.1f}"
                  f" {med['pmax'][c]:5.2f} {med['age'][c]:5.1f} {med['fit_el'][c]:7.1f} {med['fit_b'][c]:6.1f}"
                  f" {med['lr_eff'][c]:7.3f} | {np.median(el):+6.2f} [{el.min():+.2f}, {el.max():+.2f}]"
                  f"  {med['replay_b'][c]:+6.2f}")
        final = np.array([r["replay_el"][-1] for r in runs])
        print(f"  elitists replaying at more than +0.5 goals a game after {GAMES} games: {int((final > 0.5).sum())}"
              f" of {seeds}")
        summary.append(f"| `{reading}` | {pr:g} | {med['size_best'][-1]:.1f} | {med['pmax'][-1]:.2f} | {med['age'][-1]:.0f} |"
                       f" {-med['fit_el'][-1]:+.1f} | {np.median(final):+.2f} [{final.min():+.2f}, {final.max():+.2f}] |"
                       f" {int((final > 0.5).sum())} of {seeds} | {med['lr_eff'][-1]:.3f} |")
        for ax, k in zip(axes.flat, panels):
            ax.plot(np.arange(1, len(med[k]) + 1) * CHECK_EVERY, med[k], marker="o" if pr == 1 else "x", ms=3,
                    ls="-" if pr == 1 else ":", color=colours[reading], label=f"{reading}, Pr {pr:g}")
            ax.set_title(k)
            ax.set_xlabel("training games")
    print(f"\nafter {GAMES} training games, medians over {seeds} seeds:\n")
    print("| reading | Pr | best program's nodes | largest action probability | elitist's age (generations) |"
          " elitist's one-game goal difference | elitist replayed, goals a game [min, max] |"
          " elitists replaying above +0.5 | effective learning rate |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(summary))
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("PIPE per generation (median over seeds), 1 player vs Opponent(1.0) (solid) and (0.75) (dotted)")
    fig.savefig(Path(__file__).with_name("pipe_mechanism.png"), dpi=90)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10, tuple(sys.argv[2:]) or ("default",))
