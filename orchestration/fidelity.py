"""The fidelity study's table (docs/fidelity.md): one row per reading of the paper (``conf/reading/``).

``python launch.py stage=fidelity mlflow.experiment=fidelity report.dir=DIR`` reads the study's
MLflow runs (tag ``reading``) and writes ``fidelity_table.md/.csv`` and ``fidelity_curves.png``:

* simulator facts under the reading's rules (docs/reading.md §1.12): goals per test game of the good program
  (``opponent.pr=0``) against a team that never moves (``learner=still``), against random play
  (``learner=random``) and against a team that always goes forward (``learner=forward``); per
  game of each run's own test phase (its recorded ``protocol.test_games``, whatever protocol
  the command line names);
* the CMAC model's final-phase points (mean over seeds with its 95% Wilson score interval, a
  bounded mean in [0, 2], as the report's: docs/statistics.md) and best phase score (seed
  means) against Opponent(1.0) and Opponent(0), the random baseline's points beside them, and
  the CMAC model's goals scored per training game against Opponent(1.0);
* which of the paper's facts the reading is consistent with (see ``FACTS``); F1 is judged by
  Newcombe's interval of the difference of the two mean final points, a closed form, so no
  verdict depends on a random draw.

Both intervals depend on the per-seed points only through their sum and the number of seeds,
so a table's intervals and F1 verdicts follow from its means and the seed counts
(:func:`points_cell`, :func:`beats_random`; ``docs/fidelity/refresh_intervals.py`` recomputes a
published table from them).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from omegaconf import DictConfig

import learners  # the registry only (no learner module, no numba)
from orchestration import statistics as stats
from orchestration.collect import Cell, cells, collect
from orchestration.figures import fidelity_curves
from orchestration.tables import best_phase, markdown_table, write_csv

#: the paper's facts a reading is checked against (section 4, Table 1; docs/reading.md §1.12)
FACTS = {
    "F1": "CMAC model beats the random baseline vs Opponent(1.0): Newcombe's 95% interval of the difference of "
          "mean final points above 0",
    "F2": "CMAC model (almost) always wins vs Opponent(1.0): mean final points >= 1.5",
    "F3": "vs Opponent(0) the CMAC model mostly ties or wins: mean final points >= 0.5",
    "F4": "the good program scores >= 20 goals a game against a still team and < 1 against a forward one",
}
#: the learner whose readings the study compares, and the fact teams of F4 (registry entries;
#: the baseline is the registry's, ``random``)
STUDIED, STILL, FORWARD = "cmac_model", "still", "forward"
BASELINE = "random team (default rules)"  # the learning curves' reference line
COLUMNS = ("reading", "good_vs_still", "good_vs_random", "good_vs_forward", "cmac_opp1_points", "cmac_opp1_best",
           "random_opp1_points", "cmac_opp1_train_goals", "cmac_opp0_points", "cmac_opp0_best", "random_opp0_points",
           "seeds", "consistent")


def _goals_per_game(cell: Cell | None, against: bool) -> float:
    """Seed mean of the final phase's goals per test game, each seed divided by its own run's
    test games (NaN without the cell, or for a run that did not record them)."""
    if cell is None:
        return float("nan")
    m = cell.goals_against if against else cell.goals_for
    return float(stats.seed_mean(m[:, -1] / cell.test_games))


def points_cell(points) -> tuple[float, str]:
    """Final-phase points (float (seeds,), each 0, 1 or 2) -> their mean and the printed cell
    ``"mean [lo, hi]"`` (95% Wilson score interval)."""
    mean, lo, hi = stats.bounded_mean_interval(points, 0, 2)
    return mean, f"{mean:.2f} [{lo:.2f}, {hi:.2f}]"


def beats_random(cmac_points, random_points) -> bool:
    """Fact F1: Newcombe's 95% interval of mean(cmac_points) - mean(random_points) (final-phase
    points, float (seeds,) each) lies above 0."""
    _, lo, _ = stats.bounded_difference_interval(cmac_points, random_points, 0, 2)
    return lo > 0


def consistent(f1: bool, opp1_mean: float, opp0_mean: float, good_vs_still: float, good_vs_forward: float) -> str:
    """The ``consistent`` column: the facts (``FACTS``) that hold, ``"F1, F3, F4"`` say, or
    ``"none"``. ``f1``: :func:`beats_random`'s verdict; the means: the CMAC model's mean final
    points vs Opponent(1.0) and Opponent(0); the goals: the good program's per test game."""
    ok = [name for name, holds in (("F1", f1), ("F2", opp1_mean >= 1.5), ("F3", opp0_mean >= 0.5),
                                   ("F4", good_vs_still >= 20 and good_vs_forward < 1)) if holds]
    return ", ".join(ok) if ok else "none"


def table(rows: list[dict]) -> tuple[list[dict], dict]:
    """One dict per reading and team size (COLUMNS; 3-player rows are labelled "reading [3 players]")
    and the 1-player learning curves (reading -> (games int (phases,), mean points float (phases,))).

    ``rows``: :func:`orchestration.collect.collect`'s (``test_games``: the run's test games per
    phase). Intervals: :func:`points_cell` and :func:`beats_random` (closed forms, no
    resampling). Raises ValueError (one line)
    if a reading's runs are of more than one protocol (a row compares readings, not protocols)."""
    by_reading: dict[tuple[int, str], list[dict]] = defaultdict(list)
    for r in rows:
        by_reading[(r["team_size"], r["reading"])].append(r)
    for (ts, reading), group in by_reading.items():
        protocols = sorted({r["protocol"] for r in group})
        if len(protocols) > 1:
            raise ValueError(f"mlflow.experiment: reading {reading!r} ({ts} player(s)) has runs of protocols "
                             f"{', '.join(protocols)}; the fidelity table needs one (one experiment per protocol)")
    out, curves, baseline = [], {}, learners.baselines()[0]
    for ts, reading in sorted(by_reading, key=lambda x: (x[0], x[1] != "default", x[1])):
        group = by_reading[(ts, reading)]
        grid = {(k[2], k[3]): v for k, v in cells(group).items()}
        train = defaultdict(list)
        for r in group:
            if r["learner"] == STUDIED and r["opponent_pr"] == 1.0:
                train[r["run_id"]] = r["train_goals_for_mean"]
        label = reading if ts == 1 else f"{reading} [{ts} players]"
        row = {"reading": label,
               "good_vs_still": _goals_per_game(grid.get((STILL, 0.0)), True),
               "good_vs_random": _goals_per_game(grid.get((baseline, 0.0)), True),
               "good_vs_forward": _goals_per_game(grid.get((FORWARD, 0.0)), True)}
        checks = {}
        for pr, tag in ((1.0, "opp1"), (0.0, "opp0")):
            cm, rnd = grid.get((STUDIED, pr)), grid.get((baseline, pr))
            if cm is not None:
                mean, row[f"cmac_{tag}_points"] = points_cell(cm.points[:, -1])
                b = best_phase(cm)
                row[f"cmac_{tag}_best"] = f"{b['goals_for']:.1f}-{b['goals_against']:.1f}"
                row["seeds"] = cm.n
                checks[f"{tag}_mean"] = mean
                if pr == 1.0 and ts == 1:  # the figure is the 1-player study's
                    curves[reading] = (cm.games, stats.seed_mean(cm.points))
            if rnd is not None and pr == 1.0 and ts == 1 and reading == "default":
                curves[BASELINE] = (rnd.games, stats.seed_mean(rnd.points))
            if rnd is not None:
                row[f"random_{tag}_points"] = f"{stats.seed_mean(rnd.points[:, -1]):.2f}"
            if cm is not None and rnd is not None and pr == 1.0:
                checks["F1"] = beats_random(cm.points[:, -1], rnd.points[:, -1])
        row["cmac_opp1_train_goals"] = f"{stats.seed_mean(list(train.values())):.2f}" if train else ""
        row["consistent"] = consistent(checks.get("F1", False), checks.get("opp1_mean", 0), checks.get("opp0_mean", 0),
                                       row["good_vs_still"], row["good_vs_forward"])
        for c in COLUMNS:
            v = row.get(c, "")
            row[c] = f"{v:.1f}" if isinstance(v, float) else v
        out.append(row)
    return out, curves


def write_table(rows_out: list[dict], folder: Path) -> None:
    """``fidelity_table.md/.csv`` (the rows, and the facts' legend under the markdown table)
    into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    write_csv(rows_out, folder / "fidelity_table.csv", COLUMNS)
    legend = "\n".join(f"- {k}: {v}" for k, v in FACTS.items())
    (folder / "fidelity_table.md").write_text(markdown_table(rows_out, COLUMNS) + "\n" + legend + "\n")


def write(rows_out: list[dict], curves: dict, folder: Path, best: int = 5) -> None:
    """``fidelity_table.md/.csv`` and ``fidelity_curves.png`` (the ``best`` readings by final
    points, and the default) into ``folder``."""
    write_table(rows_out, folder)
    final = {k: v[1][-1] for k, v in curves.items() if k != BASELINE}
    chosen = sorted(final, key=final.get, reverse=True)[:best]
    if "default" in curves and "default" not in chosen:
        chosen.append("default")
    fidelity_curves(curves, chosen, BASELINE, folder / "fidelity_curves.png")


def run_fidelity(cfg: DictConfig) -> Path:
    """The stage: the experiment's runs -> the table and the figure in ``report.dir``. The
    command line's ``protocol`` plays no part (each run's own recorded protocol counts)."""
    rows = collect(cfg.mlflow.tracking_uri, cfg.mlflow.experiment)
    out, curves = table(rows)
    folder = Path(cfg.report.dir).resolve()
    write(out, curves, folder)
    print((folder / "fidelity_table.md").read_text())
    return folder
