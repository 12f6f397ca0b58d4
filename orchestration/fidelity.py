"""The fidelity study's table (issue 9): one row per reading of the paper (``conf/reading/``).

``python launch.py stage=fidelity mlflow.experiment=fidelity report.dir=DIR`` reads the study's
MLflow runs (tag ``reading``) and writes ``fidelity_table.md/.csv`` and ``fidelity_curves.png``:

* simulator facts under the reading's rules (SPEC 1.1): goals per test game of the good program
  (``opponent.pr=0``) against a team that never moves (``learner=still``), against random play
  (``learner=random``) and against a team that always goes forward (``learner=forward``);
* the CMAC model's final-phase points (mean over seeds with a 95% bootstrap interval) and best
  phase score (seed means) against Opponent(1.0) and Opponent(0), the random baseline's points
  beside them, and the CMAC model's goals scored per training game against Opponent(1.0);
* which of the paper's facts the reading is consistent with (see ``FACTS``).
"""

from __future__ import annotations

import csv
from collections import defaultdict
from pathlib import Path

import numpy as np
from omegaconf import DictConfig

from orchestration.report import Cell, best_phase, cells, collect

#: the paper's facts a reading is checked against (section 4, Table 1, SPEC 1.1)
FACTS = {
    "F1": "CMAC model beats the random baseline vs Opponent(1.0) (95%, final points)",
    "F2": "CMAC model (almost) always wins vs Opponent(1.0): mean final points >= 1.5",
    "F3": "vs Opponent(0) the CMAC model mostly ties or wins: mean final points >= 0.5",
    "F4": "the good program scores >= 20 goals a game against a still team and < 1 against a forward one",
}
BASELINE = "random team (default rules)"  # the learning curves' reference line
COLUMNS = ("reading", "good_vs_still", "good_vs_random", "good_vs_forward", "cmac_opp1_points", "cmac_opp1_best",
           "random_opp1_points", "cmac_opp1_train_goals", "cmac_opp0_points", "cmac_opp0_best", "random_opp0_points",
           "seeds", "consistent")


def interval(values: np.ndarray, rng: np.random.Generator, n_boot: int) -> tuple[float, float, float]:
    """Mean and percentile-bootstrap 95% interval of the mean of ``values`` (float64 (n,))."""
    boots = values[rng.integers(0, len(values), (n_boot, len(values)))].mean(1)
    return float(values.mean()), float(np.quantile(boots, 0.025)), float(np.quantile(boots, 0.975))


def _goals_per_game(cell: Cell | None, test_games: int, against: bool) -> float:
    if cell is None:
        return float("nan")
    m = cell.goals_against if against else cell.goals_for
    return float(m[:, -1].mean() / test_games)


def table(rows: list[dict], test_games: int, seed: int = 0, n_boot: int = 1000) -> tuple[list[dict], dict]:
    """One dict per reading and team size (COLUMNS; 3-player rows are labelled "reading [3 players]")
    and the 1-player learning curves (reading -> (games, mean points))."""
    rng = np.random.default_rng(seed)
    by_reading: dict[tuple[int, str], list[dict]] = defaultdict(list)
    for r in rows:
        by_reading[(r["team_size"], r["reading"])].append(r)
    out, curves = [], {}
    for ts, reading in sorted(by_reading, key=lambda x: (x[0], x[1] != "default", x[1])):
        group = by_reading[(ts, reading)]
        grid = {(k[2], k[3]): v for k, v in cells(group).items()}
        train = defaultdict(list)
        for r in group:
            if r["learner"] == "cmac_model" and r["opponent_pr"] == 1.0:
                train[r["run_id"]] = r["train_goals_for_mean"]
        label = reading if ts == 1 else f"{reading} [{ts} players]"
        row = {"reading": label,
               "good_vs_still": _goals_per_game(grid.get(("still", 0.0)), test_games, True),
               "good_vs_random": _goals_per_game(grid.get(("random", 0.0)), test_games, True),
               "good_vs_forward": _goals_per_game(grid.get(("forward", 0.0)), test_games, True)}
        checks = {}
        for pr, tag in ((1.0, "opp1"), (0.0, "opp0")):
            cm, rnd = grid.get(("cmac_model", pr)), grid.get(("random", pr))
            if cm is not None:
                mean, lo, hi = interval(cm.points[:, -1], rng, n_boot)
                b = best_phase(cm)
                row[f"cmac_{tag}_points"] = f"{mean:.2f} [{lo:.2f}, {hi:.2f}]"
                row[f"cmac_{tag}_best"] = f"{b['goals_for']:.1f}-{b['goals_against']:.1f}"
                row["seeds"] = cm.n
                checks[f"{tag}_mean"] = mean
                if pr == 1.0 and ts == 1:  # the figure is the 1-player study's
                    curves[reading] = (cm.games, cm.points.mean(0))
            if rnd is not None and pr == 1.0 and ts == 1 and reading == "default":
                curves[BASELINE] = (rnd.games, rnd.points.mean(0))
            if rnd is not None:
                row[f"random_{tag}_points"] = f"{rnd.points[:, -1].mean():.2f}"
            if cm is not None and rnd is not None and pr == 1.0:
                a, b_ = cm.points[:, -1], rnd.points[:, -1]
                diff = (a[rng.integers(0, len(a), (n_boot, len(a)))].mean(1)
                        - b_[rng.integers(0, len(b_), (n_boot, len(b_)))].mean(1))
                checks["F1"] = bool(np.quantile(diff, 0.025) > 0)
        row["cmac_opp1_train_goals"] = f"{np.mean(list(train.values())):.2f}" if train else ""
        ok = []
        if checks.get("F1"):
            ok.append("F1")
        if checks.get("opp1_mean", 0) >= 1.5:
            ok.append("F2")
        if checks.get("opp0_mean", 0) >= 0.5:
            ok.append("F3")
        if row["good_vs_still"] >= 20 and row["good_vs_forward"] < 1:
            ok.append("F4")
        row["consistent"] = ", ".join(ok) if ok else "none"
        for c in COLUMNS:
            v = row.get(c, "")
            row[c] = f"{v:.1f}" if isinstance(v, float) else v
        out.append(row)
    return out, curves


def write(rows_out: list[dict], curves: dict, folder: Path, best: int = 5) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "fidelity_table.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS))
        w.writeheader()
        w.writerows(rows_out)
    head = "| " + " | ".join(COLUMNS) + " |\n|" + "---|" * len(COLUMNS) + "\n"
    body = "".join("| " + " | ".join(str(r[c]) for c in COLUMNS) + " |\n" for r in rows_out)
    legend = "\n".join(f"- {k}: {v}" for k, v in FACTS.items())
    (folder / "fidelity_table.md").write_text(head + body + "\n" + legend + "\n")
    final = {k: v[1][-1] for k, v in curves.items() if k != BASELINE}
    chosen = sorted(final, key=final.get, reverse=True)[:best]
    if "default" in curves and "default" not in chosen:
        chosen.append("default")
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in chosen:
        games, pts = curves[name]
        ax.plot(games, pts, marker="o", ms=3, label=name, lw=2.5 if name == "default" else 1.5)
    if BASELINE in curves:
        games, pts = curves[BASELINE]
        ax.plot(games, pts, "--", color="grey", label=BASELINE)
    ax.set_xlabel("training games")
    ax.set_ylabel("mean points over seeds")
    ax.set_ylim(-0.05, 2.05)
    ax.set_title("CMAC model vs Opponent(1.0), 1 player: the best readings and the default")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "fidelity_curves.png", dpi=110)
    plt.close(fig)


def run_fidelity(cfg: DictConfig) -> Path:
    rows = collect(cfg.mlflow.tracking_uri, cfg.mlflow.experiment)
    out, curves = table(rows, int(cfg.protocol.test_games), int(cfg.report.seed), int(cfg.report.bootstrap))
    folder = Path(cfg.report.dir).resolve()
    write(out, curves, folder)
    print((folder / "fidelity_table.md").read_text())
    return folder
