"""The report stage: the paper's Figures 3-4, Tables 1-2 and claims (section 4, the Discussion
and the Conclusion) rebuilt from the grid's test phases, beside the paper's own numbers.

``python launch.py stage=report [mlflow.experiment=NAME]`` reads MLflow;
``python launch.py stage=report report.results=docs/paper/results.csv`` reads a results CSV
(``stage=export``'s) instead, and gives the same files. Into ``report.dir`` it writes:

* ``phases.csv``: every test phase it used, in the results CSV's columns;
* ``figure3[_PROTOCOL].png/.svg`` (1 player) and ``figure4[...]`` (3 players): one panel per
  opponent Pr, mean points over seeds against training games with 95% Wilson bands, one line
  per learner (PIPE on its own x-axis scale, as in the paper);
* ``aggregate[...].png/.svg``: each learner's mean final points over all opponents (the
  stratified score interval) and interquartile mean final goal difference (a stratified
  bootstrap);
* ``table1[...].md/.csv`` and ``table2[...]``: per learner x opponent the final phase's score,
  the best phase's (the paper's statistic) and the held-out best phase's, the paper's value and
  a verdict;
* ``points1[...].md/.csv`` and ``points3[...]``: the grid at a glance;
* ``claims[...].md/.csv``, ``headline[...].md`` and ``verdicts[...].md``: every claim of the
  paper the data can judge, a verdict per reading at 95% and family-wise, and their counts;
* ``report.html``: all of it on one page, with titles and captions.

With MLflow as the source the files are also logged as artifacts of an MLflow run named
"report". The rules behind every interval and verdict: ``docs/statistics.md``.

This module is the stage (it orchestrates and writes the files and the HTML page); the parts:
:mod:`orchestration.collect` (MLflow or CSV -> rows -> cells, the paper's reference file),
:mod:`orchestration.statistics` (estimators), :mod:`orchestration.figures` (matplotlib),
:mod:`orchestration.tables` (Tables 1-2, the points tables) and :mod:`orchestration.claims`.
"""

from __future__ import annotations

import html
import json
import shutil
import subprocess
import tempfile
from collections import defaultdict
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

import learners  # the registry only (no learner module, no numba): the report's roles
from orchestration import claims as claims_
from orchestration import verdicts
from orchestration.collect import RESULT_COLUMNS, cells, collect, load_reference, method, read_results, side_by_side
from orchestration.figures import FIGURE_NUMBER, aggregate_figure, figure
from orchestration.tables import TABLE_COLUMNS, TABLE_NUMBER, html_table, markdown_table, points_rows, table_rows, write_csv


def code_version() -> str:
    """The checkout's short commit, "(with uncommitted changes)" if dirty; "unknown" without git."""
    repo = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=repo, capture_output=True, text=True, timeout=5)
        return rev.stdout.strip() + (" (with uncommitted changes)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


TABLE_NOTE = (
    "final: the final phase's seed-mean goals for–against; best: the test phase with the largest seed-mean goal "
    "difference (the paper's statistic) after best_games training games, best_interval its 95% percentile-bootstrap "
    "intervals of goals for and against, each resample choosing its own best phase; held_out: the best phase chosen "
    "on half of the seeds and scored on the other half, averaged over the ways to halve them (goal difference in "
    "brackets): it does not favour learners with more test phases. verdict: goals for and against judged apart "
    "against the paper's, each 'matching' if its interval lies within a factor of 2 (or 2 goals) of the paper's "
    "value (docs/statistics.md). final_points: mean final-phase points [95% Wilson score interval]; vs_random: "
    "Newcombe's interval of the difference from the random team's.")
POINTS_NOTE = (
    "Each cell: mean final-phase points [95% Wilson score interval] / the best phase's seed-mean goals for–against "
    "(the paper's statistic) (the held-out best phase's goal difference, selection-aware).")
DEPARTURES_NOTE = "Learners labelled [reading] are departures from the paper (docs/deviations.md)."


def greedy_note() -> str:
    """The notes' sentence on the learners whose final test is their only greedy one (the
    registry's ``final_greedy``), with its leading space; "" if there is none."""
    return "".join(f" {learners.title(n)}'s final test is its only greedy one." for n in learners.order()
                   if learners.entry(n).final_greedy)


def table_note() -> str:
    return TABLE_NOTE + greedy_note()


def points_note() -> str:
    return f"{POINTS_NOTE}{greedy_note()} {DEPARTURES_NOTE}"


def build(rows: list[dict], out: Path, seed: int, n_boot: int, readings: list[str] | None = None) -> dict:
    """Write every report file for ``rows`` into ``out``; returns a summary (for tests and the
    HTML page).

    ``rows``: test phases (:func:`orchestration.collect.collect` or
    :func:`orchestration.collect.read_results`), already labelled side by side
    (:func:`orchestration.collect.side_by_side`); ``readings``: the readings shown, for the
    claims (default: every reading in ``rows``); ``seed`` seeds every bootstrap (each estimate
    its own stream, named by what it estimates); ``n_boot``: resamples per bootstrap interval."""
    readings = readings or sorted({r["reading"] for r in rows})
    grid = {k: v for k, v in cells(rows).items() if method(k[2]) not in learners.fact_teams()}
    reference = load_reference()
    write_csv([dict(r, training_games=r["games"]) for r in rows], out / "phases.csv", RESULT_COLUMNS)
    summary = {"figures": {}, "tables": {}, "points": {}, "claims": {}, "aggregate": {}, "missing": [],
               "behaviours": sorted({r["behaviour"] for r in rows})}
    protocols = sorted({k[0] for k in grid})
    for protocol in protocols:
        suffix = "" if len(protocols) == 1 else f"_{protocol}"
        sizes = sorted({k[1] for k in grid if k[0] == protocol})
        for ts in sizes:
            fig_name = f"figure{FIGURE_NUMBER.get(ts, ts)}{suffix}"
            drawn = figure(grid, protocol, ts, out / fig_name)
            summary["figures"][fig_name] = dict(drawn, team_size=ts, protocol=protocol)
            summary["missing"] += [f"{ln} vs Opponent({pr:g}), {ts} player(s), {protocol}" for ln, pr in drawn["missing"]]
            tab_name = f"table{TABLE_NUMBER.get(ts, ts)}{suffix}"
            trows = table_rows(grid, protocol, ts, reference, seed, n_boot)
            summary["tables"][tab_name] = trows
            write_csv(trows, out / f"{tab_name}.csv", TABLE_COLUMNS)
            (out / f"{tab_name}.md").write_text(
                f"Table {TABLE_NUMBER.get(ts, ts)} ({ts} player(s), protocol {protocol}): scores per 20 test games "
                f"(goals for–against), ours beside the paper's (Wiering et al. 1999).\n\n{table_note()}\n\n"
                + markdown_table(trows))
            prows, pcols = points_rows(grid, protocol, ts, reference, seed, n_boot)
            summary["points"][f"points{ts}{suffix}"] = {"rows": prows, "columns": pcols, "team_size": ts}
            write_csv(prows, out / f"points{ts}{suffix}.csv", pcols)
            (out / f"points{ts}{suffix}.md").write_text(
                f"The grid at a glance, {ts} player(s), protocol {protocol}; the paper's best scores "
                f"(Table {TABLE_NUMBER.get(ts, ts)}) last.\n\n{points_note()}\n\n" + markdown_table(prows, pcols))
        agg_name = f"aggregate{suffix}"
        summary["aggregate"][agg_name] = aggregate_figure(grid, protocol, sizes, out / agg_name, seed, n_boot)
        crows = claims_.judge([r for r in rows if r["protocol"] == protocol],
                              [x for x in readings if any(r["reading"] == x for r in rows)], seed, n_boot)
        summary["claims"][f"claims{suffix}"] = crows
        verdicts.write(crows, out, suffix)
    return summary


def _source_text(source: dict) -> str:
    if source["kind"] == "csv":
        return f"results file <b>{html.escape(source['name'])}</b> ({source['trials']} trials)"
    return (f"MLflow experiment <b>{html.escape(source['experiment'])}</b> ({source['trials']} trials; "
            f"store {html.escape(source['name'])})")


def write_html(summary: dict, rows: list[dict], cfg: DictConfig, out: Path, source: dict, version: str) -> None:
    """``out/report.html``: titled and captioned sections for the headline claims, the figures,
    the replay, the tables, every claim, missing cells and seed counts. No machine paths: the
    source is named by its file name."""
    seeds = defaultdict(set)
    for r in rows:
        seeds[(r["protocol"], r["team_size"], r["learner"], r["opponent_pr"])].add(r["seed"])
    readings = sorted({r["reading"] for r in rows})
    departures = [x for x in readings if x != "default"]
    dep = (f" Lines and columns labelled [{'], ['.join(departures)}] are departures from the paper's reading "
           f"(docs/deviations.md); the others are the paper-literal default.") if departures else ""
    parts = ["<html><head><meta charset='utf-8'><title>soccer-farm report</title><style>"
             "body{font-family:sans-serif;max-width:1400px;margin:auto}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}p.caption{color:#333;max-width:1100px}"
             "</style></head><body>",
             "<h1>Reproduction report: Wiering, Salustowicz &amp; Schmidhuber (1999), "
             "<i>Reinforcement Learning Soccer Teams with Incomplete World Models</i></h1>"
             f"<p>Built from the {_source_text(source)}; code version {html.escape(version)}; trial behaviour "
             f"version(s) {', '.join(str(b) for b in summary['behaviours'])}. How every interval and verdict is "
             f"computed: docs/statistics.md.</p>"]
    for name, crows in summary["claims"].items():
        parts.append(f"<h2>The paper's headline claims ({html.escape(name)})</h2>"
                     "<p class='caption'>A verdict per reading: <b>yes</b> / <b>no</b> when the 95% intervals "
                     "decide, <b>not shown</b> when they cannot tell; in brackets the family-wise verdict (every "
                     "interval-decided row at Bonferroni's level) where it differs. The numbers behind each verdict "
                     "are in the full claims table below.</p>" + _claims_html([r for r in crows if r["headline"]]))
    for name, drawn in summary["figures"].items():
        ts = drawn["team_size"]
        parts.append(
            f"<h2>Figure {FIGURE_NUMBER.get(ts, ts)}: points per test phase, {ts} player{'s' if ts > 1 else ''} per "
            f"team (protocol {html.escape(drawn['protocol'])})</h2><img src='{name}.png' style='max-width:100%'>"
            "<p class='caption'>One panel per opponent Opponent(Pr). Each line: the mean over seeds of the points of "
            "a test phase (2 win, 1 tie, 0 loss over its test games) against training games; bands: 95% Wilson "
            "score intervals of that mean. PIPE trains five times as many games: its line is drawn on the CMAC "
            "learners' x scale with its own games on the top axis. The grey dashed line is the random team." + dep
            + "</p>")
    for name, agg in summary["aggregate"].items():
        if agg.get("drawn"):
            parts.append(f"<h2>Every opponent at once</h2><img src='{name}.png' style='max-width:100%'>"
                         "<p class='caption'>Per learner and team size: mean final-phase points over all five "
                         "opponents (the mean of the opponents' means) with the stratified score interval (each "
                         "opponent's 95% Wilson interval, combined by MOVER), and the interquartile mean (IQM) of the "
                         "final phase's goal difference with a 95% stratified-bootstrap interval (seeds resampled "
                         "within each opponent)." + dep + "</p>")
    if summary.get("replay"):
        rep = summary["replay"]
        parts.append(f"<h2>Replay of the best trial</h2><p>{html.escape(rep['what'])}</p>"
                     f"<img src='{html.escape(rep['file'])}' style='max-width:100%'>")
    for name, p in summary["points"].items():
        ts = p["team_size"]
        parts.append(f"<h2>The grid at a glance, {ts} player{'s' if ts > 1 else ''}</h2>"
                     f"<p class='caption'>{html.escape(points_note())}</p>" + html_table(p["rows"], p["columns"]))
    for name, trows in summary["tables"].items():
        number = name[len("table"):].split("_")[0]
        parts.append(f"<h2>Table {number}: best scores against the paper's</h2>"
                     f"<p class='caption'>{html.escape(table_note())}</p>" + html_table(trows))
    for name, crows in summary["claims"].items():
        parts.append(f"<h2>Every claim the data can judge ({html.escape(name)})</h2>"
                     "<p class='caption'>The paper's words, where they stand, the declared rule, and per reading the "
                     "verdict with the numbers it rests on: points are mean final-phase points [95% Wilson] (wins, "
                     "ties, losses); a mean over opponents carries the stratified score interval (each opponent's "
                     "Wilson interval, combined by MOVER), a difference of two cells Newcombe's, shares Wilson's; in "
                     "brackets the family-wise verdict where it differs. A learner a reading did not run is taken "
                     "from the default reading (said so).</p>" + _claims_html(crows, numbers=True))
    if summary["missing"]:
        parts.append("<h2>Missing cells</h2><ul>" + "".join(f"<li>{html.escape(m)}</li>" for m in summary["missing"]) + "</ul>")
    parts.append("<h2>Seed counts</h2>" + html_table(
        [{"protocol": k[0], "team": k[1], "learner": k[2], "opponent_pr": k[3], "seeds": len(v)} for k, v in sorted(seeds.items())],
        ("protocol", "team", "learner", "opponent_pr", "seeds")))
    report_cfg = {k: v for k, v in OmegaConf.to_container(cfg.report).items() if k not in ("dir", "results")}
    parts.append("<h2>Report configuration</h2><pre>" + html.escape(OmegaConf.to_yaml(report_cfg)) + "</pre>")
    parts.append("</body></html>")
    (out / "report.html").write_text("\n".join(parts))


def _claims_html(crows: list[dict], numbers: bool = False) -> str:
    readings, pivoted = verdicts.pivot(crows)
    table = []
    for first, per in pivoted:
        row = {"claim": f"{first['id']}: {first['cite']}", "team": first["team_size"], "judged by": first["rule"]}
        for x in readings:
            r = per.get(x)
            said = verdicts.both_verdicts(r) if r is not None else "—"
            row[x] = "—" if r is None else (f"{said}: {r['numbers']}" if numbers else said)
        table.append(row)
    return html_table(table, ("claim", "team", "judged by", *readings))


def report_readings(value) -> list[str]:
    """``report.reading`` (checked by its schema, :class:`orchestration.config.ReportConf`): one
    reading name, or a list of them (side by side), as a list."""
    return [value] if isinstance(value, str) else list(value)


def _store_name(uri: str) -> str:
    """A tracking URI without the machine's folders: a SQLite store's file name, else the scheme."""
    if uri.startswith("sqlite:///"):
        return Path(uri[len("sqlite:///"):]).name
    return uri.split(":", 1)[0]


def run_report(cfg: DictConfig) -> Path:
    """The stage: read the rows (``report.results``, else MLflow), build everything in a
    temporary folder, move it into ``report.dir`` (so a failure leaves nothing half-written),
    log it to MLflow (MLflow source only), print the headline and the tables."""
    from rich.console import Console

    readings = report_readings(cfg.report.reading)
    version = code_version()  # before anything is written into the checkout
    results = cfg.report.get("results")
    if results:
        all_rows = read_results(results)
        source = {"kind": "csv", "name": Path(results).name}
    else:
        all_rows = collect(cfg.mlflow.tracking_uri, cfg.mlflow.experiment)
        source = {"kind": "mlflow", "experiment": cfg.mlflow.experiment, "name": _store_name(cfg.mlflow.tracking_uri)}
    rows = side_by_side(all_rows, readings)
    present = {r["reading"] for r in rows}
    for reading in readings:
        if reading not in present:
            where = source["name"] if results else f"experiment {cfg.mlflow.experiment!r}"
            raise ValueError(f"report.reading: no finished trials of reading {reading!r} in {where}")
    source["trials"] = len({(r["protocol"], r["reading"], r["learner"], r["team_size"], r["opponent_pr"], r["seed"])
                            for r in rows})
    target = Path(cfg.report.dir).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".report-", dir=target.parent))
    try:
        summary = build(rows, tmp, int(cfg.report.seed), int(cfg.report.bootstrap), readings)
        if cfg.report.replay and not results:
            summary["replay"] = best_replay(cfg, rows, tmp)
        write_html(summary, rows, cfg, tmp, source, version)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=1, default=str))
        if results and Path(results).resolve().is_relative_to(target):
            # the results file read lives in the folder being replaced (docs/paper/results.csv): keep it
            kept = tmp / Path(results).resolve().relative_to(target)
            kept.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(Path(results).resolve(), kept)
        if target.exists():
            shutil.rmtree(target)
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if not results:
        _log_to_mlflow(cfg, target, version)
    console = Console()
    for name in summary["claims"]:
        console.print((target / f"headline{name[len('claims'):]}.md").read_text(), markup=False, highlight=False,
                      soft_wrap=True)
    for name in summary["tables"]:
        console.print((target / f"{name}.md").read_text(), markup=False, highlight=False, soft_wrap=True)
    for m in summary["missing"]:
        console.print(f"missing: {m}", highlight=False, markup=False)
    if cfg.report.replay and results:
        console.print("replay: skipped (a results file holds no policies; build from MLflow for a replay)",
                      highlight=False, markup=False)
    console.print(f"report: {target / 'report.html'}", highlight=False)
    return target


def best_replay(cfg: DictConfig, rows: list[dict], out: Path) -> dict | None:
    """Replay the best trial of a learning method (highest final points, then final goal
    difference, then best seed-mean phase) into ``out``; None if no trial kept a policy."""
    from mlflow.tracking import MlflowClient

    from orchestration.replay import replay_run

    last: dict[str, dict] = {}
    for r in rows:
        if method(r["learner"]) in learners.scripted_teams():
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


def _log_to_mlflow(cfg: DictConfig, folder: Path, version: str) -> None:
    from mlflow.tracking import MlflowClient

    client = MlflowClient(cfg.mlflow.tracking_uri)
    exp = client.get_experiment_by_name(cfg.mlflow.experiment)
    run = client.create_run(exp.experiment_id, run_name="report", tags={"kind": "report", "code_version": version})
    client.log_artifacts(run.info.run_id, str(folder))
    client.set_terminated(run.info.run_id, "FINISHED")
