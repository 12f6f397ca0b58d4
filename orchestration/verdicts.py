"""The claims' verdicts written out (:func:`orchestration.claims.judge`'s rows): ``claims.csv``
(a row per claim and reading), ``claims.md`` (the counts, the headline, then every claim),
``headline.md`` and ``verdicts.md`` (how many rows say each verdict)."""

from __future__ import annotations

import csv
from collections import Counter
from pathlib import Path

from orchestration.claims import CLAIM_COLUMNS, family_level


def pivot(rows: list[dict], headline_only: bool = False) -> tuple[list[str], list[tuple[dict, dict]]]:
    """The claims' rows (one per claim and reading) as a table: the readings in order of
    appearance, and per claim (its first row, {reading: row})."""
    readings = list(dict.fromkeys(r["reading"] for r in rows))
    by_id: dict[str, dict[str, dict]] = {}
    for r in rows:
        if r["headline"] or not headline_only:
            by_id.setdefault(r["id"], {})[r["reading"]] = r
    return readings, [(next(iter(per.values())), per) for per in by_id.values()]


def both_verdicts(r: dict) -> str:
    """"yes (family-wise: not shown)", or the one word where both agree."""
    return r["verdict"] if r["familywise"] == r["verdict"] else f"{r['verdict']} (family-wise: {r['familywise']})"


def markdown(rows: list[dict]) -> str:
    """The claims as a markdown table: a row per claim, a verdict column per reading (the
    family-wise verdict beside it where it differs, the numbers under it)."""
    readings, table = pivot(rows)
    cols = ["claim (paper, section)", "team", "judged by", *readings]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for first, per in table:
        cells_ = [f"{first['id']}: {first['cite']}", str(first["team_size"]), first["rule"]]
        for reading in readings:
            r = per.get(reading)
            cells_.append("—" if r is None else f"**{both_verdicts(r)}**: {r['numbers']}")
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells_) + " |")
    return "\n".join(lines) + "\n"


def headline_markdown(rows: list[dict]) -> str:
    """The headline claims, one short line each: the claim and per reading its verdict at 95%
    and its family-wise verdict."""
    readings, table = pivot(rows, headline_only=True)
    lines = ["| the paper says | team | " + " | ".join(f"`{x}` | `{x}` family-wise" for x in readings) + " |",
             "|---|---|" + "---|---|" * len(readings)]
    for first, per in table:
        lines.append(f"| {first['cite']} | {first['team_size']} | "
                     + " | ".join(f"{per[x]['verdict']} | {per[x]['familywise']}" if x in per else "— | —"
                                  for x in readings) + " |")
    return "\n".join(lines) + "\n"


VERDICTS = ("yes", "no", "not shown", "n/a")


def verdict_counts_markdown(rows: list[dict]) -> str:
    """Per reading, how many claim rows say each verdict, at 95% and family-wise, and the size
    and level of the family."""
    m, level = family_level(rows)
    lines = [f"The family: {m} rows decided by an interval, each at level 1 − 0.05/{m} = {level:.5f} (Bonferroni).",
             "", "| reading | verdicts | rows | " + " | ".join(VERDICTS) + " |", "|---|---|---|" + "---|" * len(VERDICTS)]
    for reading in dict.fromkeys(r["reading"] for r in rows):
        mine = [r for r in rows if r["reading"] == reading]
        for key, label in (("verdict", "at 95%"), ("familywise", "family-wise")):
            n = Counter(r[key] for r in mine)
            lines.append(f"| `{reading}` | {label} | {len(mine)} | " + " | ".join(str(n[v]) for v in VERDICTS) + " |")
    return "\n".join(lines) + "\n"


def write(rows: list[dict], out: Path, suffix: str = "") -> None:
    """``claims{suffix}.csv`` (a row per claim and reading), ``claims{suffix}.md`` (headline,
    then every claim), ``headline{suffix}.md`` and ``verdicts{suffix}.md`` (the counts) into
    ``out``."""
    with open(out / f"claims{suffix}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(CLAIM_COLUMNS), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    (out / f"headline{suffix}.md").write_text(headline_markdown(rows))
    (out / f"verdicts{suffix}.md").write_text(verdict_counts_markdown(rows))
    (out / f"claims{suffix}.md").write_text(
        "# The paper's claims, judged from the grid\n\n"
        "Each claim in the paper's words (each source quoted as written), the rule that judges it (declared in "
        "docs/statistics.md), and per reading the verdict with the numbers it rests on: points are mean "
        "final-phase points [95% Wilson score interval] (wins, ties, losses of the seeds' final tests); a mean "
        "over several opponents is the mean of the opponents' means with the stratified score interval (each "
        "opponent's Wilson interval, combined by MOVER); a difference of two cells carries Newcombe's interval; "
        "shares carry Wilson's. `yes` / `no`: the intervals decide; `not shown`: they cannot tell at 95%; "
        "`n/a`: cells missing. Where the family-wise verdict (every interval-decided row of the table at "
        "Bonferroni's level) differs, it is given in brackets.\n\n"
        "## Verdicts\n\n" + verdict_counts_markdown(rows) + "\n## Headline\n\n" + headline_markdown(rows)
        + "\n## Every claim\n\n" + markdown(rows))
