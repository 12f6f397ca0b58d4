"""The PIPE study's table (docs/fidelity.md, round 4) from its results CSV, and the declared
rule applied to it.

Per reading of learner=pipe in the file: the mean final-phase points over the opponents in it
(each opponent weighing the same) with the stratified score interval of docs/statistics.md
(per-opponent Wilson intervals combined by MOVER:
:func:`orchestration.statistics.stratified_mean_interval`), its difference to the default
reading on the same seeds (:func:`orchestration.statistics.stratified_difference_interval`),
each opponent's mean final points and best phase (the paper's statistic: seed-mean goals for
and against at the phase of largest seed-mean difference), and the settings the reading changes
(its ``conf/reading/<name>.yaml``, leaves under ``learner``). The rule (declared in
docs/fidelity.md before the runs): the highest mean among the readings whose difference has an
interval above 0 and a point difference of at least +0.25; within 0.05 points of it the one that
changes fewer settings; of equals still, the one that keeps the default's softmax (a parameter
of it changed, not its form).

    python docs/fidelity/pipe_study.py docs/fidelity/pipe_study.csv > docs/fidelity/pipe_study.md
    python docs/fidelity/pipe_study.py docs/paper/results.csv pipe_beta10_eps100 > docs/fidelity/pipe_paper.md
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml

from orchestration import statistics as stats
from orchestration import tables
from orchestration.collect import cells, read_results

READINGS = Path(__file__).resolve().parents[2] / "conf" / "reading"
MARGIN = 0.25  # points the winner must gain over the default
NEAR = 0.05  # within this of the highest, the smaller departure wins
#: the winner's neighbours, run for its sensitivity: shown, never candidates
SENSITIVITY = frozenset({"pipe_beta5", "pipe_beta30", "pipe_beta5_eps100", "pipe_beta30_eps100",
                         "pipe_beta10_eps10", "pipe_beta10_eps1000"})
TIE = 1e-9  # means this close are equal (20 seeds a cell: means are multiples of 1/40)
#: the PIPE settings that change the mapping's form (not a parameter of the softmax)
FORM_CHANGES = frozenset({"action", "greediness"})


def learner_settings(reading: str) -> dict:
    """The ``learner`` overrides of ``conf/reading/<reading>.yaml`` (none for the default)."""
    data = yaml.safe_load((READINGS / f"{reading}.yaml").read_text()) or {}
    return data.get("learner") or {}


def changed_settings(reading: str) -> int:
    """Leaves under ``learner`` in ``conf/reading/<reading>.yaml`` (0 for the default)."""
    def leaves(node) -> int:
        return sum(leaves(v) for v in node.values()) if isinstance(node, dict) else 1

    return leaves(learner_settings(reading))


def changes_form(reading: str) -> bool:
    """Does ``reading`` change the output mapping's form (argmax, a greediness tree), not only a
    parameter of the default's softmax?"""
    return not FORM_CHANGES.isdisjoint(learner_settings(reading))


def finals(rows: list[dict], reading: str, team_size: int | None = None) -> dict[float, object]:
    """Opponent Pr -> the PIPE cell of ``reading`` (of ``team_size``; None: the file's one team
    size, and one protocol)."""
    grid = cells([r for r in rows if r["reading"] == reading and r["learner"] == "pipe"
                  and team_size in (None, r["team_size"])])
    keys = {(p, ts) for p, ts, _, _ in grid}
    if len(keys) != 1:
        raise ValueError(f"reading {reading!r}: one protocol and team size expected, found {sorted(keys)}")
    return {pr: cell for (_, _, _, pr), cell in grid.items()}


def study_rows(rows: list[dict]) -> tuple[list[dict], str]:
    """The table's rows (one per reading, the default first, then by mean, highest first) and
    the rule's verdict in words."""
    default = finals(rows, "default")
    prs = sorted(default, reverse=True)
    base = [default[pr].points[:, -1] for pr in prs]
    out = []
    for reading in sorted({r["reading"] for r in rows if r["learner"] == "pipe"}):
        cell = finals(rows, reading)
        if sorted(cell, reverse=True) != prs or any(cell[pr].seeds != default[pr].seeds for pr in prs):
            raise ValueError(f"reading {reading!r}: not the default's opponents and seeds")
        strata = [cell[pr].points[:, -1] for pr in prs]
        mean, lo, hi = stats.stratified_mean_interval(strata, 0, 2)
        d, dlo, dhi = stats.stratified_difference_interval(strata, base, 0, 2)
        row = {"reading": reading, "settings": changed_settings(reading), "mean": mean, "lo": lo, "hi": hi,
               "diff": d, "dlo": dlo, "dhi": dhi,
               "qualifies": reading != "default" and reading not in SENSITIVITY and dlo > 0 and d >= MARGIN}
        for pr in prs:
            b = tables.best_phase(cell[pr])
            row[f"Pr {pr:g}"] = (f"{tables.points_text(cell[pr])} / "
                                 f"{tables.score_text(b['goals_for'], b['goals_against'])}")
        out.append(row)
    out.sort(key=lambda r: (r["reading"] != "default", -r["mean"], r["reading"]))
    qualified = [r for r in out if r["qualifies"]]
    if not qualified:
        return out, (f"No reading qualifies (difference to the default with an interval above 0 and at least "
                     f"+{MARGIN:.2f} points): the default stays alone.")
    top = max(r["mean"] for r in qualified)
    near = [r for r in qualified if r["mean"] >= top - NEAR - TIE]
    fewest = min(r["settings"] for r in near)
    near = [r for r in near if r["settings"] == fewest]
    best = max(r["mean"] for r in near)
    tied = [r for r in near if r["mean"] >= best - TIE]
    # a tie the counts leave: a parameter of the default's softmax before a change of its form
    win = min(tied, key=lambda r: (changes_form(r["reading"]), r["reading"]))
    others = ", ".join(f"`{r['reading']}`" for r in tied if r is not win)
    tie = f"; tied with {others}, the departure that keeps the default's softmax wins" if others else ""
    return out, (f"The winner by the declared rule: `{win['reading']}` ({win['mean']:.2f} mean final points, "
                 f"{win['diff']:+.2f} [{win['dlo']:+.2f}, {win['dhi']:+.2f}] over the default; "
                 f"{len(qualified)} of {sum(r['reading'] not in SENSITIVITY for r in out) - 1} candidates qualify{tie}).")


def markdown(rows: list[dict], verdict: str, n_seeds: int) -> str:
    prs = [k for k in rows[0] if k.startswith("Pr ")]
    head = (["reading", "settings changed", "mean final points [95% stratified]", "minus the default [95%]"]
            + [f"{p}: points / best phase" for p in prs])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        diff = "" if r["reading"] == "default" else f"{r['diff']:+.2f} [{r['dlo']:+.2f}, {r['dhi']:+.2f}]"
        name = f"**`{r['reading']}`**" if r["qualifies"] else f"`{r['reading']}`"
        name += " (sensitivity)" if r["reading"] in SENSITIVITY else ""
        lines.append("| " + " | ".join([name, str(r["settings"]), f"{r['mean']:.2f} [{r['lo']:.2f}, {r['hi']:.2f}]",
                                        diff] + [r[p] for p in prs]) + " |")
    return (f"PIPE, {n_seeds} seeds per opponent; points: mean final-phase points [95% interval]; best phase:"
            " seed-mean goals for–against per test phase; bold: qualifies under the rule; (sensitivity): the"
            " winner's neighbours, not candidates.\n\n"
            + "\n".join(lines) + "\n\n" + verdict + "\n")


#: the opponent sets the paper-protocol comparison reports (each opponent weighing the same)
VERSUS = (((1.0,), "Pr 1"), ((0.75,), "Pr 0.75"), ((0.0, 0.25, 0.5, 0.75), "Pr 0-0.75"),
          ((0.0, 0.25, 0.5, 0.75, 1.0), "all five"))


def versus_default(rows: list[dict], reading: str) -> str:
    """A markdown table: PIPE under ``reading`` minus PIPE under the default on the grid of
    ``rows`` (the paper's protocol, both team sizes), mean final points over each opponent set
    of :data:`VERSUS` with the stratified difference interval, and for one opponent each
    reading's best phase (seed-mean goals for–against, the paper's statistic)."""
    lines = ["| team | opponents | " + f"`{reading}` | default | difference [95% stratified] | best phase: "
             f"`{reading}` / default |", "|---|---|---|---|---|---|"]
    for ts in sorted({r["team_size"] for r in rows}):
        grid = {name: finals(rows, name, ts) for name in (reading, "default")}
        for prs, label in VERSUS:
            if not all(pr in grid[reading] and pr in grid["default"] for pr in prs):
                continue  # an opponent set the file does not cover
            a, b = ([grid[name][pr].points[:, -1] for pr in prs] for name in (reading, "default"))
            d, lo, hi = stats.stratified_difference_interval(a, b, 0, 2)
            ma, mb = stats.stratified_mean_interval(a, 0, 2)[0], stats.stratified_mean_interval(b, 0, 2)[0]
            phases = (" / ".join(tables.score_text(x["goals_for"], x["goals_against"])
                                 for x in (tables.best_phase(grid[n][prs[0]]) for n in (reading, "default")))
                      if len(prs) == 1 else "")
            lines.append(f"| {ts} | {label} | {ma:.2f} | {mb:.2f} | {d:+.2f} [{lo:+.2f}, {hi:+.2f}] | {phases} |")
    return "\n".join(lines) + "\n"


def main(path: str, versus: str | None = None) -> None:
    """The study table of ``path`` and the rule's verdict, or with ``versus`` (a reading) that
    reading's PIPE against the default's on the grid of ``path``."""
    rows = read_results(path)
    if versus:
        sys.stdout.write(f"PIPE, mean final-phase points, `{versus}` against the default reading, seeds "
                         f"{min(r['seed'] for r in rows)}-{max(r['seed'] for r in rows)}:\n\n" + versus_default(rows, versus))
        return
    table, verdict = study_rows(rows)
    n = len({r["seed"] for r in rows})
    sys.stdout.write(markdown(table, verdict, n))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else None)
