"""The claims rules (orchestration/claims.py, declared in docs/statistics.md) on a small synthetic
results CSV whose verdicts are worked out by hand: a 20-of-20 cell, a comparison that is not
significant, the equivalence rule, shares, restarts and the held-out score differences."""

import csv

import numpy as np
import pytest

from orchestration import claims
from orchestration import statistics as stats
from orchestration.collect import PAPER_PRS, RESULT_COLUMNS, read_results

SEEDS = 20
PHASES = (10, 20, 30)


def outcome(points: int) -> tuple[int, int]:
    return {2: (3, 1), 1: (1, 1), 0: (0, 2)}[points]


def write_results(path, spec):
    """``spec``: (learner, reading, team, Pr) -> list of SEEDS final points (earlier phases tie,
    except where the final phase is a win: a loss before it, with a restart between)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RESULT_COLUMNS)
        w.writeheader()
        for (learner, reading, ts, pr), finals in spec.items():
            for seed, final in enumerate(finals):
                for k, games in enumerate(PHASES):
                    last = k == len(PHASES) - 1
                    points = final if last else (0 if final == 2 and k == 1 else 1)
                    gf, ga = outcome(points)
                    restarts = 1 if (final == 2 and last) else 0
                    w.writerow({"learner": learner, "reading": reading, "opponent_pr": pr, "team_size": ts,
                                "seed": seed, "training_games": games, "goals_for": gf, "goals_against": ga,
                                "points": points, "restarts": restarts, "protocol": "paper", "behaviour": 1,
                                "trial_key": f"{learner}{reading}{ts}{pr}{seed}", "run_id": f"r{seed}",
                                "test_games": 20, "game_steps": 5000})


def cells_of(value_for):
    return {pr: value_for(pr) for pr in PAPER_PRS}


@pytest.fixture(scope="module")
def verdicts(tmp_path_factory):
    spec = {}
    # CMAC model, 1 player: 20 wins of 20 vs Pr 1 and 0.75; ties vs the rest (two wins vs 0)
    for pr in PAPER_PRS:
        spec[("cmac_model", "default", 1, pr)] = [2] * SEEDS if pr >= 0.75 else [1] * SEEDS
    spec[("cmac_model", "default", 1, 0.0)] = [2, 2] + [1] * 18
    # CMAC-Q: ties everywhere, loses every final vs Pr 0
    for pr in PAPER_PRS:
        spec[("cmac_q", "default", 1, pr)] = [1] * SEEDS
    spec[("cmac_q", "default", 1, 0.0)] = [0] * SEEDS
    # PIPE: 19 of 20 vs Pr 1, loses the rest
    for pr in PAPER_PRS:
        spec[("pipe", "default", 1, pr)] = [2] * 19 + [0] if pr == 1.0 else [0] * SEEDS
    # a departure that only ran the CMAC model: 19 wins of 20 vs Pr 1
    for pr in PAPER_PRS:
        spec[("cmac_model", "joint", 1, pr)] = [2] * 19 + [1]
    path = tmp_path_factory.mktemp("claims") / "results.csv"
    write_results(path, spec)
    rows = claims.judge(read_results(path), ["default", "joint"], seed=0, n_boot=2000)
    return {(r["id"], r["reading"]): r for r in rows}


def test_twenty_of_twenty_always_wins_and_nineteen_does_not(verdicts):
    r = verdicts[("R1d", "default")]
    assert r["verdict"] == "yes"
    assert "Pr 1 yes: 2.00 [1.68, 2.00] (20W 0T 0L)" in r["numbers"]  # Wilson: 2 * 20 / (20 + z^2)
    assert verdicts[("R1d", "joint")]["verdict"] == "no"  # 19 of 20


def test_a_difference_that_is_not_significant_is_not_shown(verdicts):
    # pooled over the five opponents, the model (Pr 0: 2 wins 18 ties; 0.25, 0.5: ties; 0.75, 1:
    # wins) against CMAC-Q (Pr 0: losses; else ties): Newcombe's interval above 0 -> yes
    pa = np.array([2, 2] + [1] * 18 + [1] * 40 + [2] * 40, float)
    pb = np.array([0] * 20 + [1] * 80, float)
    d, lo, hi = stats.bounded_difference_interval(pa, pb, 0, 2)
    assert lo > 0 and verdicts[("H1q", "default")]["verdict"] == "yes"
    assert f"{d:+.2f} [{lo:+.2f}, {hi:+.2f}]" in verdicts[("H1q", "default")]["numbers"]
    # CMAC-Q "wins on average vs Pr 1": every final a tie, mean 1.00 [0.60, 1.40]: not shown
    assert verdicts[("R1e", "default")]["verdict"] == "not shown"
    assert "1.00 [0.60, 1.40] (0W 20T 0L)" in verdicts[("R1e", "default")]["numbers"]
    # the model vs Pr 0 (1.10) against vs Pr 0.25 (1.00): the interval holds 0
    d, lo, hi = stats.bounded_difference_interval([2, 2] + [1] * 18, [1] * 20, 0, 2)
    assert lo < 0 < hi


def test_equivalence_and_losing(verdicts):
    assert verdicts[("R1b", "default")]["verdict"] == "yes"  # 1.10 [0.68, 1.48] inside [0.5, 1.5]
    assert verdicts[("R1f", "default")]["verdict"] == "yes"  # CMAC-Q ties: 1.00 [0.60, 1.40]
    assert verdicts[("R1g", "default")]["verdict"] == "yes"  # 0.00 [0.00, 0.32] below 1
    assert verdicts[("R1k", "default")]["verdict"] == "yes"  # PIPE loses vs 0.5, 0.25 and 0
    assert verdicts[("R1i", "default")]["verdict"] == "yes"  # PIPE 19 of 20 vs Pr 1: [1.53, 1.98]


def test_shares_counts_and_restarts(verdicts):
    # 18 ties of 20 vs Pr 0: Wilson [0.70, 0.97] above 1/4
    assert verdicts[("R1c", "default")]["verdict"] == "yes"
    assert "18/20 [70%, 97%]" in verdicts[("R1c", "default")]["numbers"]
    # every win came after a loss with a restart between: improvements 100% due to restarts
    assert verdicts[("D1c", "default")]["verdict"] == "yes"
    # "at least once" against every opponent: vs Pr 0.25 and 0.5 the model only ties -> no
    assert verdicts[("S1d", "default")]["verdict"] == "no"
    assert "Pr 0.25 0/20" in verdicts[("S1d", "default")]["numbers"]
    assert verdicts[("S1d", "joint")]["verdict"] == "yes"  # 19 wins of 20 everywhere
    # PIPE never scores in any phase vs Pr 0 and 0.25? It scores 0 in losses, 1 in ties: it ties
    # no phase there, so its seeds score in the tie phases (1-1) -> "never scores" share 0 -> no
    assert verdicts[("S1b", "default")]["verdict"] == "no"


def test_a_reading_borrows_what_it_did_not_run(verdicts):
    r = verdicts[("R1i", "joint")]
    assert r["verdict"] == "yes" and r["numbers"].endswith("(PIPE: default reading)")
    assert verdicts[("D0", "default")]["verdict"] == "n/a"  # no 3-player cells
    assert {r["verdict"] for r in verdicts.values()} <= {"yes", "no", "not shown", "n/a"}


def test_score_differences_use_the_held_out_best(verdicts):
    # PIPE vs Pr 1: 19 finals of 3-1 (+2) and one 0-2; CMAC model 20 finals of 3-1: the model is
    # not worse, so "PIPE performs better against the weakest" cannot be yes
    assert verdicts[("S1a", "default")]["verdict"] in ("no", "not shown")
    assert "held-out best goal difference" in verdicts[("S1a", "default")]["numbers"]


def test_markdown_and_csv(tmp_path, verdicts):
    rows = list(verdicts.values())
    claims.write(rows, tmp_path)
    text = (tmp_path / "claims.md").read_text()
    assert "## Headline" in text and "| claim (paper, section) | team | judged by | default | joint |" in text
    with open(tmp_path / "claims.csv", newline="") as f:
        got = list(csv.DictReader(f))
    assert len(got) == len(rows) and set(got[0]) == set(claims.CLAIM_COLUMNS)
    head = (tmp_path / "headline.md").read_text().splitlines()
    assert head[0] == "| the paper says | team | `default` | `joint` |"
    assert len(head) == 2 + len({r["id"] for r in rows if r["headline"]})


def test_a_results_file_without_the_phase_shape_takes_its_protocol_s():
    """docs/paper/results.csv predates the test_games and game_steps columns: the paper
    protocol's shape (20 test games of 5000 steps) comes from its configuration."""
    from pathlib import Path

    rows = read_results(Path(__file__).resolve().parents[2] / "docs" / "paper" / "results.csv")
    assert {(r["test_games"], r["game_steps"]) for r in rows} == {(20, 5000)}
