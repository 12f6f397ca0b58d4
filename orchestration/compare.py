"""Trial-by-trial comparison of two results files (``stage=export``'s CSV): does a rerun give
every test phase of every trial exactly as the data of record (``docs/paper/results.csv``) has
it? A trial is one trial key (its configuration and seed: :mod:`orchestration.identity`); the
same seed must give the same trial, bit for bit, on any worker (docs/running.md), so every
phase's goals for, goals against, points and restarts must be equal, and the trial must have
the same phases.

``python -m orchestration.compare RECORD RERUN`` prints how many of the rerun's trials equal the
record's and, for each that does not, its first difference; exit status 0 if every trial of the
rerun is in the record and equal, 1 if not, 2 (one line) for a file that is not a results CSV.
Trials of the record that the rerun did not run are counted, not compared (a rerun of the
default grid leaves out the record's ``joint`` trials).

    python launch.py stage=export mlflow.tracking_uri=sqlite:///rerun.db mlflow.experiment=paper \\
        export.path=rerun.csv
    python -m orchestration.compare docs/paper/results.csv rerun.csv
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field

from orchestration.collect import results_file

#: what a trial is (equal for one trial key, else the key is not the trial's identity)
IDENTITY = ("learner", "reading", "opponent_pr", "team_size", "seed", "protocol", "behaviour")
#: a test phase's results, compared exactly
RESULTS = ("goals_for", "goals_against", "points", "restarts")
#: a test phase's shape, compared where both files have it
SHAPE = ("test_games", "game_steps")


@dataclass
class Trial:
    """One trial of a results file: its identity and, per phase (``training_games``), the
    phase's results (and shape where the file has it), as the file spells them."""
    identity: dict
    phases: dict = field(default_factory=dict)


@dataclass
class Comparison:
    """What :func:`compare` found: ``equal`` and ``differing`` (trial key -> its first difference)
    are the rerun's trials found in the record; ``missing`` the rerun's trial keys that the record
    lacks; ``not_rerun`` how many of the record's trials the rerun did not run; ``phases`` the test
    phases of the equal trials."""
    equal: list = field(default_factory=list)
    differing: dict = field(default_factory=dict)
    missing: list = field(default_factory=list)
    not_rerun: int = 0
    phases: int = 0

    @property
    def ok(self) -> bool:
        """Every trial of the rerun is in the record and equal to it."""
        return bool(self.equal) and not self.differing and not self.missing


def read_trials(path) -> dict[str, Trial]:
    """The trials of a results CSV by trial key. Raises ValueError (one line) for a missing
    file, a missing column, an empty file or two rows of one trial's phase."""
    columns, rows = results_file(path)
    shape = [c for c in SHAPE if c in columns]
    trials: dict[str, Trial] = {}
    for row in rows:
        trial = trials.setdefault(row["trial_key"], Trial({c: row[c] for c in IDENTITY}))
        phase = int(row["training_games"])
        if phase in trial.phases:
            raise ValueError(f"{str(path)!r} has two rows of trial {row['trial_key']} after {phase} training "
                             f"games (allowed: one run per trial, as stage=export writes)")
        trial.phases[phase] = {c: row[c] for c in (*RESULTS, *shape) if row[c] != ""}
    if not trials:
        raise ValueError(f"{str(path)!r} has no rows")
    return trials


def first_difference(record: Trial, rerun: Trial) -> str | None:
    """The first way the rerun's trial differs from the record's (identity, then the phases in
    order, then each phase's columns), in words; None if it does not."""
    for c in IDENTITY:
        if float_or_str(record.identity[c]) != float_or_str(rerun.identity[c]):
            return f"{c} {record.identity[c]} in the record, {rerun.identity[c]} in the rerun"
    if sorted(record.phases) != sorted(rerun.phases):
        return (f"test phases after {_span(record.phases)} training games in the record, "
                f"after {_span(rerun.phases)} in the rerun")
    for phase in sorted(record.phases):
        a, b = record.phases[phase], rerun.phases[phase]
        for c in (*RESULTS, *SHAPE):
            if c in a and c in b and float(a[c]) != float(b[c]):
                return f"after {phase} training games: {c} {a[c]} in the record, {b[c]} in the rerun"
    return None


def float_or_str(value: str):
    """A CSV cell as a number where it is one (``1.0`` and ``1`` are one Pr), else as text."""
    try:
        return float(value)
    except ValueError:
        return value


def _span(phases) -> str:
    ps = sorted(phases)
    return f"{ps[0]}..{ps[-1]} ({len(ps)})" if ps else "none"


def compare(record: dict[str, Trial], rerun: dict[str, Trial]) -> Comparison:
    """Every trial of ``rerun`` against the trial of the same key in ``record`` (both
    :func:`read_trials`'s)."""
    out = Comparison(not_rerun=len(record.keys() - rerun.keys()))
    for key in sorted(rerun):
        if key not in record:
            out.missing.append(key)
            continue
        diff = first_difference(record[key], rerun[key])
        if diff is None:
            out.equal.append(key)
            out.phases += len(rerun[key].phases)
        else:
            out.differing[key] = diff
    return out


def describe(t: Trial) -> str:
    """A trial's configuration and seed in words."""
    i = t.identity
    return (f"{i['learner']} {i['reading']} Opponent({i['opponent_pr']}) {i['team_size']}v{i['team_size']} "
            f"seed {i['seed']} ({i['protocol']})")


def summary(result: Comparison, rerun: dict[str, Trial]) -> list[str]:
    """The comparison in lines: the count, then each trial that differs or is missing."""
    n = len(rerun)
    lines = [f"{len(result.equal)} of {n} trials of the rerun equal the record ({result.phases} test phases); "
             f"{len(result.differing)} differ, {len(result.missing)} are not in the record; "
             f"{result.not_rerun} trials of the record were not rerun"]
    lines += [f"differs: {key} {describe(rerun[key])}: {why}" for key, why in result.differing.items()]
    lines += [f"not in the record: {key} {describe(rerun[key])}" for key in result.missing]
    return lines


def main(argv: list[str] | None = None) -> int:
    """``python -m orchestration.compare RECORD RERUN``: 0 all equal, 1 not, 2 bad input."""
    parser = argparse.ArgumentParser(prog="python -m orchestration.compare", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("record", help="the results CSV of record, e.g. docs/paper/results.csv")
    parser.add_argument("rerun", help="the rerun's results CSV (stage=export of its store)")
    args = parser.parse_args(argv)
    try:
        record, rerun = read_trials(args.record), read_trials(args.rerun)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    result = compare(record, rerun)
    print("\n".join(summary(result, rerun)))
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
