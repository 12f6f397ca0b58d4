"""The fidelity study's table (issue 9) on synthetic rows with known numbers."""

import itertools
import re
import shlex
from pathlib import Path

from orchestration.config import compose, validate
from orchestration.fidelity import BASELINE, table, write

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
    out, curves = table(rows, n_boot=200)
    by = {r["reading"]: r for r in out}
    assert [r["reading"] for r in out] == ["default", "good"]
    assert by["default"]["good_vs_still"] == "38.0" and by["default"]["good_vs_random"] == "5.0"
    assert by["default"]["good_vs_forward"] == "0.0"
    assert by["default"]["cmac_opp1_points"].startswith("1.00") and by["good"]["cmac_opp1_points"].startswith("2.00")
    assert by["good"]["cmac_opp1_best"] == "5.0-0.0" and by["default"]["random_opp1_points"] == "0.75"
    assert by["good"]["consistent"] == "F1, F2, F3, F4"
    assert by["default"]["consistent"] == "F3, F4"  # a draw is not better than random (0.75) with 95%
    assert set(curves) == {"default", "good", BASELINE}  # the default rules' random team: the reference line
    write(out, curves, tmp_path)
    assert (tmp_path / "fidelity_curves.png").stat().st_size > 1000
    assert "| default |" in (tmp_path / "fidelity_table.md").read_text()


def test_three_player_rows_are_their_own_and_stay_off_the_figure():
    rows = rows_for("default", "cmac_model", 1.0, [(0, 0)] * 3)
    three = rows_for("default", "cmac_model", 1.0, [(4, 1)] * 3)
    for r in three:
        r["team_size"], r["run_id"] = 3, r["run_id"] + "t3"
    out, curves = table(rows + three, n_boot=100)
    assert [r["reading"] for r in out] == ["default", "default [3 players]"]
    assert out[1]["cmac_opp1_points"].startswith("2.00") and out[0]["cmac_opp1_points"].startswith("1.00")
    assert list(curves) == ["default"]  # no random rows here: no baseline line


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
        words = shlex.split(line)
        assert words[:2] == ["python", "launch.py"], line
        words = words[2:]
        if words[0] != "-m":
            jobs.append(words)
            continue
        choices = [[f"{k}={v}" for v in vals.split(",")] if not vals.startswith("[") else [w]
                   for w in words[1:] for k, _, vals in [w.partition("=")]]
        jobs += [list(combo) for combo in itertools.product(*choices)]
    return jobs


def test_the_study_script_runs_only_valid_configurations():
    """docs/fidelity/study.sh, the study's one command: every job composes and validates."""
    jobs = study_jobs(REPO / "docs" / "fidelity" / "study.sh")
    sweeps = [j for j in jobs if not any(w.startswith("stage=") for w in j)]
    # round 1: 17 readings x (2 + 3 + 1); round 2: 5 x 6, 3 players 6; confirmation 5 x 2 x 2;
    # paper protocol 2 x 2 + 2
    assert len(sweeps) == 17 * 6 + 5 * 6 + 6 + 20 + 6
    for overrides in jobs:
        validate(compose(overrides))
