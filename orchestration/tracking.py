"""The one MLflow writer of a sweep (docs/reading.md §5.4).

Only the driver process writes. Records: one parent run per configuration (learner,
opponent.pr, team.size, protocol and every other key of the resolved configuration), one child
run per trial (tag ``mlflow.parentRunId``). Child tags ``learner``, ``opponent_pr``,
``team_size``, ``seed``, ``trial_key``, ``behaviour``; child metrics ``test_points``,
``test_goals_for``, ``test_goals_against``, ``restarts`` with step = training games
completed; parent metric ``points_mean`` (over the seeds finished so far) per step, and
``seeds_finished``. Params: the resolved configuration, flattened.

``points_mean`` is written once per step: when the sweep's last seed of the configuration
finishes, or when its parent run ends before that (a stopped sweep, a failed trial). MLflow
keeps every value ever logged at a step and its charts draw them all, so re-logging the mean
at each seed's finish drew a vertical zigzag per step (and the UI fetches at most 320 values a
line, fewer than 20 seeds × 20 steps). ``seeds_finished`` counts the seeds as they finish.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from collections import defaultdict
from pathlib import Path
from urllib.parse import urlparse

from omegaconf import DictConfig, OmegaConf

from orchestration.identity import BEHAVIOUR, trial_config
from orchestration.locks import store_lock, take_lease

FINISHED, FAILED, KILLED, RUNNING = "FINISHED", "FAILED", "KILLED", "RUNNING"
POLICY_FINAL = "policy_final.npz"


def policy_artifact(games: int | None) -> str:
    """The artifact name of a trial's kept policy: the final one (``games`` None), or the one
    after ``games`` training games (``mlflow.policies=every_phase``)."""
    return POLICY_FINAL if games is None else f"policy_phase_{int(games):05d}.npz"


def flatten(d: dict, prefix: str = "") -> dict[str, str]:
    """{'a': {'b': 1}} -> {'a.b': '1'} (MLflow params are strings)."""
    out: dict[str, str] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = json.dumps(v) if isinstance(v, (list, tuple)) else str(v)
    return out


def config_key(cfg: DictConfig) -> str:
    """A hash of the resolved configuration that determines results (one parent run each)."""
    return hashlib.sha256(json.dumps(trial_config(cfg), sort_keys=True).encode()).hexdigest()[:16]


def check_tracking_uri(uri: str) -> None:
    """Raise ValueError (one line) if ``uri`` cannot be opened; writes nothing."""
    parsed = urlparse(uri)
    if parsed.scheme == "sqlite":
        path = uri[len("sqlite:///"):] if uri.startswith("sqlite:///") else ""
        if not path:
            raise ValueError(f"mlflow.tracking_uri: {uri!r} is not allowed (allowed: sqlite:///PATH, a directory, or http(s)://)")
        folder = Path(path).resolve().parent
        if not folder.is_dir() or not os.access(folder, os.W_OK):
            raise ValueError(f"mlflow.tracking_uri: {uri!r} cannot be opened (folder {folder} missing or not writable)")
        if Path(path).exists() and not os.access(path, os.R_OK | os.W_OK):
            raise ValueError(f"mlflow.tracking_uri: {uri!r} cannot be opened (not readable and writable)")
    elif parsed.scheme in ("http", "https"):
        import urllib.request

        try:
            urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=5)
        except Exception as exc:
            raise ValueError(f"mlflow.tracking_uri: {uri!r} cannot be opened ({exc})") from None
    elif parsed.scheme in ("", "file"):
        folder = Path(parsed.path if parsed.scheme else uri).resolve()
        parent = folder if folder.exists() else folder.parent
        if not parent.is_dir() or not os.access(parent, os.W_OK):
            raise ValueError(f"mlflow.tracking_uri: {uri!r} cannot be opened (not a writable folder)")
    else:
        raise ValueError(f"mlflow.tracking_uri: {uri!r} is not allowed (allowed: sqlite:///PATH, a directory, or http(s)://)")


def open_client(uri: str):
    """An ``MlflowClient`` to read the store at ``uri`` (checked by :func:`check_tracking_uri`
    first), opened under :func:`~orchestration.locks.store_lock` (``create=False``) so that a store a starting
    sweep is creating is read once it is complete. Raises ValueError (one line) for a SQLite
    store that does not exist: a reader neither creates one nor races a sweep creating it."""
    from mlflow.tracking import MlflowClient

    quiet_mlflow_logs()
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///"):]).exists():
        raise ValueError(f"mlflow.tracking_uri: {uri!r} has no MLflow store yet (run a sweep first)")
    with store_lock(uri, create=False):
        return MlflowClient(uri)


def search_runs(client, experiment: str, filter_string: str) -> list:
    """Every run of experiment id ``experiment`` that ``filter_string`` selects (MLflow returns
    at most 1000 a page: every page, in MLflow's order)."""
    runs, token = [], None
    while True:
        page = client.search_runs([experiment], filter_string, max_results=1000, page_token=token)
        runs.extend(page)
        token = page.token
        if not token:
            return runs


def experiment_id(client, name: str) -> str:
    """The id of experiment ``name``, created if missing. Two processes may both find it
    missing on a tracking server (no :func:`~orchestration.locks.store_lock` there): the one that loses the
    creation reads the winner's."""
    from mlflow.exceptions import MlflowException

    exp = client.get_experiment_by_name(name)
    if exp is not None:
        return exp.experiment_id
    try:
        return client.create_experiment(name)
    except MlflowException as exc:
        if exc.error_code != "RESOURCE_ALREADY_EXISTS":
            raise
        return client.get_experiment_by_name(name).experiment_id


def ui_hint(tracking_uri: str, experiment_id: str, server: str = "http://127.0.0.1:5000") -> tuple[str | None, str]:
    """How to see an experiment's runs as charts in the MLflow UI: the ``mlflow server``
    command for a local store (absolute path: it works from any folder; None for a tracking
    server), and the URL of the experiment's runs view in chart mode (each metric, e.g.
    ``points_mean``, one chart, a line per parent run).

    ``workflowType=machine_learning`` is MLflow 3's "Model training" switch: without it a
    new browser opens an experiment on the GenAI page ("send your first trace")."""
    view = f"#/experiments/{experiment_id}/runs?workflowType=machine_learning&compareRunsMode=CHART"
    parsed = urlparse(tracking_uri)
    if parsed.scheme in ("http", "https"):
        return None, f"{tracking_uri.rstrip('/')}/{view}"
    if parsed.scheme == "sqlite":
        store = "sqlite:///" + str(Path(tracking_uri[len("sqlite:///"):]).resolve())
    else:
        store = str(Path(parsed.path if parsed.scheme else tracking_uri).resolve())
    host, port = urlparse(server).hostname, urlparse(server).port
    return f"mlflow server --backend-store-uri {store} --host {host} --port {port} --workers 1", f"{server}/{view}"


def quiet_mlflow_logs() -> None:
    for name in ("alembic", "mlflow", "sqlalchemy"):
        logging.getLogger(name).setLevel(logging.WARNING)


class Tracker:
    """The sweep's MLflow writer. Metrics are buffered and written in batches by :meth:`flush`.

    Opening it creates the store and the experiment if needed (under :func:`~orchestration.locks.store_lock`) and,
    if no other sweep holds the store (:func:`~orchestration.locks.take_lease`), marks runs left RUNNING by an
    interrupted driver FAILED (:attr:`stale_marked`). :meth:`close` ends the lease."""

    def __init__(self, tracking_uri: str, experiment: str):
        from mlflow.tracking import MlflowClient

        quiet_mlflow_logs()
        check_tracking_uri(tracking_uri)
        with store_lock(tracking_uri):
            self.client = MlflowClient(tracking_uri)
            self.experiment_id = experiment_id(self.client, experiment)
            self._lease, alone = take_lease(tracking_uri)
            # only a sweep that starts alone knows that RUNNING runs have no live driver
            self.stale_marked = self.mark_stale_runs() if alone else 0
        self._buffer: dict[str, list] = defaultdict(list)
        self._points: dict[str, dict[str, dict[int, int]]] = defaultdict(dict)
        self._expected: dict[str, set[str]] = {}  # parent -> trial keys of this sweep's seeds
        self._unlogged: set[str] = set()  # parents with finished seeds not yet in points_mean
        self._open: set[str] = set()  # runs this writer set RUNNING and has not ended

    def close(self) -> None:
        """Give up the store's sweep lease (a later sweep may then mark stale runs)."""
        if self._lease is not None:
            self._lease.close()
            self._lease = None

    # ---- queries -------------------------------------------------------------------------
    def _search(self, filter_string: str) -> list:
        return search_runs(self.client, self.experiment_id, filter_string)

    def finished_trials(self) -> dict[str, object]:
        """trial_key -> the FINISHED child run of the current :data:`BEHAVIOUR` (resume skips
        these trials; one finished under an older version runs again)."""
        runs = self._search(f"attributes.status = '{FINISHED}' and tags.kind = 'trial'")
        return {r.data.tags["trial_key"]: r for r in runs if run_behaviour(r) == BEHAVIOUR}

    def mark_stale_runs(self) -> int:
        """Runs left RUNNING by an interrupted driver are marked FAILED; returns how many."""
        stale = self._search(f"attributes.status = '{RUNNING}'")
        for r in stale:
            if r.data.tags.get("kind") in ("trial", "config"):
                self.client.set_terminated(r.info.run_id, FAILED)
        return len(stale)

    # ---- runs ------------------------------------------------------------------------------
    def parent_run(self, cfg: DictConfig, keys: set[str]) -> str:
        """The configuration's parent run (reused on resume), status RUNNING; ``keys``: the trial
        keys of its seeds (its mean points are logged once all of them finished)."""
        run_id = self._parent_run(cfg)
        self._expected[run_id] = set(keys)
        return run_id

    def _parent_run(self, cfg: DictConfig) -> str:
        key = config_key(cfg)
        found = self._search(f"tags.config_key = '{key}' and tags.kind = 'config'")
        if found:
            run_id = found[0].info.run_id
            self.client.update_run(run_id, status=RUNNING)
            self._open.add(run_id)
            for r in self._search(f"tags.mlflow.parentRunId = '{run_id}' and attributes.status = '{FINISHED}'"):
                if run_behaviour(r) != BEHAVIOUR:  # rerun by this sweep; its new record counts
                    continue
                self._points[run_id][r.data.tags["trial_key"]] = {
                    int(m.step): int(m.value) for m in self.client.get_metric_history(r.info.run_id, "test_points")}
            return run_id
        name = f"{cfg.learner.name} pr={cfg.opponent.pr:g} team={cfg.team.size} {cfg.protocol.name}"
        if cfg.reading != "default":
            name += f" {cfg.reading}"
        run = self.client.create_run(self.experiment_id, run_name=name, tags={
            "kind": "config", "config_key": key, "learner": cfg.learner.name,
            "opponent_pr": f"{float(cfg.opponent.pr):g}", "team_size": str(cfg.team.size),
            "protocol": cfg.protocol.name, "reading": cfg.reading})
        self._open.add(run.info.run_id)
        self._log_params(run.info.run_id, trial_config(cfg))
        return run.info.run_id

    def _log_params(self, run_id: str, config: dict, extra: dict | None = None) -> None:
        from mlflow.entities import Param

        params = [Param(k, v[:6000]) for k, v in flatten(config).items()]
        params += [Param(k, str(v)) for k, v in (extra or {}).items()]
        for i in range(0, len(params), 100):
            self.client.log_batch(run_id, params=params[i:i + 100])

    def start_child(self, parent_id: str, cfg: DictConfig, seed: int, trial_key: str, attempt: str) -> str:
        run = self.client.create_run(self.experiment_id, run_name=f"seed {seed}", tags={
            "kind": "trial", "mlflow.parentRunId": parent_id, "learner": cfg.learner.name,
            "opponent_pr": f"{float(cfg.opponent.pr):g}", "team_size": str(cfg.team.size),
            "seed": str(seed), "trial_key": trial_key, "behaviour": str(BEHAVIOUR), "attempt": attempt,
            "protocol": cfg.protocol.name,
            "reading": cfg.reading})
        self._open.add(run.info.run_id)
        self._log_params(run.info.run_id, trial_config(cfg), {"seed": seed})
        return run.info.run_id

    def log_phase(self, run_id: str, phase: dict) -> None:
        from mlflow.entities import Metric

        ts = int(time.time() * 1000)
        step = int(phase["games"])
        for key, name in (("points", "test_points"), ("goals_for", "test_goals_for"),
                          ("goals_against", "test_goals_against"), ("restarts", "restarts")):
            self._buffer[run_id].append(Metric(name, float(phase[key]), ts, step))

    def flush(self) -> None:
        for run_id, metrics in list(self._buffer.items()):
            for i in range(0, len(metrics), 1000):
                self.client.log_batch(run_id, metrics=metrics[i:i + 1000])
        self._buffer.clear()

    def finish_child(self, run_id: str, parent_id: str, record: dict, config: dict | None = None) -> None:
        """Summary metrics, the record (``trial.json``), the resolved configuration
        (``config.yaml``) and the kept policies (``policy_*.npz``), then FINISHED."""
        import tempfile

        from mlflow.entities import Metric

        self.flush()
        policies = record.pop("policies", {}) or {}
        with tempfile.TemporaryDirectory() as tmp:
            if config is not None:
                (Path(tmp) / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.create(config)))
            for games, blob in policies.items():
                (Path(tmp) / policy_artifact(None if games == "final" else int(games))).write_bytes(blob)
            if any(Path(tmp).iterdir()):
                self.client.log_artifacts(run_id, tmp)
        ts = int(time.time() * 1000)
        phases = record["phases"]
        summary = dict(trial_summary(record), wall_s=record["wall_s"],
                       train_goals_for_mean=_mean(record["train"]["goals_for"]),
                       train_goals_against_mean=_mean(record["train"]["goals_against"]))
        self.client.log_batch(run_id, metrics=[Metric(k, float(v), ts, 0) for k, v in summary.items()])
        self.client.log_dict(run_id, record, "trial.json")
        self.client.set_terminated(run_id, FINISHED)
        self._open.discard(run_id)
        finished = self._points[parent_id]
        finished[record["trial_key"]] = {p["games"]: p["points"] for p in phases}
        self._unlogged.add(parent_id)
        self.client.log_batch(parent_id, metrics=[Metric("seeds_finished", float(len(finished)), ts, 0)])
        if self._expected.get(parent_id, set()) <= finished.keys():
            self._log_points_mean(parent_id)

    def _log_points_mean(self, parent_id: str) -> None:
        """``points_mean`` at every step over the parent's finished seeds (see the module)."""
        from mlflow.entities import Metric

        per_step: dict[int, list[int]] = defaultdict(list)
        for phases in self._points[parent_id].values():
            for step, pts in phases.items():
                per_step[step].append(pts)
        ts = int(time.time() * 1000)
        metrics = [Metric("points_mean", sum(v) / len(v), ts, step) for step, v in sorted(per_step.items())]
        self.client.log_batch(parent_id, metrics=metrics)
        self._unlogged.discard(parent_id)

    def end_run(self, run_id: str, status: str) -> None:
        self.flush()
        if run_id in self._unlogged:  # a parent ending before all its seeds finished
            self._log_points_mean(run_id)
        self.client.set_terminated(run_id, status)
        self._open.discard(run_id)

    def is_open(self, run_id: str) -> bool:
        """Whether this writer set ``run_id`` RUNNING and has not ended it."""
        return run_id in self._open

    def end_open_runs(self, status: str) -> None:
        """End every run this writer left RUNNING (a stopped sweep: parents and trials)."""
        for run_id in sorted(self._open):
            self.end_run(run_id, status)


def run_behaviour(run) -> int:
    """The :data:`orchestration.identity.BEHAVIOUR` a trial run was made with (a run without the
    tag: 1, the first version)."""
    return int(run.data.tags.get("behaviour", "1"))


SUMMARY_KEYS = ("final_points", "best_goals_for", "best_goals_against", "best_goal_difference", "restarts_total")


def trial_summary(record: dict) -> dict[str, float]:
    """Final points and the best test phase (largest goals for - against) of a trial record."""
    phases = record["phases"]
    best = max(phases, key=lambda p: p["goals_for"] - p["goals_against"])
    return {"final_points": phases[-1]["points"], "best_goals_for": best["goals_for"],
            "best_goals_against": best["goals_against"],
            "best_goal_difference": best["goals_for"] - best["goals_against"],
            "restarts_total": record["restarts"]}


def _mean(values: list) -> float:
    return sum(values) / len(values) if values else 0.0
