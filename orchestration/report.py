"""The report stage: the paper's Figures 3-4 and Tables 1-2 rebuilt from MLflow records alone
(paper section 4; SPEC sections 3 and 5), beside the paper's own numbers.

``python launch.py stage=report [mlflow.experiment=NAME]`` writes into ``report.dir``:

* ``phases.csv``: one row per test phase of every finished trial (learner, opponent Pr, team
  size, protocol, seed, training games, goals for, goals against, points);
* ``figure3[_PROTOCOL].png/.svg`` (1 player) and ``figure4[...]`` (3 players): one panel per
  opponent Pr, mean points over seeds against training games with a seeded 95% bootstrap band,
  one line per learner (PIPE on its own x-axis scale, as in the paper);
* ``table1[...].md/.csv`` and ``table2[...]``: per learner x opponent the best (over test
  phases) of the seed-mean score "goals for - goals against", the paper's value, and whether
  the paper's qualitative claim (wins / draws / loses) holds;
* ``points1[...].md/.csv`` and ``points3[...]``: the grid at a glance, a row per opponent Pr and
  a column per learner (readings side by side): mean final-phase points [95% bootstrap] (seeds)
  / best phase, the paper's best scores beside;
* ``report.html``: all of it on one page with the configuration, code version and seed counts.

All files are also logged as artifacts of an MLflow run named "report" in the same experiment.

This module is the stage (it orchestrates and writes the files and the HTML page); the parts:
:mod:`orchestration.collect` (MLflow -> rows -> cells, the paper's reference file),
:mod:`orchestration.statistics` (estimators), :mod:`orchestration.figures` (matplotlib) and
:mod:`orchestration.tables` (Tables 1-2: rows, verdicts, markdown/HTML/CSV).
"""

from __future__ import annotations

import html
import json
import shutil
import subprocess
import tempfile
from collections import defaultdict
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf

from orchestration import statistics as stats
# the report's parts, importable from here as before the split
from orchestration.collect import (BASELINES, COLUMNS, FACT_TEAMS, LEARNER_ORDER, PAPER_PRS, REFERENCE, Cell,  # noqa: F401
                                   cells, collect, load_reference, method, paper_test_phase, phase_shape, side_by_side)
from orchestration.figures import FIGURE_NUMBER, figure  # noqa: F401
from orchestration.tables import (TABLE_COLUMNS, TABLE_NUMBER, baseline_for, best_phase, compare_with_paper,  # noqa: F401
                                  html_table, markdown_table, outcome, points_rows, table_rows, unlike_paper,
                                  versus_baseline, write_csv)

#: the former name of :func:`orchestration.statistics.interval` (it now takes a seed, not a generator)
bootstrap_band = stats.interval


def code_version() -> str:
    """The checkout's short commit, "(with uncommitted changes)" if dirty; "unknown" without git."""
    repo = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=repo, capture_output=True, text=True, timeout=5)
        return rev.stdout.strip() + (" (with uncommitted changes)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# ---- the stage -------------------------------------------------------------------------------
def build(rows: list[dict], out: Path, seed: int, n_boot: int) -> dict:
    """Write every report file for ``rows`` into ``out``; returns a summary (for tests).

    ``seed`` seeds every bootstrap (each estimate its own stream, named by what it estimates);
    ``n_boot``: resamples per interval."""
    grid = {k: v for k, v in cells(rows).items() if method(k[2]) not in FACT_TEAMS}
    reference = load_reference()
    write_csv(rows, out / "phases.csv")
    summary = {"figures": {}, "tables": {}, "missing": [], "behaviours": sorted({r["behaviour"] for r in rows})}
    protocols = sorted({k[0] for k in grid})
    for protocol in protocols:
        suffix = "" if len(protocols) == 1 else f"_{protocol}"
        for ts in sorted({k[1] for k in grid if k[0] == protocol}):
            fig_name = f"figure{FIGURE_NUMBER.get(ts, ts)}{suffix}"
            drawn = figure(grid, protocol, ts, out / fig_name, seed, n_boot)
            summary["figures"][fig_name] = drawn
            summary["missing"] += [f"{ln} vs Opponent({pr:g}), {ts} player(s), {protocol}" for ln, pr in drawn["missing"]]
            tab_name = f"table{TABLE_NUMBER.get(ts, ts)}{suffix}"
            trows = table_rows(grid, protocol, ts, reference, seed, n_boot)
            summary["tables"][tab_name] = trows
            write_csv(trows, out / f"{tab_name}.csv", TABLE_COLUMNS)
            (out / f"{tab_name}.md").write_text(
                f"Table {TABLE_NUMBER.get(ts, ts)} ({ts} player(s), protocol {protocol}): best (over test phases) "
                f"seed-mean score goals for - goals against; paper: Wiering et al. 1999\n\n" + markdown_table(trows))
            prows, pcols = points_rows(grid, protocol, ts, reference, seed, n_boot)
            summary.setdefault("points", {})[f"points{ts}{suffix}"] = {"rows": prows, "columns": pcols}
            write_csv(prows, out / f"points{ts}{suffix}.csv", pcols)
            (out / f"points{ts}{suffix}.md").write_text(
                f"{ts} player(s), protocol {protocol}: mean final-phase points [95% bootstrap] (seeds) / best phase, "
                f"seed-mean goals for–against; the paper's best scores (Table {TABLE_NUMBER.get(ts, ts)}) last\n\n"
                + markdown_table(prows, pcols))
    return summary


def write_html(summary: dict, rows: list[dict], cfg: DictConfig, out: Path) -> None:
    """``out/report.html``: the figures, the replay, the tables, missing cells and seed counts."""
    seeds = defaultdict(set)
    for r in rows:
        seeds[(r["protocol"], r["team_size"], r["learner"], r["opponent_pr"])].add(r["seed"])
    parts = ["<html><head><meta charset='utf-8'><title>soccer-farm report</title><style>"
             "body{font-family:sans-serif;max-width:1400px;margin:auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}</style></head><body>",
             f"<h1>Reproduction report: Wiering, Salustowicz &amp; Schmidhuber (1999)</h1>"
             f"<p>MLflow: {html.escape(cfg.mlflow.tracking_uri)}, experiment <b>{html.escape(cfg.mlflow.experiment)}</b>; "
             f"code version {html.escape(code_version())}; trial behaviour version(s) "
             f"{', '.join(str(b) for b in summary['behaviours'])} (orchestration.trial.BEHAVIOUR).</p>"]
    for name in summary["figures"]:
        parts.append(f"<h2>{name}</h2><img src='{name}.png' style='max-width:100%'>")
    if summary.get("replay"):
        rep = summary["replay"]
        parts.append(f"<h2>Replay of the best trial</h2><p>{html.escape(rep['what'])}</p>"
                     f"<img src='{html.escape(rep['file'])}' style='max-width:100%'>")
    for name, p in summary.get("points", {}).items():
        parts.append(f"<h2>{name}: final points and best phase per cell</h2>" + html_table(p["rows"], p["columns"]))
    for name, trows in summary["tables"].items():
        parts.append(f"<h2>{name}</h2>" + html_table(trows))
    if summary["missing"]:
        parts.append("<h2>Missing cells</h2><ul>" + "".join(f"<li>{html.escape(m)}</li>" for m in summary["missing"]) + "</ul>")
    parts.append("<h2>Seed counts</h2>" + html_table(
        [{"protocol": k[0], "team": k[1], "learner": k[2], "opponent_pr": k[3], "seeds": len(v)} for k, v in sorted(seeds.items())],
        ("protocol", "team", "learner", "opponent_pr", "seeds")))
    parts.append("<h2>Report configuration</h2><pre>" + html.escape(OmegaConf.to_yaml(cfg.report)) + "</pre>")
    parts.append("</body></html>")
    (out / "report.html").write_text("\n".join(parts))


def report_readings(value) -> list[str]:
    """``report.reading``: one reading name, or a list of them (side by side)."""
    names = [value] if isinstance(value, str) else list(value) if isinstance(value, (list, ListConfig)) else None
    if not names or not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"report.reading: {value!r} is not allowed (allowed: a reading name, or a list of them)")
    return names


def run_report(cfg: DictConfig) -> Path:
    """The stage: collect, build everything in a temporary folder, move it into ``report.dir``
    (so a failure leaves nothing half-written), log it to MLflow, print the tables."""
    from rich.console import Console

    readings = report_readings(cfg.report.reading)
    rows = side_by_side(collect(cfg.mlflow.tracking_uri, cfg.mlflow.experiment), readings)
    present = {r["reading"] for r in rows}
    for reading in readings:
        if reading not in present:
            raise ValueError(f"report.reading: no finished trials of reading {reading!r} in experiment "
                             f"{cfg.mlflow.experiment!r}")
    target = Path(cfg.report.dir).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".report-", dir=target.parent))
    try:
        summary = build(rows, tmp, int(cfg.report.seed), int(cfg.report.bootstrap))
        if cfg.report.replay:
            summary["replay"] = best_replay(cfg, rows, tmp)
        write_html(summary, rows, cfg, tmp)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _log_to_mlflow(cfg, target)
    console = Console()
    for name in summary["tables"]:
        console.print((target / f"{name}.md").read_text(), markup=False, highlight=False, soft_wrap=True)
    for m in summary["missing"]:
        console.print(f"missing: {m}", highlight=False, markup=False)
    console.print(f"report: {target / 'report.html'}", highlight=False)
    return target


def best_replay(cfg: DictConfig, rows: list[dict], out: Path) -> dict | None:
    """Replay the best trial of a learning method (highest final points, then final goal
    difference, then best seed-mean phase) into ``out``; None if no trial kept a policy."""
    from mlflow.tracking import MlflowClient

    from orchestration.replay import replay_run

    last: dict[str, dict] = {}
    for r in rows:
        if method(r["learner"]) in FACT_TEAMS + BASELINES:
            continue
        if r["run_id"] not in last or r["games"] > last[r["run_id"]]["games"]:
            last[r["run_id"]] = r
    ranked = sorted(last.values(), key=lambda r: (r["points"], r["goals_for"] - r["goals_against"]), reverse=True)
    client = MlflowClient(cfg.mlflow.tracking_uri)
    for r in ranked[:5]:
        try:
            gif, scores = replay_run(client, r["run_id"], out, games=1, seed=int(cfg.replay.seed),
                                     frame_every=int(cfg.replay.frame_every), fps=int(cfg.replay.fps), log=False)
        except ValueError:
            continue  # no policy artifact (mlflow.policies=none): try the next
        what = (f"{r['learner']} vs Opponent({r['opponent_pr']:g}), {r['team_size']} player(s), seed {r['seed']}, "
                f"final test phase {r['goals_for']}-{r['goals_against']}; replayed game {scores[0][0]}-{scores[0][1]} "
                f"(run {r['run_id']})")
        return {"file": gif.name, "what": what, "run_id": r["run_id"]}
    return None


def _log_to_mlflow(cfg: DictConfig, folder: Path) -> None:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(cfg.mlflow.tracking_uri)
    exp = client.get_experiment_by_name(cfg.mlflow.experiment)
    run = client.create_run(exp.experiment_id, run_name="report", tags={"kind": "report", "code_version": code_version()})
    client.log_artifacts(run.info.run_id, str(folder))
    client.set_terminated(run.info.run_id, "FINISHED")
