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
* ``report.html``: all of it on one page with the configuration, code version and seed counts.

All files are also logged as artifacts of an MLflow run named "report" in the same experiment.
"""

from __future__ import annotations

import csv
import functools
import html
import json
import shutil
import subprocess
import sys
import tempfile
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import yaml
from omegaconf import DictConfig, ListConfig, OmegaConf

from orchestration.tracking import check_tracking_uri, open_client, run_behaviour

REFERENCE = Path(__file__).with_name("paper_reference.yaml")
PAPER_PRS = (0.0, 0.25, 0.5, 0.75, 1.0)
LEARNER_ORDER = ("cmac_model", "cmac_q", "pipe", "random")
FACT_TEAMS = ("still", "forward")  # scripted teams that measure simulator facts, not learners
FIGURE_NUMBER = {1: 3, 3: 4}
TABLE_NUMBER = {1: 1, 3: 2}
COLUMNS = ("learner", "opponent_pr", "team_size", "protocol", "seed", "games", "goals_for", "goals_against", "points",
           "reading", "train_goals_for_mean", "run_id")


# ---- collect ----------------------------------------------------------------------------------
def collect(tracking_uri: str, experiment: str) -> list[dict]:
    """Tidy rows (dicts with COLUMNS) of every test phase of every FINISHED trial run."""
    check_tracking_uri(tracking_uri)
    client = open_client(tracking_uri)  # (a store a starting sweep is creating: once complete)
    exp = client.get_experiment_by_name(experiment)
    if exp is None:
        raise ValueError(f"mlflow.experiment: {experiment!r} does not exist in {tracking_uri}")
    runs, token = [], None
    while True:
        page = client.search_runs([exp.experiment_id], "tags.kind = 'trial' and attributes.status = 'FINISHED'",
                                  max_results=1000, page_token=token)
        runs.extend(page)
        token = page.token
        if not token:
            break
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
                for name in ("test_points", "test_goals_for", "test_goals_against")}
        for games in sorted(hist["test_points"]):
            rows.append({"learner": tags["learner"], "opponent_pr": float(tags["opponent_pr"]),
                         "team_size": int(tags["team_size"]), "protocol": tags.get("protocol", "?"),
                         "seed": int(tags["seed"]), "games": games,
                         "goals_for": int(hist["test_goals_for"][games]),
                         "goals_against": int(hist["test_goals_against"][games]),
                         "points": int(hist["test_points"][games]), "reading": tags.get("reading", "default"),
                         "behaviour": run_behaviour(r), **shape,
                         "train_goals_for_mean": r.data.metrics.get("train_goals_for_mean", float("nan")),
                         "run_id": r.info.run_id})
    if not rows:
        raise ValueError(f"mlflow.experiment: {experiment!r} has no finished trials in {tracking_uri}")
    rows.sort(key=lambda x: tuple(x[c] for c in COLUMNS))
    return rows


def phase_shape(params: dict) -> dict:
    """``test_games`` per test phase and ``game_steps`` per game of a trial run, from its
    params (None where the run does not have them)."""
    def number(key):
        value = params.get(key)
        return None if value in (None, "None", "null", "") else int(float(value))

    steps = number("protocol.t_end")
    return {"test_games": number("protocol.test_games"),
            "game_steps": steps if steps is not None else number("sim.t_end")}


def write_csv(rows: list[dict], path: Path, columns=COLUMNS) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


# ---- statistics -------------------------------------------------------------------------------
def bootstrap_band(values: np.ndarray, rng: np.random.Generator, n_boot: int, level: float = 0.95):
    """Percentile bootstrap band of the mean over seeds (rows) for each column.

    values float64 (seeds, phases) -> (mean, lo, hi), each float64 (phases,)."""
    mean = values.mean(axis=0)
    n = values.shape[0]
    idx = rng.integers(0, n, size=(n_boot, n))
    boots = values[idx].mean(axis=1)  # (n_boot, phases)
    alpha = (1.0 - level) / 2.0
    lo = np.quantile(boots, alpha, axis=0)
    hi = np.quantile(boots, 1.0 - alpha, axis=0)
    return mean, np.minimum(lo, mean), np.maximum(hi, mean)


@dataclass
class Cell:
    """One (protocol, team size, learner, opponent Pr) cell of the grid."""

    games: np.ndarray  # int (phases,)
    points: np.ndarray  # float (seeds, phases)
    goals_for: np.ndarray
    goals_against: np.ndarray
    seeds: list
    shape: Optional[tuple] = None  # (test games per phase, steps per game) if all rows agree

    @property
    def n(self) -> int:
        return len(self.seeds)


def cells(rows: list[dict]) -> dict[tuple, Cell]:
    """Group rows by (protocol, team_size, learner, opponent_pr); seeds x phases matrices over
    the phases every seed of the cell has."""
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
        out[key] = Cell(np.array(common), mat["points"], mat["goals_for"], mat["goals_against"], order,
                        shape if shape is not None and None not in shape else None)
    return out


def best_phase(cell: Cell) -> dict:
    """The test phase with the largest seed-mean goal difference (first one on ties)."""
    gf = cell.goals_for.mean(axis=0)
    ga = cell.goals_against.mean(axis=0)
    k = int(np.argmax(gf - ga))
    return {"games": int(cell.games[k]), "goals_for": float(gf[k]), "goals_against": float(ga[k]), "n": cell.n,
            "final_points": float(cell.points[:, -1].mean())}


def outcome(gf: float, ga: float) -> str:
    return "wins" if gf > ga else ("draws" if gf == ga else "loses")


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


# ---- figures ----------------------------------------------------------------------------------
def figure(grid: dict[tuple, Cell], protocol: str, team_size: int, out_base: Path, rng, n_boot: int) -> dict:
    """Figure 3/4: one panel per opponent Pr, one line per learner. Returns what was drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    prs = sorted({k[3] for k in grid if k[0] == protocol and k[1] == team_size} | set(PAPER_PRS), reverse=True)
    learners = [ln for ln in LEARNER_ORDER if any(k[2] == ln for k in grid if k[0] == protocol and k[1] == team_size)]
    learners += sorted({k[2] for k in grid if k[0] == protocol and k[1] == team_size} - set(learners))
    fig, axes = plt.subplots(1, len(prs), figsize=(3.2 * len(prs), 3.4), sharey=True, squeeze=False)
    drawn = {"panels": [], "lines": {}, "missing": []}
    colors = {ln: ("grey" if method(ln) == "random" else f"C{i}") for i, ln in enumerate(learners)}
    for ax, pr in zip(axes[0], prs):
        drawn["panels"].append(pr)
        ax.set_title(f"Opponent({pr:g})")
        ax.set_ylim(-0.05, 2.05)
        ax.set_xlabel("training games")
        ax.grid(alpha=0.3)
        lines = []
        twin = None
        for ln in learners:
            cell = grid.get((protocol, team_size, ln, pr))
            if cell is None:
                drawn["missing"].append((ln, pr))
                continue
            mean, lo, hi = bootstrap_band(cell.points, rng, n_boot)
            target = ax
            if method(ln) == "pipe" and len(learners) > 1:  # PIPE plays 5x more games: its own x scale (top)
                twin = twin or ax.twiny()
                target = twin
                twin.set_xlabel("PIPE training games", color=colors[ln], fontsize=8)
                twin.tick_params(axis="x", colors=colors[ln], labelsize=7)
            style = "--" if method(ln) == "random" else "-"  # the baseline, not a method of the paper
            (line,) = target.plot(cell.games, mean, style, marker="o", ms=3, color=colors[ln], label=f"{ln} (n={cell.n})")
            target.fill_between(cell.games, lo, hi, color=colors[ln], alpha=0.2, linewidth=0)
            lines.append(line)
            drawn["lines"].setdefault(pr, []).append(ln)
        if lines:
            ax.legend(handles=lines, fontsize=7, loc="lower right")
        else:
            ax.text(0.5, 0.5, "no trials", ha="center", va="center", transform=ax.transAxes, color="grey")
    axes[0][0].set_ylabel("points: seed mean, 95% bootstrap band")
    fig.suptitle(f"Figure {FIGURE_NUMBER.get(team_size, '?')}: {team_size} player(s) per team, protocol {protocol}")
    fig.tight_layout()
    fig.savefig(out_base.with_suffix(".png"), dpi=110)
    fig.savefig(out_base.with_suffix(".svg"))
    plt.close(fig)
    return drawn


# ---- tables -----------------------------------------------------------------------------------
def versus_baseline(cell: Cell, base: Cell, rng: np.random.Generator, n_boot: int, level: float = 0.95) -> str:
    """Does ``cell`` beat ``base`` on final-phase points with ``level`` confidence?

    Percentile bootstrap of the difference of seed means (seeds resampled independently)."""
    a = cell.points[:, -1]
    b = base.points[:, -1]
    diff = (a[rng.integers(0, len(a), (n_boot, len(a)))].mean(1) - b[rng.integers(0, len(b), (n_boot, len(b)))].mean(1))
    lo, hi = np.quantile(diff, [(1 - level) / 2, 1 - (1 - level) / 2])
    if lo > 0:
        return "beats random"
    if hi < 0:
        return "worse than random"
    return "not distinguishable"


def compare_with_paper(paper: tuple[float, float], diffs: np.ndarray, rng: np.random.Generator, n_boot: int,
                       level: float = 0.95, unlike: str = "") -> str:
    """The verdict of one table cell: does our best phase agree with the paper's best score?

    ``paper``: the paper's (goals for, goals against); ``diffs``: float (seeds,), each seed's
    goal difference at our best phase; [lo, hi] the ``level`` percentile-bootstrap interval of
    their mean. "consistent": the paper's goal difference lies in [lo, hi] (weak evidence with
    few seeds: the interval is wide); "direction agrees, size differs": it does not, but
    [lo, hi] lies wholly on the paper's side of 0 (+83 against our +2.6 [+2.0, +3.0] is not a
    reproduction); "no clear direction, size differs": [lo, hi] holds 0 but not the paper's
    difference; "differs": [lo, hi] lies wholly on the other side. ``unlike``: why our test
    phases are not shaped like the paper's; then only the direction is compared ("direction
    agrees", "no clear direction", "direction differs")."""
    claim = outcome(*paper)
    paper_diff = float(paper[0]) - float(paper[1])
    mean = float(diffs.mean())
    boots = diffs[rng.integers(0, len(diffs), (n_boot, len(diffs)))].mean(axis=1)
    lo, hi = (float(x) for x in np.quantile(boots, [(1 - level) / 2, 1 - (1 - level) / 2]))
    lo, hi = min(lo, mean), max(hi, mean)
    ours = "wins" if lo > 0 else ("loses" if hi < 0 else None)  # None: the interval holds 0
    if unlike:
        direction = ("no clear direction" if ours is None and claim != "draws" else
                     "direction agrees" if ours == claim or (ours is None and claim == "draws") else
                     "direction differs")
        verdict = f"{direction} (size not compared: {unlike})"
    elif lo <= paper_diff <= hi:
        verdict = "consistent"
    elif ours == claim:
        verdict = "direction agrees, size differs"
    elif ours is None:
        verdict = "no clear direction, size differs"
    else:
        verdict = "differs"
    return f"paper {claim} by {paper_diff:+g}; ours {mean:+.1f} [{lo:+.1f}, {hi:+.1f}]: {verdict}"


def unlike_paper(cell: Cell, paper_phase: dict) -> str:
    """"" if the cell's test phases have the paper's shape, else why not."""
    if cell.shape is None:
        return "test phase shapes unknown or mixed"
    games, steps = cell.shape
    if (games, steps) == (paper_phase["test_games"], paper_phase["game_steps"]):
        return ""
    return (f"{games} test games of {steps} steps per phase, the paper "
            f"{paper_phase['test_games']} of {paper_phase['game_steps']}")


def table_rows(grid: dict[tuple, Cell], protocol: str, team_size: int, reference: dict,
               rng: np.random.Generator | None = None, n_boot: int = 1000) -> list[dict]:
    """Rows of Table 1/2: per learner x opponent Pr the best seed-mean score, the paper's value,
    whether it agrees with the paper's (:func:`compare_with_paper`), final points, and (where the
    ``random`` baseline ran) whether the learner beats it with 95% confidence."""
    rng = rng if rng is not None else np.random.default_rng(0)
    paper_phase = paper_test_phase()
    rows = []
    ref = reference.get(team_size, {})
    learners = sorted({k[2] for k in grid if k[0] == protocol and k[1] == team_size} | set(ref),
                      key=lambda x: (LEARNER_ORDER.index(method(x)) if method(x) in LEARNER_ORDER else 99, x))
    prs = sorted({k[3] for k in grid if k[1] == team_size} | set(PAPER_PRS), reverse=True)
    for ln in learners:
        for pr in prs:
            cell = grid.get((protocol, team_size, ln, pr))
            base = baseline_for(grid, protocol, team_size, ln, pr)
            paper = ref.get(method(ln), {}).get(pr)
            row = {"learner": ln, "opponent_pr": pr, "seeds": cell.n if cell else 0, "ours": "missing",
                   "best_games": "", "goals_for": "", "goals_against": "", "final_points": "", "vs_random": "",
                   "paper": f"{paper[0]:g}-{paper[1]:g}" if paper is not None else "", "verdict": ""}
            diffs = None
            if cell is not None:
                b = best_phase(cell)
                k = int(np.flatnonzero(cell.games == b["games"])[0])
                diffs = cell.goals_for[:, k] - cell.goals_against[:, k]
                row.update(ours=f"{b['goals_for']:.1f}-{b['goals_against']:.1f}", best_games=b["games"],
                           goals_for=b["goals_for"], goals_against=b["goals_against"],
                           final_points=round(b["final_points"], 3))
                if base is not None and method(ln) != "random":
                    row["vs_random"] = versus_baseline(cell, base, rng, n_boot)
            if paper is not None:
                row["verdict"] = (f"paper {outcome(*paper)}; ours missing" if diffs is None else
                                  compare_with_paper(paper, diffs, rng, n_boot,
                                                     unlike=unlike_paper(cell, paper_phase)))
            rows.append(row)
    return rows


TABLE_COLUMNS = ("learner", "opponent_pr", "seeds", "ours", "best_games", "paper", "verdict", "final_points", "vs_random")


def markdown_table(rows: list[dict], columns=TABLE_COLUMNS) -> str:
    head = "| " + " | ".join(columns) + " |\n|" + "---|" * len(columns) + "\n"
    return head + "".join("| " + " | ".join(str(r.get(c, "")) for c in columns) + " |\n" for r in rows)


def html_table(rows: list[dict], columns=TABLE_COLUMNS) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(r.get(c, '')))}</td>" for c in columns) + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def code_version() -> str:
    repo = Path(__file__).resolve().parents[1]
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=repo, capture_output=True, text=True, timeout=5)
        return rev.stdout.strip() + (" (with uncommitted changes)" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# ---- the stage --------------------------------------------------------------------------------
def build(rows: list[dict], out: Path, seed: int, n_boot: int) -> dict:
    """Write every report file for ``rows`` into ``out``; returns a summary (for tests)."""
    rng = np.random.default_rng(seed)
    grid = {k: v for k, v in cells(rows).items() if method(k[2]) not in FACT_TEAMS}
    reference = load_reference()
    write_csv(rows, out / "phases.csv")
    summary = {"figures": {}, "tables": {}, "missing": [], "behaviours": sorted({r["behaviour"] for r in rows})}
    protocols = sorted({k[0] for k in grid})
    for protocol in protocols:
        suffix = "" if len(protocols) == 1 else f"_{protocol}"
        for ts in sorted({k[1] for k in grid if k[0] == protocol}):
            fig_name = f"figure{FIGURE_NUMBER.get(ts, ts)}{suffix}"
            drawn = figure(grid, protocol, ts, out / fig_name, rng, n_boot)
            summary["figures"][fig_name] = drawn
            summary["missing"] += [f"{ln} vs Opponent({pr:g}), {ts} player(s), {protocol}" for ln, pr in drawn["missing"]]
            tab_name = f"table{TABLE_NUMBER.get(ts, ts)}{suffix}"
            trows = table_rows(grid, protocol, ts, reference, rng, n_boot)
            summary["tables"][tab_name] = trows
            write_csv(trows, out / f"{tab_name}.csv", TABLE_COLUMNS)
            (out / f"{tab_name}.md").write_text(
                f"Table {TABLE_NUMBER.get(ts, ts)} ({ts} player(s), protocol {protocol}): best (over test phases) "
                f"seed-mean score goals for - goals against; paper: Wiering et al. 1999\n\n" + markdown_table(trows))
    return summary


def write_html(summary: dict, rows: list[dict], cfg: DictConfig, out: Path) -> None:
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


def baseline_for(grid: dict, protocol: str, team_size: int, label: str, pr: float):
    """The random baseline cell that ``label`` is compared with (same reading, else the first)."""
    own = grid.get((protocol, team_size, "random" + label[len(method(label)):], pr))
    return own if own is not None else grid.get((protocol, team_size, "random", pr))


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
        if method(r["learner"]) in FACT_TEAMS or method(r["learner"]) == "random":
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
