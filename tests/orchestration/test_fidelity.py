"""The fidelity study's table on synthetic rows with known numbers."""

import csv
import itertools
import re
import shlex
from pathlib import Path

import numpy as np
import pytest
from omegaconf import OmegaConf

from orchestration.config import compose, validate
from orchestration import statistics as stats
from orchestration.fidelity import BASELINE, beats_random, consistent, run_fidelity, table, write
from orchestration.identity import BEHAVIOUR, trial_key
from orchestration.tracking import Tracker
from orchestration.trial import points
from tests.configurations import covering, shape

REPO = Path(__file__).resolve().parents[2]


def rows_for(reading, learner, pr, per_seed, train=0.5, test_games=10):
    """per_seed: list of (goals for, goals against) of the final (only) test phase."""
    out = []
    for seed, (gf, ga) in enumerate(per_seed):
        out.append({"learner": learner, "opponent_pr": pr, "team_size": 1, "protocol": "study", "seed": seed,
                    "games": 60, "goals_for": gf, "goals_against": ga,
                    "points": 2 if gf > ga else (1 if gf == ga else 0), "reading": reading,
                    "train_goals_for_mean": train, "run_id": f"{reading}{learner}{pr}{seed}",
                    "test_games": test_games, "game_steps": 5000})
    return out


def test_table_facts_points_and_consistency(tmp_path):
    rows = []
    for reading, cm1 in (("default", [(0, 0)] * 4), ("good", [(5, 0)] * 4)):
        rows += rows_for(reading, "cmac_model", 1.0, cm1)
        rows += rows_for(reading, "cmac_model", 0.0, [(0, 0)] * 4)
        rows += rows_for(reading, "random", 1.0, [(1, 2), (2, 1), (1, 1), (0, 3)])
        rows += rows_for(reading, "random", 0.0, [(0, 50)] * 4)
        rows += rows_for(reading, "still", 0.0, [(0, 380)] * 4)
        rows += rows_for(reading, "forward", 0.0, [(0, 0)] * 4)
    out, curves = table(rows)
    by = {r["reading"]: r for r in out}
    assert [r["reading"] for r in out] == ["default", "good"]
    assert by["default"]["good_vs_still"] == "38.0" and by["default"]["good_vs_random"] == "5.0"
    assert by["default"]["good_vs_forward"] == "0.0"
    # Wilson, z = 1.96, n = 4: p = 1/2 -> 1/2 +- 0.3500 (x 2 points); p = 1 -> lower end 0.7551 - 0.2449
    assert by["default"]["cmac_opp1_points"] == "1.00 [0.30, 1.70]"
    assert by["good"]["cmac_opp1_points"] == "2.00 [1.02, 2.00]"
    assert by["good"]["cmac_opp1_best"] == "5.0-0.0" and by["default"]["random_opp1_points"] == "0.75"
    # 4 wins of 4 against the random team's 0.75 (points 0, 2, 1, 0; Wilson upper end 1.561):
    # Newcombe's lower end 1.25 - sqrt((2 - 1.020)^2 + (1.561 - 0.75)^2) = -0.02, so F1 is not shown
    assert by["good"]["consistent"] == "F2, F3, F4"
    assert by["default"]["consistent"] == "F3, F4"  # a draw is not better than random (0.75) with 95%
    assert set(curves) == {"default", "good", BASELINE}  # the default rules' random team: the reference line
    write(out, curves, tmp_path)
    assert (tmp_path / "fidelity_curves.png").stat().st_size > 1000
    assert "| default |" in (tmp_path / "fidelity_table.md").read_text()


def test_f1_is_newcombes_interval_of_the_difference_of_mean_points():
    """8 wins of 8 against the random team's points 0, 2, 1, 0 twice (mean 0.75): Wilson, n = 8,
    z = 1.96: the CMAC model's lower end 2 x (0.8378 - 0.1622) = 1.351, the random team's upper
    end 2 x (0.4155 + 0.2787) = 1.389, so Newcombe's lower end is
    1.25 - sqrt((2 - 1.351)^2 + (1.389 - 0.75)^2) = 1.25 - 0.910 = 0.34 > 0: F1 holds."""
    random_points = [0, 2, 1, 0] * 2
    _, lo, hi = stats.bounded_difference_interval([2] * 8, random_points, 0, 2)
    assert lo == pytest.approx(0.340, abs=0.001) and hi == pytest.approx(1.726, abs=0.001)
    assert beats_random([2] * 8, random_points)
    assert not beats_random([2] * 4, random_points[:4])  # lower end -0.02 (the test above)
    assert not beats_random([1] * 8, random_points)
    rows = []
    for learner, pr, per_seed in (("cmac_model", 1.0, [(5, 0)] * 8), ("cmac_model", 0.0, [(0, 0)] * 8),
                                  ("random", 1.0, [(1, 2), (2, 1), (1, 1), (0, 3)] * 2)):
        rows += rows_for("default", learner, pr, per_seed)
    out, _ = table(rows)
    assert out[0]["cmac_opp1_points"] == "2.00 [1.35, 2.00]" and out[0]["consistent"] == "F1, F2, F3"


def test_consistent_lists_the_facts_that_hold():
    assert consistent(True, 1.5, 0.5, 20.0, 0.9) == "F1, F2, F3, F4"
    assert consistent(False, 1.49, 0.49, 20.0, 1.0) == "none"
    assert consistent(False, 1.0, 0.9, 35.2, 0.0) == "F3, F4"


def test_three_player_rows_are_their_own_and_stay_off_the_figure():
    rows = rows_for("default", "cmac_model", 1.0, [(0, 0)] * 3)
    three = rows_for("default", "cmac_model", 1.0, [(4, 1)] * 3)
    for r in three:
        r["team_size"], r["run_id"] = 3, r["run_id"] + "t3"
    out, curves = table(rows + three)
    assert [r["reading"] for r in out] == ["default", "default [3 players]"]
    # Wilson, n = 3: p = 1 -> lower end 0.7192 - 0.2808 = 0.4385; p = 1/2 -> 1/2 +- 0.3747
    assert out[1]["cmac_opp1_points"] == "2.00 [0.88, 2.00]" and out[0]["cmac_opp1_points"] == "1.00 [0.25, 1.75]"
    assert list(curves) == ["default"]  # no random rows here: no baseline line


def track(uri, overrides, finals, first_seed=0):
    """Trial runs written by the project's MLflow writer (as a sweep writes them: params,
    tags, metrics, record): one per seed from ``first_seed``, each with one test phase after 4
    training games scoring ``finals[i]`` = (goals for, goals against)."""
    cfg = compose([f"mlflow.tracking_uri={uri}", "mlflow.experiment=fid", *overrides])
    spec = validate(cfg)
    tracker = Tracker(uri, "fid")
    seeds = range(first_seed, first_seed + len(finals))
    parent = tracker.parent_run(cfg, {spec.trial_key(s) for s in seeds})
    for seed, (gf, ga) in zip(seeds, finals):
        key = spec.trial_key(seed)
        run = tracker.start_child(parent, cfg, seed, key, "attempt")
        phase = {"games": 4, "goals_for": gf, "goals_against": ga, "points": points(gf, ga), "restarts": 0}
        tracker.log_phase(run, phase)
        record = {"seed": seed, "trial_key": key, "behaviour": BEHAVIOUR, "learner": cfg.learner.name,
                  "opponent_pr": float(cfg.opponent.pr), "team_size": 1, "phases": [phase],
                  "train": {"goals_for": [0] * 4, "goals_against": [0] * 4}, "restarts": 0, "wall_s": 0.0}
        tracker.finish_child(run, parent, record, OmegaConf.to_container(cfg, resolve=True))
    tracker.end_run(parent, "FINISHED")


def test_facts_are_per_test_game_of_each_runs_own_protocol(mlflow_uri, tmp_path):
    """``stage=fidelity`` without ``protocol=`` (the command line's protocol: paper, 20
    test games) over runs of the smoke (2 test games) and quick (10) protocols divides each
    run's goals by its own recorded ``protocol.test_games``."""
    smoke = ["protocol=smoke", "opponent.pr=0"]
    track(mlflow_uri, [*smoke, "learner=still"], [(0, 60)])  # 30 a game
    track(mlflow_uri, [*smoke, "learner=still", "protocol.test_games=4"], [(0, 64)], first_seed=1)  # 16 a game
    track(mlflow_uri, [*smoke, "learner=random"], [(0, 10), (0, 6)])  # 5 and 3 a game
    track(mlflow_uri, [*smoke, "learner=forward"], [(0, 1), (0, 0)])  # 0.5 and 0
    quick = ["protocol=quick", "opponent.pr=0", "reading=sim_swept"]
    track(mlflow_uri, [*quick, "learner=still"], [(0, 100), (0, 120)])  # 10 and 12 a game
    cfg = compose([f"mlflow.tracking_uri={mlflow_uri}", "mlflow.experiment=fid", "stage=fidelity",
                   f"report.dir={tmp_path}/fid", "report.bootstrap=100"])
    assert cfg.protocol.test_games == 20  # what the table divided by before
    folder = run_fidelity(cfg)
    by = {r["reading"]: r for r in table_rows(folder / "fidelity_table.md")}
    assert by["default"]["good_vs_still"] == "23.0"  # (30 + 16) / 2
    assert by["default"]["good_vs_random"] == "4.0" and by["default"]["good_vs_forward"] == "0.2"  # 0.25 -> 0.2
    assert by["sim_swept"]["good_vs_still"] == "11.0"


def test_a_reading_under_two_protocols_is_one_clear_error(mlflow_uri, tmp_path):
    track(mlflow_uri, ["protocol=smoke", "opponent.pr=0", "learner=still"], [(0, 60)])
    track(mlflow_uri, ["protocol=quick", "opponent.pr=0", "learner=still"], [(0, 60)])
    cfg = compose([f"mlflow.tracking_uri={mlflow_uri}", "mlflow.experiment=fid", "stage=fidelity",
                   f"report.dir={tmp_path}/fid"])
    with pytest.raises(ValueError, match=r"reading 'default' \(1 player\(s\)\) has runs of protocols quick, smoke"):
        run_fidelity(cfg)
    assert not (tmp_path / "fid").exists()


def table_rows(md: Path) -> list[dict]:
    """The rows of a markdown table (the lines starting with "|", after the header's two)."""
    lines = [ln for ln in md.read_text().splitlines() if ln.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    return [dict(zip(head, (c.strip() for c in ln.strip("|").split("|")))) for ln in lines[2:]]


def study_jobs(script: Path) -> list[list[str]]:
    """Every job (one override list each) that the study script's ``python launch.py`` lines
    run: shell variables substituted, ``-m`` comma lists expanded."""
    env: dict[str, str] = {}
    jobs = []
    for line in script.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line.startswith(("set ", "cd ")):
            continue
        line = re.sub(r"\$(\w+)", lambda m: env[m.group(1)], line)
        assignment = re.fullmatch(r'(\w+)="?([^"]*)"?', line)
        if assignment:
            env[assignment.group(1)] = assignment.group(2)
            continue
        words = [w for w in shlex.split(line) if w != "$@"]
        if words[0] == "python" and words[1].startswith("docs/"):
            continue  # a script of the study's, not a launch (its own tests run it)
        assert words[:2] == ["python", "launch.py"], line
        jobs += launch_jobs(words[2:])
    return jobs


def launch_jobs(words: list[str]) -> list[list[str]]:
    """The jobs of one ``python launch.py`` line (its words after ``launch.py``): itself, or a
    ``-m`` sweep's comma lists expanded (a ``[...]`` value is one list, not a sweep)."""
    if words[0] != "-m":
        return [words]
    choices = [[f"{k}={v}" for v in vals.split(",")] if not vals.startswith("[") else [w]
               for w in words[1:] for k, _, vals in [w.partition("=")]]
    return [list(combo) for combo in itertools.product(*choices)]


def test_the_study_script_runs_only_valid_configurations():
    """docs/fidelity/study.sh, the study's one command: every job composes and validates (every
    configuration, and every opponent, at least once: tests.configurations.covering)."""
    jobs = study_jobs(REPO / "docs" / "fidelity" / "study.sh")
    sweeps = [j for j in jobs if not any(w.startswith("stage=") for w in j)]
    # round 1: 17 readings x (2 + 3 + 1); round 2: 5 x 6, 3 players 6; confirmation 5 x 2 x 2;
    # paper protocol 2 x 2 + 2
    assert len(sweeps) == 17 * 6 + 5 * 6 + 6 + 20 + 6
    for overrides in covering(jobs):
        validate(compose(overrides))


def test_the_grid_script_runs_only_valid_configurations():
    """docs/grid.sh (the paper's grid, both readings, both team sizes): every
    job of its ``python launch.py`` lines composes and validates (every configuration, and
    every opponent, at least once: tests.configurations.covering), and the grid is the paper's."""
    text = (REPO / "docs" / "grid.sh").read_text()
    jobs = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("python launch.py"):
            continue
        line = line.replace("$store", "mlflow.experiment=paper").replace("$results", "docs/paper/results.csv")
        jobs += launch_jobs(shlex.split(line)[2:])
    sweeps = [j for j in jobs if not any(w.startswith("stage=") for w in j)]
    # 2 team sizes x (4 learners x 5 Pr default, 2 x 5 joint, PIPE x 5 pipe_beta10_eps100), and the
    # random team under joint
    assert len(sweeps) == 2 * (4 * 5 + 2 * 5 + 5) + 1
    # each run job's (learner, reading, team size) from its configuration (composed once for all
    # its opponents: of the keys covering() varies only opponent.pr names a cell), with the job's own Pr
    cell = {}
    for overrides in covering(jobs):
        cfg = compose(overrides)
        validate(cfg)
        if cfg.stage == "run":
            cell[shape(overrides)] = (cfg.learner.name, cfg.reading, float(cfg.opponent.pr), int(cfg.team.size))
    made = {(ln, rd, float(next((w.partition("=")[2] for w in j if w.startswith("opponent.pr=")), pr)), ts)
            for j in jobs if shape(j) in cell for ln, rd, pr, ts in [cell[shape(j)]]}
    assert len(made) == len(sweeps)
    # everything docs/paper/ shows, the script makes
    with open(REPO / "docs" / "paper" / "results.csv", newline="") as f:
        shown = {(r["learner"], r["reading"], float(r["opponent_pr"]), int(r["team_size"])) for r in csv.DictReader(f)}
    assert shown <= made, sorted(shown - made)
    stages = [next(w for w in j if w.startswith("stage=")) for j in jobs if any(w.startswith("stage=") for w in j)]
    assert stages == ["stage=export", "stage=report"]  # the report is built from the export alone


def script_module(name: str):
    """A script of docs/fidelity/ as a module (docs/ is not a package)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, REPO / "docs" / "fidelity" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def pipe_rows(reading, pr, points):
    """One final test phase per seed with the given points (goals 1-0, 0-0, 0-1)."""
    goals = {2: (1, 0), 1: (0, 0), 0: (0, 1)}
    return [{"learner": "pipe", "reading": reading, "opponent_pr": pr, "team_size": 1, "protocol": "paper",
             "seed": 1000 + s, "games": 1000, "goals_for": goals[p][0], "goals_against": goals[p][1], "points": p,
             "restarts": 0, "test_games": 20, "game_steps": 5000} for s, p in enumerate(points)]


def test_the_pipe_study_rule_picks_the_smaller_departure_among_near_equals(tmp_path, monkeypatch):
    """Default: Pr 1 (2, 2, 0, 0), Pr 0.75 (0, 0, 0, 0): mean over opponents (1 + 0) / 2 = 0.5.
    `one` (1 setting): 1.75 and 1.5 -> 1.625 (+1.125); `two` (2 settings): 2 and 1.5 -> 1.75,
    0.125 above `one`: `two` wins; with `two` at 1.75 and 1.5 -> 1.625, equal within 0.05: the
    smaller departure `one` wins. `tiny` gains +0.125 < 0.25: never qualifies."""
    study = script_module("pipe_study")
    for name, body in (("one", "learner: {inv_temp: 3.0}"), ("two", "learner: {inv_temp: 3.0, epsilon: 100.0}"),
                       ("tiny", "learner: {inv_temp: 2.0}"), ("default", "reading: default")):
        (tmp_path / f"{name}.yaml").write_text(body + "\n")
    monkeypatch.setattr(study, "READINGS", tmp_path)
    base = pipe_rows("default", 1.0, [2, 2, 0, 0]) + pipe_rows("default", 0.75, [0, 0, 0, 0])
    one = pipe_rows("one", 1.0, [2, 2, 2, 1]) + pipe_rows("one", 0.75, [2, 2, 1, 1])
    tiny = pipe_rows("tiny", 1.0, [2, 2, 1, 0]) + pipe_rows("tiny", 0.75, [0, 0, 0, 0])
    rows, verdict = study.study_rows(base + one + tiny + pipe_rows("two", 1.0, [2] * 4)
                                     + pipe_rows("two", 0.75, [2, 2, 1, 1]))
    by = {r["reading"]: r for r in rows}
    assert [r["reading"] for r in rows] == ["default", "two", "one", "tiny"]
    assert by["default"]["mean"] == 0.5 and by["one"]["mean"] == 1.625 and by["two"]["mean"] == 1.75
    assert by["one"]["diff"] == 1.125 and by["one"]["dlo"] > 0 and by["one"]["qualifies"]
    assert by["tiny"]["diff"] == 0.125 and not by["tiny"]["qualifies"]
    assert (by["one"]["settings"], by["two"]["settings"], by["default"]["settings"]) == (1, 2, 0)
    lo, hi = by["default"]["lo"], by["default"]["hi"]
    assert lo < 0.5 < hi and by["one"]["dlo"] < 1.125 < by["one"]["dhi"]
    assert "`two`" in verdict.split("(")[0]
    rows, verdict = study.study_rows(base + one + tiny + pipe_rows("two", 1.0, [2, 2, 2, 1])
                                     + pipe_rows("two", 0.75, [2, 2, 1, 1]))
    assert "`one`" in verdict.split("(")[0]
    # equal means and settings: the reading that keeps the softmax (a parameter) before one that changes its form
    (tmp_path / "pipe_argmax.yaml").write_text("learner: {action: argmax}\n")
    (tmp_path / "pipe_beta10.yaml").write_text("learner: {inv_temp: 10.0}\n")
    same = [pipe_rows(name, 1.0, [2, 2, 2, 1]) + pipe_rows(name, 0.75, [2, 2, 1, 1]) for name in ("pipe_argmax", "pipe_beta10")]
    _, verdict = study.study_rows(base + same[0] + same[1])
    assert verdict.startswith("The winner by the declared rule: `pipe_beta10`") and "tied with `pipe_argmax`" in verdict
    assert "| **`one`** | 1 |" in study.markdown(rows, verdict, 4)
    _, verdict = study.study_rows(base + tiny)
    assert verdict.startswith("No reading qualifies")


def test_the_pipe_mechanism_measures_the_learners_own_trial(monkeypatch):
    """The mechanism script on 40 training games (4 generations, a checkpoint every 20): the
    program sizes are the programs', the largest action probability lies in [1/4, 1], the
    effective learning rate is lr times the fitness ratio (at most lr with the default scale)."""
    mech = script_module("pipe_mechanism")
    monkeypatch.setattr(mech, "GAMES", 40)
    monkeypatch.setattr(mech, "CHECK_EVERY", 20)
    monkeypatch.setattr(mech, "REPLAY_GAMES", 2)
    out = mech.trace("default", 0)
    assert set(out) == set(mech.MEASURES) | {"replay_el", "replay_b"}
    assert all(v.shape == (2,) for v in out.values())
    assert (out["pmax"] >= 0.25).all() and (out["pmax"] <= 1).all()
    assert (out["lr_eff"] > 0).all() and (out["lr_eff"] <= 0.2).all()
    assert (out["size_best"] >= 4).all() and (out["fit_el"] <= out["fit_b"]).all()
    again = mech.trace("default", 0)
    assert all(np.array_equal(out[k], again[k]) for k in out)


def test_the_pipe_study_script_runs_only_valid_configurations():
    """docs/fidelity/pipe_study.sh: every launch job composes and validates."""
    script = REPO / "docs" / "fidelity" / "pipe_study.sh"
    jobs = study_jobs(script)
    assert len(jobs) >= 9 * 2
    for overrides in covering(jobs):
        validate(compose(overrides))


def test_pipe_versus_default_on_hand_made_rows():
    """Reading `r`: Pr 1 (2, 2, 2, 2), Pr 0.75 (2, 0, 0, 0); default: (2, 2, 0, 0), (0, 0, 0, 0):
    differences +1 and +0.5, both opponents +0.75; the sets with opponents the rows lack are left out."""
    study = script_module("pipe_study")
    rows = (pipe_rows("r", 1.0, [2, 2, 2, 2]) + pipe_rows("r", 0.75, [2, 0, 0, 0])
            + pipe_rows("default", 1.0, [2, 2, 0, 0]) + pipe_rows("default", 0.75, [0, 0, 0, 0]))
    lines = study.versus_default(rows, "r").splitlines()[2:]
    assert [ln.split(" | ")[1:4] for ln in lines] == [["Pr 1", "2.00", "1.00"], ["Pr 0.75", "0.50", "0.00"]]
    assert lines[0].split(" | ")[4].startswith("+1.00 [") and lines[1].split(" | ")[4].startswith("+0.50 [")
    # best phases (one phase: the seed means of the final one): r 1.0-0.0, default 0.5-0.5 vs Pr 1
    assert lines[0].split(" | ")[5] == "1.0–0.0 / 0.5–0.5 |"


@pytest.mark.parametrize("table, args", [
    ("pipe_study.md", ["docs/fidelity/pipe_study.csv"]),
    ("pipe_paper.md", ["docs/paper/results.csv", "pipe_beta10_eps100"]),
    ("pipe_budget.md", ["docs/fidelity/pipe_budget.csv", "pipe_beta10_eps100"]),
])
def test_published_pipe_tables_equal_a_rebuild(table, args, capsys):
    """docs/fidelity's PIPE tables are what their script prints from the published CSVs."""
    study = script_module("pipe_study")
    study.main(*[str(REPO / args[0])] + args[1:])
    assert capsys.readouterr().out == (REPO / "docs" / "fidelity" / table).read_text()
