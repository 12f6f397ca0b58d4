"""The claims (orchestration/claims.yaml, their rules orchestration/claim_rules.py, declared in docs/statistics.md) on small synthetic
results CSVs whose verdicts are worked out by hand: a 20-of-20 cell, a comparison that is not
significant, the equivalence rule, shares, restarts and the held-out score differences; a
3-player grid where pooling the opponents and stratifying by them disagree; the paired rule,
wins kept, outcomes kept beyond independence, continually losing seeds, the restarts' range,
bad policies, the paper's extremes, both operationalisations where the words admit two, and the
family-wise verdict."""

import csv

import numpy as np
import pytest

from orchestration import claims
from orchestration import statistics as stats
from orchestration.collect import PAPER_PRS, RESULT_COLUMNS, read_results
from orchestration.verdicts import VERDICTS
from orchestration.verdicts import write as write_verdicts

SEEDS = 20


def argument(claim_id: str, name: str):
    """An argument of a claim's rule as the claims table gives it (a threshold of the vocabulary)."""
    return claims.BY_ID[claim_id].tests[0][name]

PHASES = (10, 20, 30)


def outcome(points: int) -> tuple[int, int]:
    return {2: (3, 1), 1: (1, 1), 0: (0, 2)}[points]


def phase(points: int, restarts: int = 0, goals: tuple[int, int] | None = None) -> tuple:
    """One test phase: (points, restarts so far, goals for, goals against)."""
    return (points, restarts, *(goals or outcome(points)))


def default_phases(final: int) -> list[tuple]:
    """Earlier phases tie, except where the final phase is a win: a loss before it, with a
    restart between."""
    if final == 2:
        return [phase(1), phase(0), phase(2, 1)]
    return [phase(1), phase(1), phase(final)]


def write_results(path, spec):
    """``spec``: (learner, reading, team, Pr) -> per seed either its final points (an int, the
    earlier phases by :func:`default_phases`) or its list of :func:`phase` tuples, one per
    entry of PHASES."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RESULT_COLUMNS)
        w.writeheader()
        for (learner, reading, ts, pr), seeds in spec.items():
            for seed, item in enumerate(seeds):
                phases = default_phases(item) if isinstance(item, int) else item
                for games, (points, restarts, gf, ga) in zip(PHASES, phases, strict=True):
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
    assert "seeds winning their final test: Pr 1 20/20; Pr 0.75 20/20" in r["numbers"]
    assert verdicts[("R1d", "joint")]["verdict"] == "no"  # 19 of 20
    # the other operationalisation, a win in some phase: the tying seed never won one
    assert verdicts[("R1d-alt", "default")]["verdict"] == "yes"
    assert verdicts[("R1d-alt", "joint")]["verdict"] == "no"
    assert "Pr 1 19/20" in verdicts[("R1d-alt", "joint")]["numbers"]


def stratified_oracle(a, b, level=0.95):
    """The stratified score interval of mean(a strata) − mean(b strata) for points in [0, 2],
    computed here from each opponent's Wilson interval by the MOVER formula of
    docs/statistics.md."""
    def wilson(x):
        lo, hi = stats.wilson(np.sum(x) / 2, len(x), level)
        return np.mean(x), 2 * lo, 2 * hi
    ea, eb = [wilson(x) for x in a], [wilson(x) for x in b]
    wa, wb = 1 / len(a), 1 / len(b)
    d = sum(wa * p for p, _, _ in ea) - sum(wb * p for p, _, _ in eb)
    down = sum((wa * (p - lo)) ** 2 for p, lo, _ in ea) + sum((wb * (hi - p)) ** 2 for p, _, hi in eb)
    up = sum((wa * (hi - p)) ** 2 for p, _, hi in ea) + sum((wb * (p - lo)) ** 2 for p, lo, _ in eb)
    return d, d - np.sqrt(down), d + np.sqrt(up)


def test_a_difference_over_opponents_is_stratified(verdicts):
    # over the five opponents, the model (Pr 0: 2 wins 18 ties; 0.25, 0.5: ties; 0.75, 1:
    # wins) against CMAC-Q (Pr 0: losses; else ties): the stratified interval above 0 -> yes
    model = [np.array([2, 2] + [1] * 18, float), np.ones(20), np.ones(20), np.full(20, 2.0), np.full(20, 2.0)]
    q = [np.zeros(20), np.ones(20), np.ones(20), np.ones(20), np.ones(20)]
    d, lo, hi = stratified_oracle(model, q)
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
    write_verdicts(rows, tmp_path)
    text = (tmp_path / "claims.md").read_text()
    assert "## Headline" in text and "| claim (paper, section) | team | judged by | default | joint |" in text
    with open(tmp_path / "claims.csv", newline="") as f:
        got = list(csv.DictReader(f))
    assert len(got) == len(rows) and set(got[0]) == set(claims.CLAIM_COLUMNS)
    head = (tmp_path / "headline.md").read_text().splitlines()
    assert head[0] == "| the paper says | team | `default` | `default` family-wise | `joint` | `joint` family-wise |"
    assert len(head) == 2 + len({r["id"] for r in rows if r["headline"]})
    # the counts of each verdict, per reading, at 95% and family-wise
    counts = (tmp_path / "verdicts.md").read_text()
    m, _ = claims.family_level(rows)
    assert f"The family: {m} rows decided by an interval" in counts
    for reading in ("default", "joint"):
        for key, label in (("verdict", "at 95%"), ("familywise", "family-wise")):
            mine = [r for r in rows if r["reading"] == reading]
            n = {v: sum(r[key] == v for r in mine) for v in VERDICTS}
            assert (f"| `{reading}` | {label} | {len(mine)} | {n['yes']} | {n['no']} | {n['not shown']} | "
                    f"{n['n/a']} |") in counts


def test_a_results_file_without_the_phase_shape_takes_its_protocol_s():
    """docs/paper/results.csv predates the test_games and game_steps columns: the paper
    protocol's shape (20 test games of 5000 steps) comes from its configuration."""
    from pathlib import Path

    rows = read_results(Path(__file__).resolve().parents[2] / "docs" / "paper" / "results.csv")
    assert {(r["test_games"], r["game_steps"]) for r in rows} == {(20, 5000)}


def test_jumps_at_the_end_is_paired_against_the_best_opponent(verdicts):
    # CMAC-Q vs Pr 0: every seed ties its previous phase and loses its final one: 0 up, 20 down
    r = verdicts[("R1h", "default")]
    lo, hi = stats.wilson(0, 20)
    assert r["verdict"] == "no" and hi < 0.5
    assert "0 up, 20 down, 0 unchanged; up among the changed: 0/20 [0%, 16%]" in r["numbers"]


def test_two_operationalisations_of_often_cannot_score(verdicts):
    # PIPE vs Pr 0 and 0.25 ties its earlier phases 1-1 and loses its final 0-2: every seed
    # scores in some phase (declared: 0 never score -> no), none scores in its final test
    assert verdicts[("S1b", "default")]["verdict"] == "no"
    r = verdicts[("S1b-alt", "default")]
    lo, _ = stats.wilson(20, 20)
    assert r["verdict"] == "yes" and 1 - np.sqrt(2 * (0.5 * (1 - lo)) ** 2) > argument("S1b-alt", "threshold")
    assert "mean over Pr 0, 0.25: 100% [89%, 100%]" in r["numbers"]


def test_the_papers_extremes_against_the_largest_phase(verdicts):
    # the model vs Pr 0: phases 3-1, 1-1 or 0-2; the paper's 760 against and 7 for
    assert verdicts[("S1e", "default")]["verdict"] == "no"  # 2 is below [380, 1520]
    assert "the largest goals against of a test phase: 2 " in verdicts[("S1e", "default")]["numbers"]
    assert verdicts[("S1f", "default")]["verdict"] == "no"  # 3 is below [3.5, 14]
    assert "matching band [3.5, 14]" in verdicts[("S1f", "default")]["numbers"]


def test_the_family_wise_verdict_is_bonferroni_over_the_interval_rows(verdicts):
    from statistics import NormalDist

    rows = list(verdicts.values())
    m, level = claims.family_level(rows)
    assert m == sum(1 for r in rows if r["by_interval"] and r["verdict"] != "n/a") and level == 1 - 0.05 / m
    # 74 rows: z = 3.40 (the two-sided normal quantile of 1 - 0.05 / 74)
    assert abs(NormalDist().inv_cdf(1 - 0.05 / 74 / 2) - 3.40) < 0.005
    # a counted rule keeps its verdict; n/a stays n/a
    for r in rows:
        if not r["by_interval"] or r["verdict"] == "n/a":
            assert r["familywise"] == r["verdict"]
    # R1c: 18 ties of 20 vs Pr 0 above 1/4 at 95% and at the family's level (Wilson's lower end
    # by hand at that z)
    z = NormalDist().inv_cdf(0.5 + level / 2)
    p, n = 18 / 20, 20
    low = (p + z * z / (2 * n) - z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))) / (1 + z * z / n)
    assert low > argument("R1c", "threshold") and verdicts[("R1c", "default")]["familywise"] == "yes"
    # R1i: PIPE's 19 wins of 20 vs Pr 1, mean points 1.90; at the family's z its lower end
    p = 1.9 / 2
    low = 2 * (p + z * z / (2 * n) - z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))) / (1 + z * z / n)
    expected = "yes" if low > 1 else "not shown"
    assert verdicts[("R1i", "default")]["verdict"] == "yes" and verdicts[("R1i", "default")]["familywise"] == expected


def lose(restarts=0, goals=(0, 2)):
    return phase(0, restarts, goals)


@pytest.fixture(scope="module")
def three(tmp_path_factory):
    """A 3-player grid where pooling the opponents and stratifying by them disagree; with seeds
    that keep winning, lose every phase, restart often and lose by 60 goals."""
    win, tie = phase(2), phase(1)
    big = lose(goals=(0, 60))
    spec = {
        ("cmac_model", "default", 3, 1.0): [[win] * 3] * 5 + [[big] * 3] * 15,
        ("cmac_model", "default", 3, 0.0): [[tie] * 3] * 18 + [[tie, tie, lose()]] * 2,
        ("pipe", "default", 3, 1.0): [[win] * 3] * 19 + [[lose()] * 3],
        ("pipe", "default", 3, 0.0): [[win] * 3] * 3 + [[tie] * 3] * 4 + [[lose()] * 3] * 13,
    }
    for pr in (0.25, 0.5, 0.75):
        spec[("cmac_model", "default", 3, pr)] = [[lose(0, (0, 60)), lose(6, (0, 60)), lose(12, (0, 60))]] * 20
        spec[("pipe", "default", 3, pr)] = [[lose()] * 3] * 20
    path = tmp_path_factory.mktemp("claims3") / "results.csv"
    write_results(path, spec)
    return {r["id"]: r for r in claims.judge(read_results(path), ["default"], seed=0, n_boot=500)}


def test_pooling_and_stratifying_disagree(three):
    model = [np.array([2] * 5 + [0] * 15, float), np.zeros(20), np.zeros(20), np.zeros(20),
             np.array([1] * 18 + [0] * 2, float)]
    pipe = [np.array([2] * 19 + [0], float), np.zeros(20), np.zeros(20), np.zeros(20),
            np.array([2] * 3 + [1] * 4 + [0] * 13, float)]
    # pooled into one sample of 100 seeds a side, Newcombe's interval holds 0
    _, lo, hi = stats.bounded_difference_interval(np.concatenate(model), np.concatenate(pipe), 0, 2)
    assert lo < 0 < hi
    # stratified by opponent it lies below 0: the claim "outperform" is contradicted
    d, lo, hi = stratified_oracle(model, pipe)
    assert hi < 0
    assert three["H3p"]["verdict"] == "no" and f"{d:+.2f} [{lo:+.2f}, {hi:+.2f}]" in three["H3p"]["numbers"]


def test_wins_kept_and_kept_beyond_independence(three):
    # wins kept after 20 games: only vs Pr 1 (5 seeds each keeping its one win; no win elsewhere): Wilson(5, 5)
    lo, hi = stats.wilson(5, 5)
    r = three["D3a"]
    assert lo < argument("D3a", "threshold") and r["verdict"] == "not shown"
    assert f"100% [{100 * lo:.0f}%, 100%]" in r["numbers"] and "no seed with a steady win vs Pr 0, 0.25, 0.5, 0.75" in r["numbers"]
    # beyond independence: vs Pr 1 the ends are 1/4 wins, 3/4 losses: winners keep 1 - 1/4, losers
    # 1 - 3/4 -> mean 0.375; vs Pr 0, 78 of 80 ends tie: 18 seeds keep 1 - 0.975, two keep half
    # their pairs and expect 0.975 -> mean -0.025; the restarting opponents have no steady pair
    def interval(mean):  # Wilson of a per-seed value in [-1, 1], back on [-1, 1]
        lo, hi = stats.wilson(20 * (mean + 1) / 2, 20)
        return mean, 2 * lo - 1, 2 * hi - 1
    ests = [interval(0.375), interval(-0.025)]
    mean = (0.375 - 0.025) / 2
    lo = mean - np.sqrt(sum((0.5 * (p - a)) ** 2 for p, a, _ in ests))
    hi = mean + np.sqrt(sum((0.5 * (b - p)) ** 2 for p, _, b in ests))
    r = three["D3b"]
    assert r["verdict"] == ("yes" if lo > 0 else "not shown")
    assert f"{100 * mean:+.0f} [{100 * lo:+.0f}, {100 * hi:+.0f}] percentage points" in r["numbers"]


def test_continually_losing_restarts_and_bad_policies(three):
    # losing every phase: Pr 0 0/20, 0.25 and 0.5 20/20 | Pr 0.75 20/20, Pr 1 15/20
    better = [np.zeros(20), np.full(20, 2.0), np.full(20, 2.0)]  # as points in [0, 2]: twice the share
    worse = [np.full(20, 2.0), np.array([2.0] * 15 + [0.0] * 5)]
    d, lo, hi = (x / 2 for x in stratified_oracle(better, worse))
    r = three["D3d"]
    assert hi < 0 and r["verdict"] == "no"
    assert f"{100 * d:+.0f} [{100 * lo:+.0f}, {100 * hi:+.0f}] percentage points" in r["numbers"]
    # restarts per trial: 40 trials with none, 60 with 12: median 12, above [1, 10]
    assert three["D3e"]["verdict"] == "no" and "median 12, smallest 0, largest 12" in three["D3e"]["numbers"]
    # PIPE never loses by 50 goals: each opponent 0/20, upper Wilson end u; over five opponents
    # the upper end is sqrt(5 (u/5)^2) = u / sqrt(5), above 1/20, so "almost never" is not
    # shown, though PIPE is below the CMAC model (0.75 of phases)
    _, u = stats.wilson(0, 20)
    assert u / np.sqrt(5) > argument("S3g", "threshold")
    r = three["S3g"]
    assert r["verdict"] == "not shown" and f"PIPE 0% [0%, {100 * u / np.sqrt(5):.0f}%]" in r["numbers"]
    assert "the CMAC model 75% [" in r["numbers"]
    # PIPE's same problems with 3 players: loses on average vs Pr 0.5, 0.25 and 0
    assert three["R3h"]["verdict"] == "yes"


def test_the_claims_table_names_only_rules_events_and_arguments_the_rules_have():
    """A claims table with a rule, an argument or an event the rules lack is refused with the
    claim's id; the published table loads (every claim once, its team size 0, 1 or 3)."""
    ids = [c.id for c in claims.CLAIMS]
    assert len(ids) == len(set(ids)) and {c.team_size for c in claims.CLAIMS} <= {0, 1, 3}
    entry = ("- id: X1\n  team_size: 1\n  sources: [[S, words]]\n  rule: in words\n  test: {rule: %s}\n")
    assert claims.load_claims(entry % "wins_on_average, learner: pipe, prs: [1.0]")[0].tests == (
        {"rule": "wins_on_average", "learner": "pipe", "prs": [1.0]},)
    for bad in ("no_such_rule", "wins_on_average, learner: pipe, prs: [1.0], margin: 2",
                "share_rule, learner: pipe, prs: [1.0], event: lucky, what: w, threshold: 0.5"):
        with pytest.raises(ValueError, match="X1"):
            claims.load_claims(entry % bad)
