"""The farm: every (configuration, seed) trial of a sweep is one Ray task in one queue
(docs/reading.md §4). Test phases stream to the driver through a queue actor and from there to
MLflow (:mod:`orchestration.tracking`, the one writer) while the trials run.

Resume: trials whose ``trial_key`` already has a FINISHED child run are skipped; runs left
RUNNING by an interrupted driver are marked FAILED by the next sweep that starts while no other
sweep writes to the store, and their trials rerun. Sweeps may start together on one store, new
or not (:func:`orchestration.locks.store_lock`). A task whose
worker or node dies is retried by Ray (``ray.max_retries``); each attempt gets its own child
run and a superseded attempt's run is marked FAILED, so a sweep ends with exactly one
FINISHED child per trial. Ctrl-C cancels the queue and leaves no run RUNNING.
"""

from __future__ import annotations

import contextlib
import os
import socket
import time
import uuid
from dataclasses import dataclass, field
from typing import Optional

from omegaconf import DictConfig, OmegaConf

from orchestration.inbox import Inbox
from orchestration.progress import Progress
from orchestration.signals import Stop, deferred_stop
from orchestration.spec import TrialSpec
from orchestration.tracking import FAILED, FINISHED, KILLED, SUMMARY_KEYS, Tracker, check_tracking_uri, trial_summary


@dataclass
class Trial:
    index: int  # configuration index in the sweep
    seed: int
    key: str
    run_id: Optional[str] = None
    attempt: Optional[str] = None
    logged: set = field(default_factory=set)  # test phases (games) of this attempt already logged
    state: str = "queued"  # queued | running | done | failed | skipped
    record: Optional[dict] = None


@dataclass
class SweepResult:
    """Per configuration and seed: the trial record (None for resumed trials) and its summary
    (:func:`orchestration.tracking.trial_summary`, read back from MLflow for resumed ones)."""

    records: list[list[Optional[dict]]]
    summaries: list[list[Optional[dict]]]
    done: int = 0
    skipped: int = 0
    failed: int = 0
    wall_s: float = 0.0
    max_running: int = 0  # most trials that ran at the same time (worker clocks)
    failures: list[str] = field(default_factory=list)
    experiment_id: str = ""  # the MLflow experiment the sweep wrote to


def _worker_trial(spec: TrialSpec, seed: int, key: str, queue, keep_policies: str = "none"
                  ) -> tuple[str, dict, tuple[float, float]]:
    """Body of a Ray task: announce the attempt of trial ``key`` (``spec`` and ``seed``, as the
    driver checked them), run the trial, stream its test phases.

    Events are sent without waiting for the queue actor: a task blocked in ``ray.get`` lends
    its CPU to the scheduler, which would start more trials than there are cores. Actor calls
    from one caller arrive in order; the driver completes any phase still missing from the
    returned record."""
    # here, not at the top: the driver imports this module without numba and the learners
    from orchestration.trial import run_trial

    attempt = uuid.uuid4().hex[:12]

    def send(event) -> None:
        queue.put.remote(event)

    started = time.time()
    send(("start", key, attempt, os.getpid()))
    record = run_trial(spec, seed, lambda phase: send(("phase", key, attempt, phase)), keep_policies)
    return attempt, record, (started, time.time())


def check_ray_address(address: Optional[str]) -> None:
    """Raise ValueError (one line) if a ``host:port`` / ``ray://host:port`` address does not
    answer; ``None`` (local Ray) and ``auto`` are checked by ``ray.init`` itself."""
    if address in (None, "", "auto", "local"):
        return
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    try:
        with socket.create_connection((host, int(port)), timeout=3):
            pass
    except (OSError, ValueError) as exc:
        raise ValueError(f"ray.address: {address!r} cannot be reached ({exc})") from None


def connect_ray(ray_cfg: DictConfig) -> None:
    """Join the cluster at ``ray.address`` or start a quiet local Ray on all (or
    ``ray.num_cpus``) cores. Raises ValueError with one line if the address does not work."""
    import ray

    if ray.is_initialized():
        return
    address = ray_cfg.address
    check_ray_address(address)
    kwargs = dict(include_dashboard=False, logging_level="ERROR", log_to_driver=False,
                  configure_logging=True)
    os.environ.setdefault("RAY_DEDUP_LOGS", "0")
    try:
        if address in (None, "", "local"):
            # "local": always a private Ray, never a cluster some other process started here
            ray.init(address="local", num_cpus=ray_cfg.num_cpus,
                     object_store_memory=int(ray_cfg.object_store_mb) * 2**20, **kwargs)
        else:
            ray.init(address=address, **kwargs)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ValueError(f"ray.address: {address!r} cannot be reached ({str(exc).splitlines()[0]})") from None


def check_sweep(cfgs: list[DictConfig]) -> None:
    """Settings that one sweep must share (one Ray, one MLflow store)."""
    for c in cfgs[1:]:
        for key in ("mlflow", "ray"):
            if OmegaConf.to_container(c[key]) != OmegaConf.to_container(cfgs[0][key]):
                raise ValueError(f"{key}: all configurations of one sweep must use the same {key} settings")


def run_sweep(cfgs: list[DictConfig], specs: list[TrialSpec], progress: bool = True) -> SweepResult:
    """Run every trial of every configuration through one Ray queue, tracked in MLflow.

    ``specs``: each configuration of ``cfgs`` as :func:`orchestration.config.validate` checked
    it (what the workers run; ``cfgs`` give the driver its seeds, Ray and MLflow settings and
    the runs' parameters). Raises ValueError (one line) for an unreachable ``ray.address`` or an
    unusable ``mlflow.tracking_uri`` before anything is written."""
    if len(specs) != len(cfgs):
        raise ValueError(f"run_sweep: {len(cfgs)} configurations but {len(specs)} trial specs")
    check_sweep(cfgs)
    first = cfgs[0]
    check_tracking_uri(first.mlflow.tracking_uri)
    connect_ray(first.ray)
    with deferred_stop() as stop:
        return _SweepRun(cfgs, specs, stop, progress).run()


class _SweepRun:
    """One sweep on a connected Ray: its trials, their parent runs, the queue, the driver loop.

    A stop (:class:`~orchestration.signals.Stop`) is taken between MLflow calls, in :meth:`_setup` and in each poll
    of :meth:`_loop`; :meth:`_stop_cleanly` then cancels the queue and ends every run the
    tracker opened."""

    def __init__(self, cfgs: list[DictConfig], specs: list[TrialSpec], stop: Stop, progress: bool):
        import ray

        self.ray = ray
        self.cfgs, self.specs, self.stop, self.progress = cfgs, specs, stop, progress
        self.first = cfgs[0]
        self.t0 = time.perf_counter()
        self.tracker = Tracker(self.first.mlflow.tracking_uri, self.first.mlflow.experiment)
        self.trials: list[Trial] = []
        self.parents: dict[int, str] = {}  # configuration index -> its parent run
        self.by_key: dict[str, Trial] = {}  # the trials to run
        self.pending: dict = {}  # task ref -> trial
        self.display: Optional[Progress] = None
        self.spans: list[tuple[float, float]] = []
        self.containers = [OmegaConf.to_container(c, resolve=True) for c in cfgs]
        self.result = SweepResult(records=[[None] * int(c.seeds) for c in cfgs],
                                  summaries=[[None] * int(c.seeds) for c in cfgs],
                                  experiment_id=self.tracker.experiment_id)

    def run(self) -> SweepResult:
        try:
            self._setup()
            self._loop()
            self._finish()
        except KeyboardInterrupt:
            self._stop_cleanly()
            raise
        finally:
            self.tracker.close()
        return self.result

    def _take_stop(self) -> None:
        if self.stop.is_set():
            raise KeyboardInterrupt

    def _setup(self) -> None:
        """Trials and parent runs (resume: skip finished trials), the inbox, the tasks."""
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        tracker, cfgs = self.tracker, self.cfgs
        finished = tracker.finished_trials()
        for i, c in enumerate(cfgs):
            for s in range(int(c.seeds)):
                seed = int(c.seed_base) + s
                self.trials.append(Trial(i, seed, self.specs[i].trial_key(seed)))
        for t in self.trials:
            if t.key in finished:
                t.state = "skipped"
                metrics = finished[t.key].data.metrics
                self.result.summaries[t.index][t.seed - int(cfgs[t.index].seed_base)] = {
                    k: metrics.get(k, float("nan")) for k in SUMMARY_KEYS}
            else:
                self.by_key[t.key] = t
            if t.index not in self.parents:
                self._take_stop()  # (resuming a large store takes a while here)
                self.parents[t.index] = tracker.parent_run(
                    cfgs[t.index], {u.key for u in self.trials if u.index == t.index})
        self.result.skipped = sum(t.state == "skipped" for t in self.trials)

        ray = self.ray
        node = ray.get_runtime_context().get_node_id()
        self.queue = ray.remote(Inbox).options(
            num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(node, soft=False)).remote()
        task = ray.remote(_worker_trial).options(num_cpus=1, max_retries=int(self.first.ray.max_retries),
                                                retry_exceptions=False)
        keep = str(self.first.mlflow.policies)
        self.pending = {task.remote(self.specs[t.index], t.seed, t.key, self.queue, keep): t
                        for t in self.by_key.values()}
        self.display = Progress(len(self.trials), self.result.skipped, enabled=self.progress)

    def _handle(self, event) -> None:
        """One event from a task: an attempt starts (a child run), or a test phase (metrics)."""
        kind, key, attempt, payload = event
        t = self.by_key.get(key)
        if t is None or t.state in ("done", "failed"):
            return
        if kind == "start":
            if t.run_id is not None:  # a retry: the earlier attempt's run is superseded
                self.tracker.end_run(t.run_id, FAILED)
            t.attempt = attempt
            t.state = "running"
            t.logged = set()
            t.run_id = self.tracker.start_child(self.parents[t.index], self.cfgs[t.index], t.seed, key, attempt)
        elif kind == "phase" and attempt == t.attempt and payload["games"] not in t.logged:
            self.tracker.log_phase(t.run_id, payload)
            t.logged.add(payload["games"])

    def _drain(self) -> None:
        for ev in self.ray.get(self.queue.drain.remote()):  # (each poll: one actor call)
            self._handle(ev)

    def _record(self, ref) -> None:
        """A finished task: its record (any phase still missing from the events first), or
        its failure."""
        t = self.pending.pop(ref)
        result = self.result
        try:
            attempt, record, span = self.ray.get(ref)
            self.spans.append(span)
            self._drain()
            if t.run_id is None or attempt != t.attempt:
                self._handle(("start", t.key, attempt, None))
            for phase in record["phases"]:  # the record is complete; events may lag
                self._handle(("phase", t.key, attempt, phase))
            self.tracker.finish_child(t.run_id, self.parents[t.index], record, self.containers[t.index])
            t.state, t.record = "done", record
            result.done += 1
            slot = t.seed - int(self.cfgs[t.index].seed_base)
            result.records[t.index][slot] = record
            result.summaries[t.index][slot] = trial_summary(record)
        except Exception as exc:  # the task failed for good (retries used up, or a bug)
            if t.run_id is not None:
                self.tracker.end_run(t.run_id, FAILED)
            t.state = "failed"
            result.failed += 1
            result.failures.append(f"{self.cfgs[t.index].learner.name} seed {t.seed}: {str(exc).splitlines()[-1]}")

    def _loop(self) -> None:
        poll_s, flush_s = float(self.first.ray.poll_s), float(self.first.mlflow.flush_s)
        last_flush = time.monotonic()
        while self.pending:
            self._take_stop()  # between polls: no MLflow call is half done
            ready, _ = self.ray.wait(list(self.pending), num_returns=1, timeout=poll_s)
            self._drain()
            for ref in ready:
                self._record(ref)
            if time.monotonic() - last_flush > flush_s:
                self.tracker.flush()
                last_flush = time.monotonic()
            self.display.update(self.trials)

    def _complete(self, index: int) -> bool:
        return all(t.state in ("done", "skipped") for t in self.trials if t.index == index)

    def _finish(self) -> None:
        self.tracker.flush()
        for i, run_id in self.parents.items():
            self.tracker.end_run(run_id, FINISHED if self._complete(i) else FAILED)
        # a stop while the last trials were recorded: they are kept, and the caller still
        # learns of the stop (exit status 130, so a script stops too)
        self._take_stop()
        self.display.update(self.trials)
        self.display.close()
        self.ray.kill(self.queue)
        self.result.wall_s = time.perf_counter() - self.t0
        self.result.max_running = max_overlap(self.spans)

    def _stop_cleanly(self) -> None:
        self.stop.shield()  # a further signal must not cut the clean-up short
        for ref in self.pending:
            with contextlib.suppress(Exception):
                self.ray.cancel(ref, force=True)
        for i, run_id in self.parents.items():  # a configuration with every trial done stays FINISHED
            if self.tracker.is_open(run_id) and self._complete(i):
                self.tracker.end_run(run_id, FINISHED)
        self.tracker.end_open_runs(KILLED)
        if self.display is not None:
            self.display.close()


def max_overlap(spans: list[tuple[float, float]]) -> int:
    """Most intervals (start, end) open at one instant."""
    events = sorted([(a, 1) for a, _ in spans] + [(b, -1) for _, b in spans])
    best = level = 0
    for _, d in events:
        level += d
        best = max(best, level)
    return best
