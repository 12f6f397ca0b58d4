"""The sweep's closing summary table (orchestration.cli.print_summary)."""

from types import SimpleNamespace

from orchestration.cli import print_summary
from orchestration.config import compose


def summary(final, gf, ga):
    return {"final_points": final, "best_goals_for": gf, "best_goals_against": ga}


def result(summaries):
    return SimpleNamespace(done=sum(len(s) for s in summaries), skipped=0, failed=0, wall_s=1.0, summaries=summaries)


def test_a_sweep_over_readings_names_each_row(capsys):
    cfgs = [compose(["reading=default", "seeds=2"]), compose(["reading=optimistic", "seeds=2"])]
    print_summary(cfgs, result([[summary(1, 2, 1), summary(0, 0, 3)], [summary(2, 5, 0), None]]))
    out = capsys.readouterr().out
    assert "reading" in out
    lines = [line for line in out.splitlines() if "cmac_model" in line]
    assert "default" in lines[0] and "0.50" in lines[0] and "1.0-2.0" in lines[0]
    assert "optimistic" in lines[1] and "1/2" in lines[1] and "2.00" in lines[1]


def test_a_plain_grid_has_no_reading_column(capsys):
    cfgs = [compose(["opponent.pr=0", "seeds=1"]), compose(["opponent.pr=1", "seeds=1"])]
    print_summary(cfgs, result([[summary(1, 0, 0)], [summary(2, 3, 1)]]))
    out = capsys.readouterr().out
    assert "reading" not in out and "protocol" not in out and "3.0-1.0" in out
