"""The report stage on a synthetic MLflow experiment with known numbers (every figure below
computed by hand from SYNTH)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mlflow.entities import Metric, Param
from mlflow.tracking import MlflowClient

from orchestration.config import compose
from orchestration.collect import cells, collect
from orchestration.report import build, run_report
from orchestration.tables import best_phase, compare_with_paper, match_band, side_verdict

REPO = Path(__file__).resolve().parents[2]

# (learner, pr, seed) -> [(games, goals for, goals against), ...]
SYNTH = {
    ("cmac_model", 1.0, 0): [(10, 4, 2), (20, 9, 1)],
    ("cmac_model", 1.0, 1): [(10, 0, 3), (20, 5, 5)],
    ("cmac_model", 0.0, 0): [(10, 0, 30), (20, 1, 10)],
    ("pipe", 1.0, 0): [(50, 2, 2), (100, 7, 0)],
    ("pipe", 1.0, 1): [(50, 1, 0), (100, 3, 4)],
    ("pipe", 1.0, 2): [(50, 0, 6), (100, 2, 2)],
    ("random", 1.0, 0): [(10, 0, 2), (20, 0, 3)],
    ("random", 1.0, 1): [(10, 1, 2), (20, 0, 1)],
    ("random", 1.0, 2): [(10, 0, 0), (20, 0, 4)],
}


def write_synthetic(uri, experiment="synthetic"):
    c = MlflowClient(uri)
    exp = c.create_experiment(experiment)
    for (learner, pr, seed), phases in SYNTH.items():
        run = c.create_run(exp, tags={"kind": "trial", "learner": learner, "opponent_pr": f"{pr:g}", "team_size": "1",
                                      "seed": str(seed), "protocol": "paper", "trial_key": f"{learner}{pr}{seed}"})
        # the paper's test phase (20 games of 5000 steps), but pipe's runs play 10 per phase
        c.log_batch(run.info.run_id, params=[Param("protocol.test_games", "10" if learner == "pipe" else "20"),
                                             Param("protocol.t_end", "None"), Param("sim.t_end", "5000")])
        ms = []
        for games, gf, ga in phases:
            pts = 2 if gf > ga else (1 if gf == ga else 0)
            ms += [Metric("test_points", pts, 0, games), Metric("test_goals_for", gf, 0, games),
                   Metric("test_goals_against", ga, 0, games)]
        c.log_batch(run.info.run_id, metrics=ms)
        c.set_terminated(run.info.run_id, "FINISHED")
    # an unfinished trial is ignored
    run = c.create_run(exp, tags={"kind": "trial", "learner": "cmac_model", "opponent_pr": "1", "team_size": "1",
                                  "seed": "7", "protocol": "paper"})
    c.log_batch(run.info.run_id, metrics=[Metric("test_points", 2, 0, 10)])
    return experiment


def test_collect_and_hand_computed_means(mlflow_uri):
    rows = collect(mlflow_uri, write_synthetic(mlflow_uri))
    assert len(rows) == sum(len(v) for v in SYNTH.values())
    grid = cells(rows)
    cm = grid[("paper", 1, "cmac_model", 1.0)]
    assert cm.seeds == [0, 1]
    np.testing.assert_array_equal(cm.points, [[2, 2], [0, 1]])
    # seed means: phase 10: 2.0-2.5 (diff -0.5); phase 20: 7.0-3.0 (diff 4) -> best is phase 20
    assert best_phase(cm) == {"games": 20, "goals_for": 7.0, "goals_against": 3.0, "n": 2, "final_points": 1.5}
    # pipe: phase 50: 1.0-2.67 ; phase 100: 4.0-2.0 -> best 100
    b = best_phase(grid[("paper", 1, "pipe", 1.0)])
    assert b["games"] == 100 and b["goals_for"] == pytest.approx(4.0) and b["goals_against"] == pytest.approx(2.0)


@pytest.mark.parametrize("paper,lo,hi,expected", [
    (85, 70.0, 100.0, "matches"),        # inside [42.5, 170]
    (85, 2.0, 9.0, "lower"),             # wholly below the band
    (85, 30.0, 200.0, "inconclusive"),   # holds 85, but too wide to tell
    (13, 0.6, 153.8, "inconclusive"),    # a wide interval no longer earns agreement
    (2, 0.0, 3.5, "matches"),            # near 0 the band is +-2 goals: [0, 4]
    (0, 0.0, 0.0, "matches"),
    (24, 0.0, 0.3, "lower"),
    (2, 5.0, 9.0, "higher"),
])
def test_one_side_of_a_score_against_the_paper(paper, lo, hi, expected):
    assert side_verdict(paper, lo, hi) == expected


def test_match_band_is_a_factor_of_two_or_two_goals():
    assert match_band(85) == (42.5, 170) and match_band(2) == (0.0, 4.0) and match_band(0) == (0.0, 2.0)
    assert match_band(13) == (6.5, 26)


def test_verdict_judges_goals_for_and_against_apart():
    best = {"goals_for": (7.0, 5.0, 9.0), "goals_against": (3.0, 1.0, 5.0), "diff": (4.0, -4.0, 8.0)}
    assert compare_with_paper((85, 2), best) == \
        "paper wins 85–2; ours 7.0 [5.0, 9.0]–3.0 [1.0, 5.0]: differs (goals for lower)"
    both = {"goals_for": (80.0, 60.0, 100.0), "goals_against": (2.0, 1.0, 3.0), "diff": (78.0, 60.0, 98.0)}
    assert compare_with_paper((85, 2), both).endswith(": reproduced")
    wide = {"goals_for": (0.0, 0.0, 1.7), "goals_against": (88.1, 0.6, 153.8), "diff": (-88.1, -153.3, -0.6)}
    assert compare_with_paper((0, 13), wide).endswith(": inconclusive (goals against)")
    flat = {"goals_for": (0.0, 0.0, 0.0), "goals_against": (0.1, 0.0, 0.3), "diff": (-0.1, -0.3, 0.0)}
    assert compare_with_paper((0, 24), flat) == \
        "paper loses 0–24; ours 0.0 (all seeds alike)–0.1 [0.0, 0.3]: differs (goals against lower)"


def test_one_run_per_cell_and_seed_the_newest(mlflow_uri, capsys):
    """Two finished runs of one cell and seed: a newer behaviour's rerun replaces the old one
    silently; another configuration the tags cannot tell apart replaces it with a warning."""
    exp = write_synthetic(mlflow_uri)
    c = MlflowClient(mlflow_uri)
    eid = c.get_experiment_by_name(exp).experiment_id
    tags = {"kind": "trial", "learner": "random", "opponent_pr": "1", "team_size": "1", "seed": "0",
            "protocol": "paper"}
    for trial_key, behaviour, gf in (("random1.00", "2", 5), ("other-config", "2", 7)):
        run = c.create_run(eid, tags={**tags, "trial_key": trial_key, "behaviour": behaviour})
        c.log_batch(run.info.run_id, metrics=[Metric("test_points", 2, 0, 20), Metric("test_goals_for", gf, 0, 20),
                                              Metric("test_goals_against", 0, 0, 20)])
        c.set_terminated(run.info.run_id, "FINISHED")
    rows = [r for r in collect(mlflow_uri, exp) if r["learner"] == "random" and r["seed"] == 0]
    assert [(r["games"], r["goals_for"], r["behaviour"]) for r in rows] == [(20, 7, 2)]
    err = capsys.readouterr().err
    assert err.count("warning: 1 finished trial run(s) share") == 1  # the behaviour rerun is not one


def test_build_figures_and_tables(mlflow_uri, tmp_path):
    rows = collect(mlflow_uri, write_synthetic(mlflow_uri))
    # 2000 resamples: pipe's bootstrap below puts 1/27 (3.7%) of its mass on 0, near the 2.5%
    # quantile, where a few hundred draws may or may not land
    summary = build(rows, tmp_path, seed=0, n_boot=2000)
    for ext in ("png", "svg"):
        assert (tmp_path / f"figure3.{ext}").stat().st_size > 1000
    fig = summary["figures"]["figure3"]
    assert fig["panels"] == [1.0, 0.75, 0.5, 0.25, 0.0]  # one panel per opponent Pr
    assert sorted(fig["lines"][1.0]) == ["cmac_model", "pipe", "random"] and fig["lines"][0.0] == ["cmac_model"]
    assert ("pipe", 0.0) in fig["missing"]
    table = {(r["learner"], r["opponent_pr"]): r for r in summary["tables"]["table1"]}
    cm = table[("cmac_model", 1.0)]
    assert (cm["final"], cm["best"], cm["best_games"], cm["paper"]) == ("7.0–3.0", "7.0–3.0", 20, "85-2")
    # two seeds: a resample is s0 s0 (best phase 20: 9-1), s0 s1 (7-3) or s1 s1 (5-5)
    assert cm["best_interval"] == "[5.0, 9.0]–[1.0, 5.0]"
    # held out: s0 chooses phase 20 and s1 scores it 5-5; s1 chooses 20 and s0 scores 9-1
    assert cm["held_out"] == "7.0–3.0 (+4.0)"
    assert cm["verdict"] == "paper wins 85–2; ours 7.0 [5.0, 9.0]–3.0 [1.0, 5.0]: differs (goals for lower)"
    # one seed: every resample alike; 1 goal matches the paper's 1 (band [0, 3]), 10 is below 146's
    assert table[("cmac_model", 0.0)]["verdict"] == \
        "paper loses 1–146; ours 1.0 (all seeds alike)–10.0 (all seeds alike): differs (goals against lower)"
    assert table[("pipe", 0.0)]["verdict"] == "paper loses; ours missing"
    # pipe's phases are not the paper's: direction only; its best phase 100 (+2.0) holds 0
    assert table[("pipe", 1.0)]["verdict"].endswith(
        ": no clear direction (size not compared: 10 test games of 5000 steps per phase, the paper 20 of 5000)")
    assert table[("pipe", 1.0)]["held_out"] == "3.4–2.5 (+0.9)"  # enumerated by hand in test_statistics
    assert table[("cmac_q", 1.0)]["final"] == "missing"
    # final points: cmac_model 2, 1 against random 0, 0, 0: Newcombe's interval of 2 vs 3 seeds
    # still holds 0 (a bootstrap would have called it)
    assert table[("cmac_model", 1.0)]["vs_random"].startswith("not distinguishable (+1.50 [-0.")
    assert cm["final_points"] == "1.50 [0.40, 1.95]"
    assert table[("cmac_model", 0.0)]["vs_random"] == ""  # no baseline ran there
    assert "random" in fig["lines"][1.0]
    assert (tmp_path / "table1.md").read_text().count("\n") > 10
    # the grid at a glance: final points [Wilson] / best phase (held-out goal difference)
    pts = summary["points"]["points1"]
    assert pts["columns"] == ["Pr", "cmac_model", "pipe", "random", "paper (Table 1: cmac_model / cmac_q / pipe)"]
    by_pr = {r["Pr"]: r for r in pts["rows"]}
    assert list(by_pr) == ["1", "0.75", "0.5", "0.25", "0"]
    assert by_pr["1"]["cmac_model"] == "1.50 [0.40, 1.95] / 7.0–3.0 (+4.0)"
    assert by_pr["1"]["pipe"] == "1.00 [0.25, 1.75] / 4.0–2.0 (+0.9)"
    # random: 0 points of 3 (Wilson's upper end 0.56 x 2); held out -1.0, enumerated by hand
    assert by_pr["1"]["random"] == "0.00 [0.00, 1.12] / 0.3–1.3 (-1.0)"
    assert by_pr["0"]["cmac_model"] == "0.00 [0.00, 1.59] / 1.0–10.0" and by_pr["0"]["pipe"] == "—"
    assert by_pr["1"]["paper (Table 1: cmac_model / cmac_q / pipe)"] == "85–2 / 92–6 / 225–18"
    assert "| 1 | 1.50 [0.40, 1.95] / 7.0–3.0 (+4.0) |" in (tmp_path / "points1.md").read_text()
    assert (tmp_path / "phases.csv").read_text().splitlines()[0].startswith("learner,reading,opponent_pr")
    assert not (tmp_path / "aggregate.png").exists()  # no learner met every opponent
    for name in ("claims.md", "claims.csv", "headline.md"):
        assert (tmp_path / name).stat().st_size > 100
    every = [r for r in summary["claims"]["claims"]]
    assert {r["verdict"] for r in every} <= {"yes", "no", "not shown", "n/a"}


def test_report_stage_logs_artifacts(mlflow_uri, tmp_path):
    exp = write_synthetic(mlflow_uri)
    cfg = compose([f"mlflow.tracking_uri={mlflow_uri}", f"mlflow.experiment={exp}", "stage=report",
                   f"report.dir={tmp_path}/rep", "report.bootstrap=100"])
    out = run_report(cfg)
    assert (out / "report.html").exists() and "figure3.png" in (out / "report.html").read_text()
    c = MlflowClient(mlflow_uri)
    reports = c.search_runs([c.get_experiment_by_name(exp).experiment_id], "tags.kind = 'report'")
    assert len(reports) == 1
    names = {a.path for a in c.list_artifacts(reports[0].info.run_id)}
    assert {"report.html", "figure3.png", "table1.md", "phases.csv"} <= names


@pytest.mark.parametrize("setup", ["no_store", "empty_experiment", "no_experiment"])
def test_empty_gives_clear_message(tmp_path, app_in_process, setup):
    """``no_store`` in a real launch.py process, the others through the same entry point here."""
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    if setup != "no_store":
        c = MlflowClient(uri)
        if setup == "empty_experiment":
            c.create_experiment("soccer")
    before = sorted(p.name for p in tmp_path.iterdir())
    args = ["stage=report", f"mlflow.tracking_uri={uri}", f"report.dir={tmp_path}/rep"]
    if setup == "no_store":
        res = subprocess.run([sys.executable, str(REPO / "launch.py"), *args], cwd=tmp_path, capture_output=True,
                             text=True, timeout=120)
        code, err = res.returncode, res.stderr
    else:
        code, _, err = app_in_process(args, tmp_path)
    assert code != 0
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "mlflow" in lines[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_side_by_side_readings(mlflow_uri, tmp_path):
    """report.reading=[default,paper_fit]: the second reading's learners are their own lines and
    rows, compared with the shared random baseline and the paper's numbers."""
    exp = write_synthetic(mlflow_uri)
    c = MlflowClient(mlflow_uri)
    eid = c.get_experiment_by_name(exp).experiment_id
    for seed, (gf, ga) in enumerate([(9, 0), (8, 1), (7, 0)]):
        run = c.create_run(eid, tags={"kind": "trial", "learner": "cmac_model", "opponent_pr": "1", "team_size": "1",
                                      "seed": str(seed), "protocol": "paper", "reading": "paper_fit",
                                      "trial_key": f"fit{seed}"})
        c.log_batch(run.info.run_id, metrics=[Metric("test_points", 2, 0, 20), Metric("test_goals_for", gf, 0, 20),
                                              Metric("test_goals_against", ga, 0, 20)])
        c.set_terminated(run.info.run_id, "FINISHED")
    cfg = compose([f"mlflow.tracking_uri={mlflow_uri}", f"mlflow.experiment={exp}", "stage=report",
                   f"report.dir={tmp_path}/rep", "report.bootstrap=100", "report.replay=false",
                   "report.reading=[default,paper_fit]"])
    out = run_report(cfg)
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert "cmac_model [paper_fit]" in summary["figures"]["figure3"]["lines"]["1.0"]
    rows = {(r["learner"], r["opponent_pr"]): r for r in summary["tables"]["table1"]}
    fit = rows[("cmac_model [paper_fit]", 1.0)]
    assert fit["best"] == "8.0–0.3" and fit["paper"] == "85-2" and fit["vs_random"].startswith("beats random")
    assert rows[("cmac_model", 1.0)]["best"] == "7.0–3.0"  # the default reading's row is unchanged
    one = compose([f"mlflow.tracking_uri={mlflow_uri}", f"mlflow.experiment={exp}", "report.reading=nothing_here",
                   f"report.dir={tmp_path}/rep2"])
    with pytest.raises(ValueError, match="report.reading: no finished trials of reading 'nothing_here'"):
        run_report(one)


def test_figure_is_readable_at_a_glance(mlflow_uri):
    """One legend for the figure, outside every panel; bands translucent and below every
    line; no two learners drawn alike, the random team a grey dashed line; PIPE's games on the
    CMAC learners' x scale with its own top axis."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_rgba

    from orchestration.figures import draw_figure

    rows = collect(mlflow_uri, write_synthetic(mlflow_uri))
    rows += [dict(r, learner=f"{r['learner']} [joint]", reading="joint") for r in rows if r["learner"] == "cmac_model"]
    fig, drawn = draw_figure(cells(rows), "paper", 1)
    panels = [ax for ax in fig.axes if ax.get_title().startswith("Opponent(")]
    assert [ax.get_title() for ax in panels] == [f"Opponent({pr:g})" for pr in drawn["panels"]]
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + fig.legends
    assert len(legends) == 1 and all(ax.get_legend() is None for ax in panels)
    holder = next(ax for ax in fig.axes if ax.get_legend() is not None)
    assert holder not in panels and not holder.axison and not holder.lines
    assert [t.get_text() for t in legends[0].get_texts()] == [
        "cmac_model (n=1-2)", "cmac_model [joint] (n=1-2)", "pipe (n=3)", "random (n=3)"]
    looks = {}
    for ax in panels:
        if not ax.lines:
            continue
        bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
        assert len(bands) == len(ax.lines)
        assert max(b.get_zorder() for b in bands) < min(ln.get_zorder() for ln in ax.lines)
        assert all(b.get_alpha() <= 0.2 for b in bands)
        for ln in ax.lines:
            look = (to_rgba(ln.get_color()), ln.get_linestyle(), ln.get_marker())
            assert looks.setdefault(ln.get_label(), look) == look  # the same in every panel
    assert sorted(looks) == ["cmac_model", "cmac_model [joint]", "pipe", "random"]
    assert len(set(looks.values())) == len(looks)  # no two learners alike
    grey, dashes, _ = looks["random"]
    assert grey[0] == grey[1] == grey[2] and dashes == "--"
    opp1 = panels[0]
    x = {ln.get_label(): ln.get_xdata() for ln in opp1.lines}
    assert max(x["pipe"]) == max(x["cmac_model"]) == 20  # PIPE's 100 games at the CMAC learners' 20
    assert [a.get_xlabel() for a in opp1.child_axes] == ["PIPE training games"]
