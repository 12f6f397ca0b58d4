"""Tables 1-2 of the paper (section 4) rebuilt from our cells: per learner x opponent Pr the
best test phase's seed-mean score, the paper's value and a verdict, as rows and as markdown,
HTML and CSV (SPEC section 5, "Report").

Intervals come from :mod:`orchestration.statistics`; each estimate is seeded by what it is
(``(seed, "verdict" | "vs_random", protocol, team size, learner, opponent Pr)``).
"""

from __future__ import annotations

import csv
import html
from pathlib import Path

import numpy as np

from orchestration import statistics as stats
from orchestration.collect import BASELINES, COLUMNS, LEARNER_ORDER, PAPER_PRS, Cell, method, paper_test_phase

TABLE_NUMBER = {1: 1, 3: 2}


def report_order(learners) -> list[str]:
    """Learner labels in the report's order: the registry's methods first (a reading's
    ``"learner [reading]"`` beside its method), then any other, by name."""
    return sorted(learners, key=lambda x: (LEARNER_ORDER.index(method(x)) if method(x) in LEARNER_ORDER else 99, x))


def best_phase(cell: Cell) -> dict:
    """The test phase with the largest seed-mean goal difference (first one on ties)."""
    gf = stats.seed_mean(cell.goals_for)
    ga = stats.seed_mean(cell.goals_against)
    k = int(np.argmax(gf - ga))
    return {"games": int(cell.games[k]), "goals_for": float(gf[k]), "goals_against": float(ga[k]), "n": cell.n,
            "final_points": float(stats.seed_mean(cell.points[:, -1]))}


def outcome(gf: float, ga: float) -> str:
    """The paper's words for a score: "wins", "draws" or "loses"."""
    return "wins" if gf > ga else ("draws" if gf == ga else "loses")


def versus_baseline(cell: Cell, base: Cell, seed: stats.Seed, n_boot: int, level: float = 0.95) -> str:
    """Does ``cell`` beat ``base`` on final-phase points with ``level`` confidence?

    :func:`orchestration.statistics.difference_interval` of the seed means, seeded by ``seed``."""
    _, lo, hi = stats.difference_interval(cell.points[:, -1], base.points[:, -1], seed, n_boot, level)
    return {1: "beats random", -1: "worse than random", 0: "not distinguishable"}[stats.direction(lo, hi)]


def compare_with_paper(paper: tuple[float, float], diffs: np.ndarray, seed: stats.Seed, n_boot: int,
                       level: float = 0.95, unlike: str = "") -> str:
    """The verdict of one table cell: does our best phase agree with the paper's best score?

    ``paper``: the paper's (goals for, goals against); ``diffs``: float (seeds,), each seed's
    goal difference at our best phase; [lo, hi] the ``level`` percentile-bootstrap interval of
    their mean (:func:`orchestration.statistics.interval`, seeded by ``seed``). "consistent": the paper's goal difference lies in [lo, hi] (weak evidence with
    few seeds: the interval is wide); "direction agrees, size differs": it does not, but
    [lo, hi] lies wholly on the paper's side of 0 (+83 against our +2.6 [+2.0, +3.0] is not a
    reproduction); "no clear direction, size differs": [lo, hi] holds 0 but not the paper's
    difference; "differs": [lo, hi] lies wholly on the other side. ``unlike``: why our test
    phases are not shaped like the paper's; then only the direction is compared ("direction
    agrees", "no clear direction", "direction differs")."""
    claim = outcome(*paper)
    paper_diff = float(paper[0]) - float(paper[1])
    mean, lo, hi = (float(x) for x in stats.interval(diffs, seed, n_boot, level))
    ours = {1: "wins", -1: "loses", 0: None}[stats.direction(lo, hi)]  # None: the interval holds 0
    if unlike:
        direction = ("no clear direction" if ours is None and claim != "draws" else
                     "direction agrees" if ours == claim or (ours is None and claim == "draws") else
                     "direction differs")
        verdict = f"{direction} (size not compared: {unlike})"
    elif lo <= paper_diff <= hi:
        verdict = "consistent"
    elif ours == claim:
        verdict = "direction agrees, size differs"
    elif ours is None:
        verdict = "no clear direction, size differs"
    else:
        verdict = "differs"
    return f"paper {claim} by {paper_diff:+g}; ours {mean:+.1f} [{lo:+.1f}, {hi:+.1f}]: {verdict}"


def unlike_paper(cell: Cell, paper_phase: dict) -> str:
    """"" if the cell's test phases have the paper's shape, else why not."""
    if cell.shape is None:
        return "test phase shapes unknown or mixed"
    games, steps = cell.shape
    if (games, steps) == (paper_phase["test_games"], paper_phase["game_steps"]):
        return ""
    return (f"{games} test games of {steps} steps per phase, the paper "
            f"{paper_phase['test_games']} of {paper_phase['game_steps']}")


def table_rows(grid: dict[tuple, Cell], protocol: str, team_size: int, reference: dict,
               seed: int = 0, n_boot: int = 1000) -> list[dict]:
    """Rows of Table 1/2: per learner x opponent Pr the best seed-mean score, the paper's value,
    whether it agrees with the paper's (:func:`compare_with_paper`), final points, and (where the
    ``random`` baseline ran) whether the learner beats it with 95% confidence. Each interval is
    seeded by ``seed`` and the cell it is about."""
    paper_phase = paper_test_phase()
    rows = []
    ref = reference.get(team_size, {})
    learners = report_order({k[2] for k in grid if k[0] == protocol and k[1] == team_size} | set(ref))
    prs = sorted({k[3] for k in grid if k[1] == team_size} | set(PAPER_PRS), reverse=True)
    for ln in learners:
        for pr in prs:
            cell = grid.get((protocol, team_size, ln, pr))
            base = baseline_for(grid, protocol, team_size, ln, pr)
            paper = ref.get(method(ln), {}).get(pr)
            row = {"learner": ln, "opponent_pr": pr, "seeds": cell.n if cell else 0, "ours": "missing",
                   "best_games": "", "goals_for": "", "goals_against": "", "final_points": "", "vs_random": "",
                   "paper": f"{paper[0]:g}-{paper[1]:g}" if paper is not None else "", "verdict": ""}
            diffs = None
            if cell is not None:
                b = best_phase(cell)
                k = int(np.flatnonzero(cell.games == b["games"])[0])
                diffs = cell.goals_for[:, k] - cell.goals_against[:, k]
                row.update(ours=f"{b['goals_for']:.1f}-{b['goals_against']:.1f}", best_games=b["games"],
                           goals_for=b["goals_for"], goals_against=b["goals_against"],
                           final_points=round(b["final_points"], 3))
                if base is not None and method(ln) not in BASELINES:
                    row["vs_random"] = versus_baseline(cell, base, (seed, "vs_random", protocol, team_size, ln, pr),
                                                       n_boot)
            if paper is not None:
                row["verdict"] = (f"paper {outcome(*paper)}; ours missing" if diffs is None else
                                  compare_with_paper(paper, diffs, (seed, "verdict", protocol, team_size, ln, pr),
                                                     n_boot, unlike=unlike_paper(cell, paper_phase)))
            rows.append(row)
    return rows


TABLE_COLUMNS = ("learner", "opponent_pr", "seeds", "ours", "best_games", "paper", "verdict", "final_points", "vs_random")


def points_rows(grid: dict[tuple, Cell], protocol: str, team_size: int, reference: dict,
                seed: int = 0, n_boot: int = 1000) -> tuple[list[dict], list[str]]:
    """The grid at a glance (one team size): a row per opponent Pr (1 first), a column per
    learner (readings side by side, in the report's order), each cell "mean final points
    [95% bootstrap] (seeds) / best phase's seed-mean score" and the paper's best scores of
    Table 1/2 in the last column ("CMAC model / CMAC-Q / PIPE"). Returns (rows, columns).

    Each interval (:func:`orchestration.statistics.interval` of the final phase's points) is
    seeded by ``seed`` and the cell, ``(seed, "final_points", protocol, team size, learner, Pr)``."""
    learners = report_order({k[2] for k in grid if k[0] == protocol and k[1] == team_size})
    ref = reference.get(team_size, {})
    paper_methods = [m for m in LEARNER_ORDER if m in ref]
    paper_col = f"paper (Table {TABLE_NUMBER.get(team_size, team_size)}: " + " / ".join(paper_methods) + ")"
    rows = []
    for pr in sorted({k[3] for k in grid if k[1] == team_size} | set(PAPER_PRS), reverse=True):
        row = {"Pr": f"{pr:g}"}
        for ln in learners:
            cell = grid.get((protocol, team_size, ln, pr))
            if cell is None:
                row[ln] = "—"
                continue
            mean, lo, hi = (float(x) for x in stats.interval(cell.points[:, -1], (seed, "final_points", protocol,
                                                                                   team_size, ln, pr), n_boot))
            b = best_phase(cell)
            row[ln] = f"{mean:.2f} [{lo:.2f}, {hi:.2f}] ({cell.n}) / {b['goals_for']:.1f}–{b['goals_against']:.1f}"
        row[paper_col] = " / ".join(f"{ref[m][pr][0]:g}–{ref[m][pr][1]:g}" if pr in ref[m] else "—"
                                    for m in paper_methods)
        rows.append(row)
    return rows, ["Pr", *learners, paper_col]


def markdown_table(rows: list[dict], columns=TABLE_COLUMNS) -> str:
    """``rows`` (dicts) as a markdown table of ``columns`` (a missing key: empty)."""
    head = "| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n"
    return head + "".join("| " + " | ".join(str(r.get(c, "")) for c in columns) + " |\n" for r in rows)


def html_table(rows: list[dict], columns=TABLE_COLUMNS) -> str:
    """``rows`` (dicts) as an HTML table of ``columns``, escaped."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(r.get(c, '')))}</td>" for c in columns) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def write_csv(rows: list[dict], path: Path, columns=COLUMNS) -> None:
    """``rows`` (dicts) as CSV with a header of ``columns`` (other keys left out)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def baseline_for(grid: dict, protocol: str, team_size: int, label: str, pr: float):
    """The random baseline cell that ``label`` is compared with (same reading, else the first)."""
    own = grid.get((protocol, team_size, "random" + label[len(method(label)):], pr))
    return own if own is not None else grid.get((protocol, team_size, "random", pr))
