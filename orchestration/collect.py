"""MLflow records -> tidy rows -> (seeds x phases) arrays per cell of the grid, and the paper's
own numbers (paper section 4, Figures 3-4 and Tables 1-2; the records: docs/reading.md §5.4).
:func:`read_results` reads the same rows back from a results CSV (``stage=export``'s).

:func:`collect` reads every FINISHED trial run of an experiment into one row per test phase
(``COLUMNS``); :func:`cells` groups the rows into one :class:`Cell` per (protocol, team size,
learner, opponent Pr). ``paper_reference.yaml`` holds the paper's table values and the shape of
its test phase. Labels: a learner of a reading shown beside another is ``"learner [reading]"``
(:func:`side_by_side`, :func:`method`).
"""

from __future__ import annotations

import csv
import functools
import importlib.resources
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import yaml

from orchestration.tracking import check_tracking_uri, open_client, run_behaviour, search_runs

REFERENCE = Path(__file__).with_name("paper_reference.yaml")
PAPER_PRS = (0.0, 0.25, 0.5, 0.75, 1.0)
COLUMNS = ("learner", "opponent_pr", "team_size", "protocol", "seed", "games", "goals_for", "goals_against", "points",
           "reading", "train_goals_for_mean", "run_id")


def collect(tracking_uri: str, experiment: str) -> list[dict]:
    """Tidy rows (dicts with COLUMNS) of every test phase of every FINISHED trial run, the
    newest run of each cell and seed; besides COLUMNS each row has ``behaviour``, ``restarts``
    (the run's ``restarts`` metric at that step, None if not logged), ``trial_key``,
    ``test_games`` and ``game_steps``."""
    check_tracking_uri(tracking_uri)
    client = open_client(tracking_uri)  # (a store a starting sweep is creating: once complete)
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        raise ValueError(f"mlflow.experiment: {experiment!r} does not exist in {tracking_uri}")
    runs = search_runs(client, exp.experiment_id, "tags.kind = 'trial' and attributes.status = 'FINISHED'")
    # one run per cell and seed: a trial rerun under a newer BEHAVIOUR has two finished runs,
    # and so has a cell run with two configurations the tags do not tell apart; the newest counts
    newest: dict[tuple, object] = {}
    others = 0
    for r in sorted(runs, key=lambda r: (run_behaviour(r), r.info.start_time)):
        t = r.data.tags
        key = tuple(t.get(k, "") for k in ("protocol", "team_size", "learner", "opponent_pr", "reading", "seed"))
        if key in newest and newest[key].data.tags.get("trial_key") != t.get("trial_key") \
                and run_behaviour(newest[key]) == run_behaviour(r):
            others += 1
        newest[key] = r
    if others:
        print(f"warning: {others} finished trial run(s) share protocol, team, learner, opponent, reading and "
              f"seed with a later run of another configuration; only the later counts (compare configurations "
              f"as readings or in separate experiments)", file=sys.stderr)
    rows = []
    for r in newest.values():
        tags = r.data.tags
        shape = phase_shape(r.data.params)
        hist = {name: {int(m.step): m.value for m in client.get_metric_history(r.info.run_id, name)}
                for name in ("test_points", "test_goals_for", "test_goals_against", "restarts")}
        for games in sorted(hist["test_points"]):
            rows.append({"learner": tags["learner"], "opponent_pr": float(tags["opponent_pr"]),
                         "team_size": int(tags["team_size"]), "protocol": tags.get("protocol", "?"),
                         "seed": int(tags["seed"]), "games": games,
                         "goals_for": int(hist["test_goals_for"][games]),
                         "goals_against": int(hist["test_goals_against"][games]),
                         "points": int(hist["test_points"][games]), "reading": tags.get("reading", "default"),
                         "restarts": _int_or_none(hist["restarts"].get(games)), "trial_key": tags.get("trial_key", ""),
                         "behaviour": run_behaviour(r), **shape,
                         "train_goals_for_mean": r.data.metrics.get("train_goals_for_mean", float("nan")),
                         "run_id": r.info.run_id})
    if not rows:
        raise ValueError(f"mlflow.experiment: {experiment!r} has no finished trials in {tracking_uri}")
    rows.sort(key=lambda x: tuple(x[c] for c in COLUMNS))
    return rows


def _int_or_none(value):
    return None if value is None else int(value)


#: the results CSV's columns (``stage=export`` writes them, :func:`read_results` reads them back)
RESULT_COLUMNS = ("learner", "reading", "opponent_pr", "team_size", "seed", "training_games", "goals_for",
                  "goals_against", "points", "restarts", "protocol", "behaviour", "trial_key", "run_id",
                  "test_games", "game_steps")
#: the columns a results file must have (the phase's shape may come from its protocol instead)
REQUIRED_COLUMNS = RESULT_COLUMNS[:-2]


def results_file(path, label: str = "") -> tuple[list[str], list[dict]]:
    """The column names and rows (dicts of the cells' text) of a results CSV (``stage=export``'s),
    checked to be one: ValueError (one line, after ``label``) for a missing file or a missing
    column (:data:`REQUIRED_COLUMNS`)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{label}{str(path)!r} is not a file (allowed: a CSV written by stage=export)")
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        need = [c for c in REQUIRED_COLUMNS if c not in (reader.fieldnames or [])]
        if need:
            raise ValueError(f"{label}{str(path)!r} lacks the column(s) {', '.join(need)} "
                             f"(allowed: a CSV written by stage=export)")
        return list(reader.fieldnames), list(reader)


def read_results(path) -> list[dict]:
    """The rows of a results CSV (``stage=export``'s, e.g. ``docs/paper/results.csv``) in
    :func:`collect`'s form, so that every report part works from the file as from MLflow.

    ``test_games`` and ``game_steps`` (the shape of a test phase) come from the file where it
    has them, else from the protocol's configuration (``conf/protocol/<name>.yaml``: its
    ``test_games`` and ``t_end``, the simulator's ``t_end`` where that is null). Raises
    ValueError (one line) for a missing file, a missing column or an empty file."""
    rows = []
    for r in results_file(path, "report.results: ")[1]:
        shape = ({"test_games": int(r["test_games"]), "game_steps": int(r["game_steps"])}
                 if r.get("test_games") and r.get("game_steps") else protocol_shape(r["protocol"]))
        rows.append({"learner": r["learner"], "opponent_pr": float(r["opponent_pr"]),
                     "team_size": int(r["team_size"]), "protocol": r["protocol"], "seed": int(r["seed"]),
                     "games": int(r["training_games"]), "goals_for": int(r["goals_for"]),
                     "goals_against": int(r["goals_against"]), "points": int(r["points"]),
                     "reading": r["reading"], "restarts": _int_or_none(r["restarts"] or None),
                     "trial_key": r["trial_key"], "behaviour": int(r["behaviour"]), **shape,
                     "train_goals_for_mean": float("nan"), "run_id": r["run_id"]})
    if not rows:
        raise ValueError(f"report.results: {str(path)!r} has no rows")
    rows.sort(key=lambda x: tuple(x[c] for c in COLUMNS))
    return rows


@functools.lru_cache(maxsize=None)
def protocol_shape(name: str) -> dict:
    """``test_games`` per phase and ``game_steps`` per game of a protocol of ``conf/protocol/``
    (its ``t_end``, else the simulator's default game length; None where the protocol is unknown)."""
    conf = Path(str(importlib.resources.files("orchestration.conf")))  # package data, as Hydra finds it
    try:
        proto = yaml.safe_load((conf / "protocol" / f"{name}.yaml").read_text())
    except OSError:
        return {"test_games": None, "game_steps": None}
    steps = proto.get("t_end")
    if steps is None:
        from soccer.config import SimConf  # the simulator's defaults live beside it

        steps = SimConf().t_end
    return {"test_games": proto.get("test_games"), "game_steps": int(steps)}


def phase_shape(params: dict) -> dict:
    """``test_games`` per test phase and ``game_steps`` per game of a trial run, from its
    params (None where the run does not have them)."""
    def number(key):
        value = params.get(key)
        return None if value in (None, "None", "null", "") else int(float(value))

    steps = number("protocol.t_end")
    return {"test_games": number("protocol.test_games"),
            "game_steps": steps if steps is not None else number("sim.t_end")}


@dataclass
class Cell:
    """One (protocol, team size, learner, opponent Pr) cell of the grid."""

    games: np.ndarray  # int (phases,)
    points: np.ndarray  # float (seeds, phases)
    goals_for: np.ndarray
    goals_against: np.ndarray
    seeds: list
    shape: Optional[tuple] = None  # (test games per phase, steps per game) if all rows agree
    test_games: Optional[np.ndarray] = None  # float (seeds,): each seed's run's test games per phase, NaN unknown
    restarts: Optional[np.ndarray] = None  # int (seeds, phases): restarts so far (CMAC model), None if not recorded

    @property
    def n(self) -> int:
        return len(self.seeds)


def cells(rows: list[dict]) -> dict[tuple, Cell]:
    """Group rows by (protocol, team_size, learner, opponent_pr); seeds x phases matrices over
    the phases every seed of the cell has, and each seed's test games per phase (its run's
    recorded ``protocol.test_games``)."""
    by: dict[tuple, dict[int, dict[int, dict]]] = defaultdict(lambda: defaultdict(dict))
    for r in rows:
        by[(r["protocol"], r["team_size"], r["learner"], r["opponent_pr"])][r["seed"]][r["games"]] = r
    out = {}
    for key, seeds in by.items():
        common = sorted(set.intersection(*(set(p) for p in seeds.values())))
        order = sorted(seeds)
        mat = {c: np.array([[seeds[s][g][c] for g in common] for s in order], np.float64)
               for c in ("points", "goals_for", "goals_against")}
        shapes = {(r.get("test_games"), r.get("game_steps")) for phases in seeds.values() for r in phases.values()}
        shape = shapes.pop() if len(shapes) == 1 else None
        test_games = np.array([_or_nan(next(iter(seeds[s].values())).get("test_games")) for s in order])
        restarts = [[seeds[s][g].get("restarts") for g in common] for s in order]
        out[key] = Cell(np.array(common), mat["points"], mat["goals_for"], mat["goals_against"], order,
                        shape if shape is not None and None not in shape else None, test_games,
                        None if any(x is None for row in restarts for x in row) else np.array(restarts, np.int64))
    return out


def _or_nan(value) -> float:
    return float("nan") if value is None else float(value)


@functools.lru_cache(maxsize=1)
def _reference_file() -> dict:
    with open(REFERENCE) as f:
        return yaml.safe_load(f)


def load_reference() -> dict:
    ref = _reference_file()
    return {int(ts): {ln: {float(pr): v for pr, v in d.items()} for ln, d in t.items()} for ts, t in ref["tables"].items()}


def paper_test_phase() -> dict:
    """The shape of the paper's test phase: ``test_games`` per phase, ``game_steps`` per game."""
    return dict(_reference_file()["test_phase"])


def side_by_side(rows: list[dict], readings: list[str]) -> list[dict]:
    """The rows of ``readings``; with more than one, every learner of a reading after the first
    is labelled ``"learner [reading]"`` so that figures draw it as its own line and tables as
    its own rows (its baseline: ``"random [reading]"`` if that reading ran one, else ``random``)."""
    out = []
    for r in rows:
        if r["reading"] not in readings:
            continue
        if len(readings) > 1 and r["reading"] != readings[0]:
            r = dict(r, learner=f"{r['learner']} [{r['reading']}]")
        out.append(r)
    return out


def method(label: str) -> str:
    """The learner of a (possibly reading-labelled) row: ``"cmac_model [polar]"`` -> ``"cmac_model"``."""
    return label.split(" [", 1)[0]
