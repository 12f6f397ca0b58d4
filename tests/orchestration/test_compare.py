"""python -m orchestration.compare: a rerun's trials against the data of record, trial by trial,
on slices of the published results file (docs/paper/results.csv) and hand-made changes of it."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from orchestration.compare import compare, main, read_trials

REPO = Path(__file__).resolve().parents[2]
RECORD = REPO / "docs" / "paper" / "results.csv"


@pytest.fixture(scope="module")
def record_rows():
    with open(RECORD, newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
        return reader.fieldnames, rows


def write(path, fields, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    return path


def trials_of(rows, n):
    """The rows of the first ``n`` trial keys (in file order)."""
    keys = list(dict.fromkeys(r["trial_key"] for r in rows))[:n]
    return [r for r in rows if r["trial_key"] in keys], keys


def test_the_record_equals_itself(record_rows, capsys):
    fields, rows = record_rows
    record = read_trials(RECORD)
    result = compare(record, record)
    assert result.ok and not result.differing and not result.missing and result.not_rerun == 0
    assert len(result.equal) == len(record) == len({r["trial_key"] for r in rows})
    assert result.phases == len(rows)
    assert main([str(RECORD), str(RECORD)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith(f"{len(record)} of {len(record)} trials of the rerun equal the record ({len(rows)} test phases)")


def test_a_partial_rerun_counts_the_trials_it_did_not_run(tmp_path, record_rows):
    fields, rows = record_rows
    part, keys = trials_of(rows, 3)
    rerun = write(tmp_path / "rerun.csv", fields, part)
    result = compare(read_trials(RECORD), read_trials(rerun))
    assert result.ok and result.equal == sorted(keys)
    assert result.not_rerun == len({r["trial_key"] for r in rows}) - 3


def test_one_changed_goal_is_found_and_named(tmp_path, record_rows, capsys):
    fields, rows = record_rows
    part, keys = trials_of(rows, 3)
    changed = [dict(r) for r in part]
    target = next(r for r in changed if r["trial_key"] == keys[1] and int(r["training_games"]) == 20)
    target["goals_against"] = str(int(target["goals_against"]) + 1)
    rerun = write(tmp_path / "rerun.csv", fields, changed)
    assert main([str(RECORD), str(rerun)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("2 of 3 trials of the rerun equal the record")
    assert out[1] == (f"differs: {keys[1]} {target['learner']} {target['reading']} Opponent({target['opponent_pr']}) "
                      f"{target['team_size']}v{target['team_size']} seed {target['seed']} ({target['protocol']}): "
                      f"after 20 training games: goals_against {int(target['goals_against']) - 1} in the record, "
                      f"{target['goals_against']} in the rerun")


def test_a_missing_phase_an_unknown_trial_and_a_number_spelt_otherwise(tmp_path, record_rows):
    fields, rows = record_rows
    part, keys = trials_of(rows, 3)
    rerun = [dict(r) for r in part if not (r["trial_key"] == keys[0] and int(r["training_games"]) == 200)]
    stranger = [dict(r, trial_key="0000000000000000") for r in part if r["trial_key"] == keys[2]]
    for r in rerun:
        if r["trial_key"] == keys[1]:
            r["opponent_pr"] = str(float(r["opponent_pr"])) + "0"  # 0.0 as 0.00: the same Pr
    result = compare(read_trials(RECORD), read_trials(write(tmp_path / "r.csv", fields, rerun + stranger)))
    assert not result.ok
    assert result.equal == sorted(keys[1:])
    assert set(result.differing) == {keys[0]} and "test phases after" in result.differing[keys[0]]
    assert result.missing == ["0000000000000000"]


@pytest.mark.parametrize("content, says", [(None, "is not a file"), ("learner,seed\nrandom,0\n", "lacks the column(s)"),
                                           ("header-only", "has no rows")])
def test_bad_input_is_one_line_and_exit_2(tmp_path, record_rows, capsys, content, says):
    fields, _ = record_rows
    path = tmp_path / "bad.csv"
    if content == "header-only":
        write(path, fields, [])
    elif content is not None:
        path.write_text(content)
    assert main([str(RECORD), str(path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and says in err and str(path) in err


def test_two_rows_of_one_phase_are_refused(tmp_path, record_rows):
    fields, rows = record_rows
    part, _ = trials_of(rows, 1)
    with pytest.raises(ValueError, match="two rows of trial"):
        read_trials(write(tmp_path / "twice.csv", fields, part + part[:1]))


def test_the_command_runs_as_documented(tmp_path, record_rows):
    fields, rows = record_rows
    part, _ = trials_of(rows, 2)
    rerun = write(tmp_path / "rerun.csv", fields, part)
    done = subprocess.run([sys.executable, "-m", "orchestration.compare", str(RECORD), str(rerun)], cwd=REPO,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("2 of 2 trials of the rerun equal the record")
