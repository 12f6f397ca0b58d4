"""Tables 1-2 of the paper (section 4, "Score differences") rebuilt from our cells: per learner
x opponent Pr the final phase's score, the best test phase's seed-mean score (the paper's
statistic) with intervals that include the choice of phase, the selection-aware held-out best
phase, the paper's value and a verdict; and the grid at a glance (``points`` tables). As rows,
markdown, HTML and CSV. The rules are declared in ``docs/statistics.md``.

Intervals come from :mod:`orchestration.statistics`; each estimate is seeded by what it is
(``(seed, "best" | "held_out", protocol, team size, learner, opponent Pr)``), so a cell's
numbers do not change when other cells are added.
"""

from __future__ import annotations

import csv
import html
from pathlib import Path

import numpy as np

import learners  # the registry only (no learner module, no numba): order, baselines, roles
from orchestration import statistics as stats
from orchestration.collect import COLUMNS, PAPER_PRS, Cell, method, paper_test_phase

TABLE_NUMBER = {1: 1, 3: 2}
#: a paper value v is matched by an interval inside [min(v / 2, v - 2), max(2 v, v + 2)] goals
MATCH_FACTOR, MATCH_FLOOR = 2.0, 2.0


def report_order(labels) -> list[str]:
    """Learner labels in the report's order: the registry's methods first (a reading's
    ``"learner [reading]"`` beside its method), then any other, by name."""
    order = learners.order()
    return sorted(labels, key=lambda x: (order.index(method(x)) if method(x) in order else len(order), x))


def best_phase(cell: Cell) -> dict:
    """The paper's statistic: the test phase with the largest seed-mean goal difference (first
    one on ties), its seed means and the final phase's mean points."""
    gf = stats.seed_mean(cell.goals_for)
    ga = stats.seed_mean(cell.goals_against)
    k = int(np.argmax(gf - ga))
    return {"games": int(cell.games[k]), "goals_for": float(gf[k]), "goals_against": float(ga[k]), "n": cell.n,
            "final_points": float(stats.seed_mean(cell.points[:, -1]))}


def outcome(gf: float, ga: float) -> str:
    """The paper's words for a score: "wins", "draws" or "loses"."""
    return "wins" if gf > ga else ("draws" if gf == ga else "loses")


def points_interval(cell: Cell, level: float = 0.95) -> tuple[float, float, float]:
    """Mean final-phase points and their Wilson score interval at ``level`` (a bounded mean in
    [0, 2])."""
    return stats.bounded_mean_interval(cell.points[:, -1], 0, 2, level)


def points_text(cell: Cell) -> str:
    mean, lo, hi = points_interval(cell)
    return f"{mean:.2f} [{lo:.2f}, {hi:.2f}]"


def versus_baseline(cell: Cell, base: Cell, level: float = 0.95) -> str:
    """Does ``cell`` beat ``base`` on final-phase points? Newcombe's interval of the difference
    of the two mean points (a closed form: the same verdict for any report seed)."""
    d, lo, hi = stats.bounded_difference_interval(cell.points[:, -1], base.points[:, -1], 0, 2, level)
    word = {1: "beats random", -1: "worse than random", 0: "not distinguishable"}[stats.direction(lo, hi)]
    return f"{word} ({d:+.2f} [{lo:+.2f}, {hi:+.2f}])"


def match_band(value: float) -> tuple[float, float]:
    """The goals that match a paper value: within a factor of 2, or 2 goals, whichever is wider."""
    return max(0.0, min(value / MATCH_FACTOR, value - MATCH_FLOOR)), max(value * MATCH_FACTOR, value + MATCH_FLOOR)


def side_verdict(paper: float, lo: float, hi: float) -> str:
    """One side of a score (goals for, or against) against the paper's: "matches" if our interval
    lies inside :func:`match_band`, "lower" / "higher" if wholly below / above it, else
    "inconclusive" (the interval is too wide to tell)."""
    b_lo, b_hi = match_band(paper)
    if b_lo <= lo and hi <= b_hi:
        return "matches"
    if hi < b_lo:
        return "lower"
    if lo > b_hi:
        return "higher"
    return "inconclusive"


def compare_with_paper(paper: tuple[float, float], best: dict, unlike: str = "") -> str:
    """The verdict of one table cell: the paper's best score against ours (the same statistic,
    :func:`orchestration.statistics.argmax_bootstrap`'s ``best``: the intervals resample the
    choice of phase). Goals for and goals against are judged apart (:func:`side_verdict`):
    "reproduced" if both match, "differs (...)" if either lies wholly outside its band, else
    "inconclusive (...)". ``unlike``: why our test phases are not shaped like the paper's; then
    only the direction of the goal difference is compared."""
    claim = outcome(*paper)
    d, dlo, dhi = best["diff"]
    ours = {1: "wins", -1: "loses", 0: None}[stats.direction(dlo, dhi)]
    head = f"paper {claim} {paper[0]:g}–{paper[1]:g}; "
    if unlike:
        direction = ("no clear direction" if ours is None and claim != "draws" else
                     "direction agrees" if ours == claim or (ours is None and claim == "draws") else
                     "direction differs")
        return head + f"ours {d:+.1f} {interval_text(dlo, dhi)}: {direction} (size not compared: {unlike})"
    sides = {"goals for": side_verdict(paper[0], *best["goals_for"][1:]),
             "goals against": side_verdict(paper[1], *best["goals_against"][1:])}
    off = [f"{k} {v}" for k, v in sides.items() if v in ("lower", "higher")]
    unsure = [k for k, v in sides.items() if v == "inconclusive"]
    verdict = ("reproduced" if not off and not unsure else f"differs ({', '.join(off)})" if off else
               f"inconclusive ({', '.join(unsure)})")
    gf, ga = best["goals_for"], best["goals_against"]
    return head + f"ours {gf[0]:.1f} {interval_text(*gf[1:])}–{ga[0]:.1f} {interval_text(*ga[1:])}: {verdict}"


def unlike_paper(cell: Cell, paper_phase: dict) -> str:
    """"" if the cell's test phases have the paper's shape, else why not."""
    if cell.shape is None:
        return "test phase shapes unknown or mixed"
    games, steps = cell.shape
    if (games, steps) == (paper_phase["test_games"], paper_phase["game_steps"]):
        return ""
    return (f"{games} test games of {steps} steps per phase, the paper "
            f"{paper_phase['test_games']} of {paper_phase['game_steps']}")


def greedy_note(label: str, cell: Cell) -> str:
    """A learner whose final test is its only greedy one (the registry's ``final_greedy``: CMAC-Q,
    whose P_max reaches 1.0 at its last training game): its last three phases' mean points beside
    its final points; "" for other learners."""
    got = learners.LEARNERS.get(method(label))
    if got is None or not got.final_greedy or cell.points.shape[1] < 2:
        return ""
    return " (last phases " + " / ".join(f"{x:.2f}" for x in stats.seed_mean(cell.points[:, -3:])) + ")"


def score_text(gf: float, ga: float) -> str:
    return f"{gf:.1f}–{ga:.1f}"


def interval_text(lo: float, hi: float) -> str:
    """``[lo, hi]`` to one decimal; an interval of no width (every resample alike: every seed
    scored the same) is printed as what it is, never as ``[x, x]``."""
    return "(all seeds alike)" if hi - lo < 0.05 else f"[{lo:.1f}, {hi:.1f}]"


def cell_scores(cell: Cell, seed: stats.Seed, n_boot: int) -> dict:
    """A cell's scores: ``final`` (the final phase's seed means), ``best`` (the paper's
    statistic with argmax-bootstrap intervals), ``held_out`` (the selection-aware best phase)."""
    best = stats.argmax_bootstrap(cell.goals_for, cell.goals_against, (*_tuple(seed), "best"), n_boot)
    held = stats.held_out_best(cell.goals_for, cell.goals_against, seed=(*_tuple(seed), "held_out"))
    return {"final": (float(cell.goals_for[:, -1].mean()), float(cell.goals_against[:, -1].mean())),
            "best": best, "best_games": int(cell.games[best["phase"]]), "held_out": held}


def _tuple(seed) -> tuple:
    return tuple(seed) if isinstance(seed, (tuple, list)) else (seed,)


def table_rows(grid: dict[tuple, Cell], protocol: str, team_size: int, reference: dict,
               seed: int = 0, n_boot: int = 10_000) -> list[dict]:
    """Rows of Table 1/2: per learner x opponent Pr the final phase's score, the best phase's
    (the paper's statistic, its intervals resampling the choice of phase), the held-out best
    phase's, the paper's value and :func:`compare_with_paper`'s verdict, final points with their
    Wilson interval, and (where the ``random`` baseline ran) :func:`versus_baseline`."""
    paper_phase = paper_test_phase()
    rows = []
    ref = reference.get(team_size, {})
    labels = report_order({k[2] for k in grid if k[0] == protocol and k[1] == team_size} | set(ref))
    prs = sorted({k[3] for k in grid if k[1] == team_size} | set(PAPER_PRS), reverse=True)
    for ln in labels:
        for pr in prs:
            cell = grid.get((protocol, team_size, ln, pr))
            base = baseline_for(grid, protocol, team_size, ln, pr)
            paper = ref.get(method(ln), {}).get(pr)
            row = {"learner": ln, "opponent_pr": pr, "seeds": cell.n if cell else 0, "final": "missing",
                   "best": "", "best_games": "", "best_interval": "", "held_out": "", "final_points": "",
                   "vs_random": "", "paper": f"{paper[0]:g}-{paper[1]:g}" if paper is not None else "",
                   "verdict": ""}
            sc = None
            if cell is not None:
                sc = cell_scores(cell, (seed, protocol, team_size, ln, pr), n_boot)
                b, h = sc["best"], sc["held_out"]
                row.update(final=score_text(*sc["final"]), best=score_text(b["goals_for"][0], b["goals_against"][0]),
                           best_games=sc["best_games"],
                           best_interval=f"{interval_text(*b['goals_for'][1:])}–{interval_text(*b['goals_against'][1:])}",
                           held_out="" if np.isnan(h["diff"]) else
                           f"{score_text(h['goals_for'], h['goals_against'])} ({h['diff']:+.1f})",
                           final_points=points_text(cell) + greedy_note(ln, cell))
                if base is not None and method(ln) not in learners.baselines():
                    row["vs_random"] = versus_baseline(cell, base)
            if paper is not None:
                row["verdict"] = (f"paper {outcome(*paper)}; ours missing" if sc is None else
                                  compare_with_paper(paper, sc["best"], unlike=unlike_paper(cell, paper_phase)))
            rows.append(row)
    return rows


TABLE_COLUMNS = ("learner", "opponent_pr", "seeds", "final", "best", "best_games", "best_interval", "held_out",
                 "paper", "verdict", "final_points", "vs_random")


def points_rows(grid: dict[tuple, Cell], protocol: str, team_size: int, reference: dict,
                seed: int = 0, n_boot: int = 10_000) -> tuple[list[dict], list[str]]:
    """The grid at a glance (one team size): a row per opponent Pr (1 first), a column per
    learner (readings side by side, in the report's order), each cell "mean final points
    [95% Wilson] / best phase's seed-mean score (held-out best goal difference)", the paper's
    best scores of Table 1/2 in the last column ("CMAC model / CMAC-Q / PIPE"). Returns (rows,
    columns)."""
    labels = report_order({k[2] for k in grid if k[0] == protocol and k[1] == team_size})
    ref = reference.get(team_size, {})
    paper_methods = [m for m in learners.order() if m in ref]
    paper_col = f"paper (Table {TABLE_NUMBER.get(team_size, team_size)}: " + " / ".join(paper_methods) + ")"
    rows = []
    for pr in sorted({k[3] for k in grid if k[1] == team_size} | set(PAPER_PRS), reverse=True):
        row = {"Pr": f"{pr:g}"}
        for ln in labels:
            cell = grid.get((protocol, team_size, ln, pr))
            if cell is None:
                row[ln] = "—"
                continue
            b = best_phase(cell)
            h = stats.held_out_best(cell.goals_for, cell.goals_against, seed=(seed, protocol, team_size, ln, pr,
                                                                               "held_out"))
            held = "" if np.isnan(h["diff"]) else f" ({h['diff']:+.1f})"
            row[ln] = f"{points_text(cell)} / {score_text(b['goals_for'], b['goals_against'])}{held}"
        row[paper_col] = " / ".join(f"{ref[m][pr][0]:g}–{ref[m][pr][1]:g}" if pr in ref[m] else "—"
                                    for m in paper_methods)
        rows.append(row)
    return rows, ["Pr", *labels, paper_col]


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
    """The baseline cell (the registry's first baseline, ``random``) that ``label`` is compared
    with (same reading, else the first)."""
    base = learners.baselines()[0]
    own = grid.get((protocol, team_size, base + label[len(method(label)):], pr))
    return own if own is not None else grid.get((protocol, team_size, base, pr))
