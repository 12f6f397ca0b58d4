"""The published grid (docs/paper/) is what its data makes: every table, points table and claim
rebuilt from docs/paper/results.csv equals the published file, and no verdict depends on the
bootstrap's seed."""

import filecmp
from pathlib import Path

import pytest

from orchestration import claims
from orchestration.collect import cells, load_reference, read_results, side_by_side
from orchestration.config import compose
from orchestration.report import run_report
from orchestration.tables import table_rows

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "docs" / "paper"
#: the readings docs/grid.sh builds the published report with, in its order
READINGS = ["default", "joint", "pipe_beta10_eps100"]


@pytest.mark.slow
def test_docs_paper_is_rebuilt_from_its_csv(tmp_path):
    out = run_report(compose(["stage=report", f"report.results={PAPER / 'results.csv'}",
                              f"report.reading=[{','.join(READINGS)}]", f"report.dir={tmp_path / 'paper'}"]))
    data = sorted(p.name for p in PAPER.iterdir() if p.suffix in (".md", ".csv") and p.name != "results.csv")
    assert {"claims.md", "claims.csv", "headline.md", "verdicts.md", "table1.md", "table2.md", "points1.md", "points3.md"} <= set(data)
    assert f'"report.reading=[{",".join(READINGS)}]"' in (REPO / "docs" / "grid.sh").read_text()
    match, mismatch, errors = filecmp.cmpfiles(PAPER, out, data, shallow=False)
    assert mismatch == [] and errors == [], f"rebuild docs/paper (docs/results.md gives the command): {mismatch}"


@pytest.mark.slow
def test_no_verdict_depends_on_the_bootstrap_seed():
    """Another report seed moves the bootstrap intervals' ends a little; with 10,000 resamples
    (the default) every verdict of the published grid, and every family-wise verdict, stays the
    same word."""
    rows = side_by_side(read_results(PAPER / "results.csv"), READINGS)
    grid = cells(rows)
    reference = load_reference()

    def verdicts(seed):
        tables = [r["verdict"].rsplit(": ", 1)[-1] for ts in (1, 3)
                  for r in table_rows(grid, "paper", ts, reference, seed, 10_000)]
        said = [(r["verdict"], r["familywise"]) for r in claims.judge(rows, READINGS, seed, 10_000)]
        return tables, said

    assert verdicts(0) == verdicts(1)
