"""The farm: every (configuration, seed) trial of a sweep is one Ray task in one queue
(SPEC section 4). Test phases stream to the driver through a queue actor and from there to
MLflow (:mod:`orchestration.tracking`, the one writer) while the trials run.

Resume: trials whose ``trial_key`` already has a FINISHED child run are skipped; runs left
RUNNING by an interrupted driver are marked FAILED and their trials rerun. A task whose
worker or node dies is retried by Ray (``ray.max_retries``); each attempt gets its own child
run and a superseded attempt's run is marked FAILED, so a sweep ends with exactly one
FINISHED child per trial. Ctrl-C cancels the queue and leaves no run RUNNING.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import threading
import time
import uuid
from dataclasses import dataclass, field
from typing import Optional

from omegaconf import DictConfig, OmegaConf

from orchestration.inbox import Inbox
from orchestration.tracking import FAILED, FINISHED, KILLED, SUMMARY_KEYS, Tracker, check_tracking_uri, trial_summary
from orchestration.trial import run_trial, trial_key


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


def _worker_trial(cfg_container: dict, seed: int, queue, keep_policies: str = "none"
                  ) -> tuple[str, dict, tuple[float, float]]:
    """Body of a Ray task: announce the attempt, run the trial, stream its test phases.

    Events are sent without waiting for the queue actor: a task blocked in ``ray.get`` lends
    its CPU to the scheduler, which would start more trials than there are cores. Actor calls
    from one caller arrive in order; the driver completes any phase still missing from the
    returned record."""
    cfg = OmegaConf.create(cfg_container)
    key = trial_key(cfg, seed)
    attempt = uuid.uuid4().hex[:12]

    def send(event) -> None:
        queue.put.remote(event)

    started = time.time()
    send(("start", key, attempt, os.getpid()))
    record = run_trial(cfg, seed, lambda phase: send(("phase", key, attempt, phase)), keep_policies)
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


def run_sweep(cfgs: list[DictConfig], progress: bool = True) -> SweepResult:
    """Run every trial of every configuration through one Ray queue, tracked in MLflow.

    ``cfgs`` must be validated (:func:`orchestration.config.validate`). Raises ValueError
    (one line) for an unreachable ``ray.address`` or an unusable ``mlflow.tracking_uri``
    before anything is written."""
    check_sweep(cfgs)
    first = cfgs[0]
    check_tracking_uri(first.mlflow.tracking_uri)
    connect_ray(first.ray)
    with _deferred_stop() as stop:
        return _sweep(cfgs, stop, progress)


def _sweep(cfgs: list[DictConfig], stop: _Stop, progress: bool = False) -> SweepResult:
    import ray
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    first = cfgs[0]
    t0 = time.perf_counter()
    tracker = Tracker(first.mlflow.tracking_uri, first.mlflow.experiment)
    trials: list[Trial] = []
    parents: dict[int, str] = {}
    pending: dict = {}
    display: Optional[_Progress] = None
    try:
        tracker.mark_stale_runs()
        finished = tracker.finished_trials()
        containers = [OmegaConf.to_container(c, resolve=True) for c in cfgs]
        for i, c in enumerate(cfgs):
            for s in range(int(c.seeds)):
                seed = int(c.seed_base) + s
                trials.append(Trial(i, seed, trial_key(c, seed)))
        by_key: dict[str, Trial] = {}
        for t in trials:
            if t.key in finished:
                t.state = "skipped"
            else:
                by_key[t.key] = t
            if t.index not in parents:
                if stop.is_set():  # (resuming a large store takes a while here)
                    raise KeyboardInterrupt
                parents[t.index] = tracker.parent_run(cfgs[t.index])
        result = SweepResult(records=[[None] * int(c.seeds) for c in cfgs],
                             summaries=[[None] * int(c.seeds) for c in cfgs])
        for t in trials:
            if t.state == "skipped":
                metrics = finished[t.key].data.metrics
                result.summaries[t.index][t.seed - int(cfgs[t.index].seed_base)] = {
                    k: metrics.get(k, float("nan")) for k in SUMMARY_KEYS}
        result.skipped = sum(t.state == "skipped" for t in trials)

        node = ray.get_runtime_context().get_node_id()
        queue = ray.remote(Inbox).options(
            num_cpus=0, scheduling_strategy=NodeAffinitySchedulingStrategy(node, soft=False)).remote()
        task = ray.remote(_worker_trial).options(num_cpus=1, max_retries=int(first.ray.max_retries),
                                                retry_exceptions=False)
        keep = str(first.mlflow.policies)
        poll_s, flush_s = float(first.ray.poll_s), float(first.mlflow.flush_s)  # (each poll: one actor call)
        pending = {task.remote(containers[t.index], t.seed, queue, keep): t for t in by_key.values()}
        display = _Progress(len(trials), result.skipped, enabled=progress)
        spans: list[tuple[float, float]] = []

        def handle(event) -> None:
            kind, key, attempt, payload = event
            t = by_key.get(key)
            if t is None or t.state in ("done", "failed"):
                return
            if kind == "start":
                if t.run_id is not None:  # a retry: the earlier attempt's run is superseded
                    tracker.end_run(t.run_id, FAILED)
                t.attempt = attempt
                t.state = "running"
                t.logged = set()
                t.run_id = tracker.start_child(parents[t.index], cfgs[t.index], t.seed, key, attempt)
            elif kind == "phase" and attempt == t.attempt and payload["games"] not in t.logged:
                tracker.log_phase(t.run_id, payload)
                t.logged.add(payload["games"])

        def drain() -> None:
            for ev in ray.get(queue.drain.remote()):
                handle(ev)

        last_flush = time.monotonic()
        while pending:
            if stop.is_set():  # the one place a stop is taken: no MLflow call is half done
                raise KeyboardInterrupt
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=poll_s)
            drain()
            for ref in ready:
                t = pending.pop(ref)
                try:
                    attempt, record, span = ray.get(ref)
                    spans.append(span)
                    drain()
                    if t.run_id is None or attempt != t.attempt:
                        handle(("start", t.key, attempt, None))
                    for phase in record["phases"]:  # the record is complete; events may lag
                        handle(("phase", t.key, attempt, phase))
                    tracker.finish_child(t.run_id, parents[t.index], record, containers[t.index])
                    t.state, t.record = "done", record
                    result.done += 1
                    slot = t.seed - int(cfgs[t.index].seed_base)
                    result.records[t.index][slot] = record
                    result.summaries[t.index][slot] = trial_summary(record)
                except Exception as exc:  # the task failed for good (retries used up, or a bug)
                    if t.run_id is not None:
                        tracker.end_run(t.run_id, FAILED)
                    t.state = "failed"
                    result.failed += 1
                    result.failures.append(f"{cfgs[t.index].learner.name} seed {t.seed}: {str(exc).splitlines()[-1]}")
            if time.monotonic() - last_flush > flush_s:
                tracker.flush()
                last_flush = time.monotonic()
            display.update(trials)
        tracker.flush()
        for i, run_id in parents.items():
            ok = all(t.state in ("done", "skipped") for t in trials if t.index == i)
            tracker.end_run(run_id, FINISHED if ok else FAILED)
        if stop.is_set():  # stopped while the last trials were recorded: they are kept, and
            raise KeyboardInterrupt  # the caller still learns of the stop (exit status 130)
        display.update(trials)
        display.close()
        ray.kill(queue)
        result.wall_s = time.perf_counter() - t0
        result.max_running = max_overlap(spans)
    except KeyboardInterrupt:
        stop.shield()  # a further signal must not cut the clean-up short
        for ref in pending:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
        for i, run_id in parents.items():  # a configuration with every trial done stays FINISHED
            if tracker.is_open(run_id) and all(t.state in ("done", "skipped") for t in trials if t.index == i):
                tracker.end_run(run_id, FINISHED)
        tracker.end_open_runs(KILLED)
        if display is not None:
            display.close()
        raise
    return result


class _Stop:
    """A stop request from a signal (:func:`_deferred_stop`)."""

    def __init__(self):
        self.requested = False
        self.shielded = False  # cleaning up after a stop: further signals are ignored

    def set(self) -> None:
        self.requested = True

    def is_set(self) -> bool:
        return self.requested

    def shield(self) -> None:
        self.shielded = True


@contextlib.contextmanager
def _deferred_stop():
    """Ctrl-C (SIGINT) and SIGTERM (``kill``, a scheduler's stop) set the yielded stop
    instead of raising wherever the driver happens to be: an exception inside an MLflow call
    could leave a run created but unknown to the sweep, so RUNNING for good. The sweep takes
    the stop between calls (within ``ray.poll_s`` while trials run). A second signal raises
    KeyboardInterrupt at once (a driver stuck on a lost cluster can still be stopped; the
    next run marks what it left RUNNING as FAILED), except during the clean-up after a stop.
    Only the main thread can install handlers; elsewhere no stop is ever set and signals keep
    their old meaning."""
    stop = _Stop()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.shielded:
            return
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def max_overlap(spans: list[tuple[float, float]]) -> int:
    """Most intervals (start, end) open at one instant."""
    events = sorted([(a, 1) for a, _ in spans] + [(b, -1) for _, b in spans])
    best = level = 0
    for _, d in events:
        level += d
        best = max(best, level)
    return best


class _Progress:
    """Trials done / running / queued / failed, with a bar and an ETA (rich)."""

    LOG_EVERY_S = 30.0

    def __init__(self, total: int, skipped: int, enabled: bool):
        self.enabled = enabled
        if not enabled:
            return
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        console = Console(stderr=True)
        self.live = console.is_terminal  # in a log file: a plain line every LOG_EVERY_S instead
        self.console = console
        self.t0 = time.monotonic()
        self.last_line = 0.0
        self.total = total
        self.progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                 TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                 console=console, transient=False)
        self.task = self.progress.add_task("trials", total=total, completed=skipped)
        if self.live:
            self.progress.start()

    def update(self, trials: list[Trial]) -> None:
        if not self.enabled:
            return
        count = {s: 0 for s in ("done", "running", "queued", "failed", "skipped")}
        for t in trials:
            count[t.state] += 1
        desc = (f"done {count['done'] + count['skipped']} (resumed {count['skipped']}) · running {count['running']}"
                f" · queued {count['queued']} · failed {count['failed']}")
        self.progress.update(self.task, description=desc, completed=count["done"] + count["skipped"] + count["failed"])
        now = time.monotonic()
        if not self.live and now - self.last_line >= self.LOG_EVERY_S:
            self.last_line = now
            ran = count["done"] + count["failed"]
            left = count["queued"] + count["running"]
            eta = f", ETA {(now - self.t0) / ran * left / 60:.1f} min" if ran else ""
            self.console.print(f"[{(now - self.t0) / 60:.1f} min] {desc}{eta}", highlight=False)

    def close(self) -> None:
        if self.enabled and self.live:
            self.progress.stop()
        elif self.enabled:
            desc = self.progress.tasks[0].description
            self.console.print(f"[{(time.monotonic() - self.t0) / 60:.1f} min] {desc}", highlight=False)
