"""Recompute the fidelity study's points intervals and fact F1 from the published means and seed
counts: ``python docs/fidelity/refresh_intervals.py`` (from the repository root) rewrites
``docs/fidelity/fidelity_table.csv`` and ``.md`` and prints every recomputed number beside the
one it replaces. ``docs/fidelity/refresh_intervals.txt`` is its output over the table as the
percentile bootstrap had printed it (the study's first statistics); over its own output the
script changes nothing.

The study's MLflow store is not published, but nothing more is needed. A seed's final points
are 0, 1 or 2, so a cell's mean over n seeds is an integer total divided by n, and a mean
printed to two decimals gives that total back exactly for n < 100 (two totals differ by 1/n >
0.01 in the mean; the script checks that exactly one total rounds to the printed mean). The
Wilson interval of the mean and Newcombe's interval of a difference of two means depend on the
per-seed points only through these totals and n (orchestration/statistics.py), so any points
with the right total give the interval the full data gives; the script passes
``orchestration.fidelity`` such points and prints with its formatting.

Seed counts: the table's ``seeds`` column is the CMAC model's (the same against Opponent(1.0)
and Opponent(0)); the random baseline against Opponent(1.0) ran on the same seeds in every
round (docs/fidelity/study.sh: 10 seeds in rounds 1 and 2 and with 3 players, 20 more, seeds
10..29, beside each of the five confirmed readings), so its n is the row's ``seeds`` too.

F2 and F3 (thresholds on the means) and F4 (the simulator facts) use no interval; the script
checks that they come out as published and recomputes only F1.

The second part recomputes the intervals and verdicts that docs/fidelity.md quotes from the
study's other unpublished stores (round 3's study sweep, the paper protocol's ``paper_fit``
side by side), from the means and seed counts the page prints.
"""

from __future__ import annotations

import csv
import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from orchestration import statistics as stats  # noqa: E402
from orchestration.fidelity import COLUMNS, beats_random, consistent, points_cell, write_table  # noqa: E402

HERE = Path(__file__).resolve().parent
CELL = re.compile(r"(?P<mean>\d+\.\d\d)(?: \[\d+\.\d\d, \d+\.\d\d\])?$")


def total(mean: str, n: int) -> int:
    """The integer sum of n seeds' points (each 0, 1 or 2) whose mean prints as ``mean``;
    ValueError unless exactly one total does."""
    fits = [t for t in range(2 * n + 1) if f"{t / n:.2f}" == mean]
    if len(fits) != 1:
        raise ValueError(f"mean {mean} over {n} seeds: totals {fits}")
    return fits[0]


def points(t: int, n: int) -> list[int]:
    """n seeds' points (0, 1 or 2) with total ``t``: the intervals depend on nothing else."""
    wins, tie = divmod(t, 2)
    return [2] * wins + [1] * tie + [0] * (n - wins - tie)


def facts_without_f1(text: str) -> str:
    return ", ".join(f for f in text.split(", ") if f not in ("F1", "none"))


def refresh_table(folder: Path) -> list[str]:
    """Rewrite the folder's fidelity table with the recomputed intervals and F1; return the
    lines that say what changed."""
    with open(folder / "fidelity_table.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == list(COLUMNS), list(rows[0])
    lines = []
    for row in rows:
        n = int(row["seeds"])
        pts, means = {}, {}
        for tag in ("opp1", "opp0"):
            old = row[f"cmac_{tag}_points"]
            mean = CELL.match(old).group("mean")
            pts[tag] = points(total(mean, n), n)
            means[tag], row[f"cmac_{tag}_points"] = points_cell(pts[tag])
            assert row[f"cmac_{tag}_points"].startswith(mean + " "), (old, row[f"cmac_{tag}_points"])
            lines.append(f"{row['reading']:28s} cmac {tag} {mean} over {n}: total {total(mean, n)}, "
                         f"published {old} -> Wilson {row[f'cmac_{tag}_points']}")
        random_points = points(total(row["random_opp1_points"], n), n)
        d, lo, hi = stats.bounded_difference_interval(pts["opp1"], random_points, 0, 2)
        f1 = beats_random(pts["opp1"], random_points)
        new = consistent(f1, means["opp1"], means["opp0"], float(row["good_vs_still"]), float(row["good_vs_forward"]))
        if facts_without_f1(new) != facts_without_f1(row["consistent"]):
            raise ValueError(f"{row['reading']}: F2-F4 {new!r} against the published {row['consistent']!r}")
        was = "F1" in row["consistent"].split(", ")
        lines.append(f"{row['reading']:28s} F1: cmac {row['cmac_opp1_points'].split()[0]} - random "
                     f"{row['random_opp1_points']} (n {n} each) = {d:+.2f} [{lo:+.2f}, {hi:+.2f}] (Newcombe): "
                     f"{'yes' if f1 else 'not shown'}" + ("" if f1 == was else
                                                          f" (published: {'yes' if was else 'not shown'})"))
        row["consistent"] = new
    write_table(rows, folder)
    return lines


def mean_text(mean: str, n: int) -> str:
    return points_cell(points(total(mean, n), n))[1]


def difference_text(a: str, na: int, b: str, nb: int) -> str:
    d, lo, hi = stats.bounded_difference_interval(points(total(a, na), na), points(total(b, nb), nb), 0, 2)
    word = {1: "above 0", -1: "below 0", 0: "holds 0"}[stats.direction(lo, hi)]
    return f"{a} - {b} = {d:+.2f} [{lo:+.2f}, {hi:+.2f}] ({word})"


def quoted() -> list[str]:
    """docs/fidelity.md's numbers from the unpublished stores, as the page prints their means."""
    lines = ["round 3, study protocol, vs Opponent(1.0), 30 seeds each (store round3-study):"]
    round3 = {"default": "1.00", "joint": "1.87", "joint20n": "1.77", "ctx": "1.40", "pairs": "1.20"}
    for reading, mean in round3.items():
        lines.append(f"  {reading:10s} {mean_text(mean, 30)}")
    for reading in ("joint", "joint20n", "ctx", "pairs"):
        lines.append(f"  {reading} - default: {difference_text(round3[reading], 30, '1.00', 30)}")
    lines.append("paper protocol, 20 seeds each, final points against the random team's (store paper-protocol):")
    for opponent, cells, random in (("Opponent(1.0)", {"defaults": "0.95", "paper_fit": "0.90"}, "0.95"),
                                    ("Opponent(0.5)", {"defaults": "0.95", "paper_fit": "0.95"}, "0.00")):
        for reading, mean in cells.items():
            lines.append(f"  {opponent} {reading:9s} {mean_text(mean, 20)}; "
                         f"minus random {difference_text(mean, 20, random, 20)}")
    return lines


def main() -> int:
    lines = refresh_table(HERE)
    print("\n".join(lines + [""] + quoted()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
