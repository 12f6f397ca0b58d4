"""Figures 3-4 of the paper (section 4: points against training games, one panel per opponent
Pr) and the fidelity study's learning curves, drawn with matplotlib (Agg) into files.

Plotting only: the cells come from :mod:`orchestration.collect`, the intervals from
:mod:`orchestration.statistics` (a band: the Wilson score interval of each phase's mean points,
a closed form; the aggregate's: the stratified score interval of mean points, a stratified
bootstrap of the IQM seeded by what it estimates).

Readable at a glance: one legend for the whole figure, outside the panels; bands
translucent and below every line; a colour, marker and line style per learner (a second
reading's learners dash-dotted, the random team a grey dashed reference on top); PIPE's 5x
longer trials on the CMAC learners' x scale with a top axis of their own ("Note the varying
x-axis scalings", the paper's captions).
"""

from __future__ import annotations

from pathlib import Path

import learners  # the registry only (no learner module, no numba): order, baselines, styles
from orchestration import statistics as stats
from orchestration.collect import PAPER_PRS, Cell, method

FIGURE_NUMBER = {1: 3, 3: 4}
#: colours of the lines of a second reading (``"learner [reading]"``), in order of appearance
READING_COLOURS = ("tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
POINT_TICKS = ((0, "0 loss"), (1, "1 tie"), (2, "2 win"))
BAND_ALPHA = 0.11


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "soccer-farm"  # SVG element ids from the content, not a random salt
    import matplotlib.pyplot as plt

    return plt


def _style(name: str) -> tuple[str | None, str]:
    """The registry's colour and marker of ``name``'s lines; (None, "D") without one."""
    got = learners.LEARNERS.get(name)
    return got.style if got is not None and got.style is not None else (None, "D")


def _own_axis(label: str) -> bool:
    """Drawn on the others' x scale with its games on a top axis (the registry's ``own_axis``)."""
    got = learners.LEARNERS.get(method(label))
    return got is not None and got.own_axis


def line_styles(labels: list[str]) -> dict[str, dict]:
    """Matplotlib keyword arguments of each learner label's line: a colour and marker per
    method, a second reading's learners dash-dotted in colours of their own, every random team
    dashed grey (a second reading's dotted), so that no two labels of a figure look alike.
    Markers get smaller in drawing order, so where lines coincide (all at 0 points, say) each
    point shows every learner's marker nested in the previous one; the random team is thin and
    dashed, drawn on top of them."""
    baselines = learners.baselines()
    styles, spare = {}, iter(READING_COLOURS * (1 + len(labels) // len(READING_COLOURS)))
    learning = [ln for ln in labels if method(ln) not in baselines]
    for ln in labels:
        colour, marker = _style(method(ln))
        variant = ln != method(ln)
        if method(ln) in baselines:
            styles[ln] = dict(color="0.2" if variant else colour, ls=":" if variant else "--", marker="", lw=1.5,
                              zorder=6)
            continue
        if variant or colour is None:
            colour = next(spare)
        rank = learning.index(ln) / max(1, len(learning) - 1)  # 0 first drawn .. 1 last
        styles[ln] = dict(color=colour, ls="-." if variant else "-", marker=marker, lw=2.1 - 0.5 * rank,
                          ms=7.5 - 3.5 * rank, markeredgewidth=0, zorder=4 + rank)
    return styles


def figure(grid: dict[tuple, Cell], protocol: str, team_size: int, out_base: Path) -> dict:
    """Figure 3/4 (:func:`draw_figure`) into ``out_base.png`` and ``.svg``; returns what was drawn."""
    plt = _pyplot()
    fig, drawn = draw_figure(grid, protocol, team_size)
    fig.savefig(out_base.with_suffix(".png"), dpi=110)
    fig.savefig(out_base.with_suffix(".svg"), metadata={"Date": None})  # the same file for the same data
    plt.close(fig)
    return drawn


def points_band(points) -> tuple:
    """Per test phase: the seed-mean points and their 95% Wilson score interval.
    float (seeds, phases) -> (mean, lo, hi), each float (phases,)."""
    import numpy as np

    got = np.array([stats.bounded_mean_interval(points[:, k], 0, 2) for k in range(points.shape[1])])
    return got[:, 0], got[:, 1], got[:, 2]


def draw_figure(grid: dict[tuple, Cell], protocol: str, team_size: int) -> tuple:
    """Figure 3/4 of ``grid``'s cells of ``protocol`` and ``team_size``, as (matplotlib Figure,
    what was drawn): one panel per opponent Pr (1 to 0, in two rows), one line per learner
    (seed-mean points, its 95% Wilson band), one legend for the figure in
    the sixth cell. Bands are translucent and drawn below every
    line. PIPE trains 5x more games: its games are drawn on the CMAC learners' x scale (PIPE's
    last game at the others' last game) and labelled on a top axis of its own, as the paper's
    "varying x-axis scalings". What was drawn: ``panels`` (Prs), ``lines`` (Pr -> learners),
    ``missing`` ((learner, Pr) pairs)."""
    plt = _pyplot()
    from matplotlib.ticker import MaxNLocator

    here = {k: v for k, v in grid.items() if k[0] == protocol and k[1] == team_size}
    prs = sorted({k[3] for k in here} | set(PAPER_PRS), reverse=True)
    labels = sorted({k[2] for k in here}, key=_legend_order)
    styles = line_styles(labels)
    long_end = max((c.games.max() for k, c in here.items() if _own_axis(k[2]) and c.games.size), default=0)
    other_end = max((c.games.max() for k, c in here.items() if not _own_axis(k[2]) and c.games.size), default=0)
    long_scale = other_end / long_end if long_end and other_end else 1.0  # PIPE's games -> the others' x axis
    cols = 3 if len(prs) > 3 else len(prs)
    rows = -(-(len(prs) + 1) // cols)  # one more cell for the legend
    fig, axes = plt.subplots(rows, cols, figsize=(4.3 * cols, 3.3 * rows + 0.6), sharey=True, squeeze=False,
                             layout="constrained")
    cells_ = list(axes.flat)
    drawn = {"panels": [], "lines": {}, "missing": []}
    handles: dict[str, object] = {}
    seeds: dict[str, set] = {}
    for ax, pr in zip(cells_, prs):
        drawn["panels"].append(pr)
        ax.set_title(f"Opponent({pr:g})", fontsize=11, fontweight="bold")
        ax.set_ylim(-0.15, 2.15)
        ax.set_yticks([v for v, _ in POINT_TICKS], [t for _, t in POINT_TICKS])
        ax.set_yticks([0.5, 1.5], minor=True)
        ax.grid(alpha=0.3, which="both")
        ax.set_xlabel("training games")
        ax.set_xlim(0, 1.03 * (other_end or long_end) or None)  # every panel the same, empty ones too
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # games
        for ln in labels:
            cell = here.get((protocol, team_size, ln, pr))
            if cell is None:
                drawn["missing"].append((ln, pr))
                continue
            mean, lo, hi = points_band(cell.points)
            x = cell.games * (long_scale if _own_axis(ln) else 1.0)
            st = styles[ln]
            ax.fill_between(x, lo, hi, color=st["color"], alpha=BAND_ALPHA, linewidth=0, zorder=1)
            (line,) = ax.plot(x, mean, label=ln, **st)
            handles.setdefault(ln, line)
            seeds.setdefault(ln, set()).add(cell.n)
            drawn["lines"].setdefault(pr, []).append(ln)
        if long_scale != 1.0 and any(_own_axis(ln) for ln in drawn["lines"].get(pr, [])):
            top = ax.secondary_xaxis("top", functions=(lambda g: g / long_scale, lambda g: g * long_scale))
            first = next(ln for ln in labels if _own_axis(ln))
            top.set_xlabel(f"{learners.title(method(first))} training games", color=styles[first]["color"],
                           fontsize=8)
            top.tick_params(axis="x", colors=styles[first]["color"], labelsize=7)
            top.xaxis.set_major_locator(MaxNLocator(integer=True))
        if pr not in drawn["lines"]:
            ax.text(0.5, 0.5, "no trials", ha="center", va="center", transform=ax.transAxes, color="grey")
    for ax in cells_[:len(prs)]:
        if ax.get_subplotspec().is_first_col():
            ax.set_ylabel("points (seed mean)")
    legend_ax = cells_[len(prs)]
    for ax in cells_[len(prs):]:
        ax.axis("off")
    if handles:
        shown = [ln for ln in labels if ln in handles]
        legend_ax.legend([handles[ln] for ln in shown], [f"{ln} ({_seed_count(seeds[ln])})" for ln in shown],
                         loc="center", fontsize=10, frameon=False, title_fontsize=9,
                         title="learner (seeds); band: 95% Wilson\ninterval of the seed mean")
    fig.suptitle(f"Figure {FIGURE_NUMBER.get(team_size, '?')}: {team_size} player{'s' if team_size > 1 else ''} "
                 f"per team, protocol {protocol}: points per test phase against training games", fontsize=12)
    return fig, drawn


def _legend_order(label: str) -> tuple:
    """The learners in the paper's order, each followed by its other readings, the random team(s) last."""
    m, order = method(label), learners.order()
    return (m in learners.baselines(), order.index(m) if m in order else len(order), m, label != m, label)


def _seed_count(ns: set) -> str:
    return f"n={min(ns)}" if len(ns) == 1 else f"n={min(ns)}-{max(ns)}"


def fidelity_curves(curves: dict, chosen: list[str], baseline: str, path: Path) -> None:
    """The CMAC model's seed-mean points against training games, one line per reading in
    ``chosen`` (``curves``: name -> (games int (phases,), mean points float (phases,))), the
    ``baseline`` entry of ``curves`` dashed grey, into the PNG ``path``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name in chosen:
        games, pts = curves[name]
        ax.plot(games, pts, marker="o", ms=3, label=name, lw=2.5 if name == "default" else 1.5)
    if baseline in curves:
        games, pts = curves[baseline]
        ax.plot(games, pts, "--", color="grey", label=baseline)
    ax.set_xlabel("training games")
    ax.set_ylabel("mean points over seeds")
    ax.set_ylim(-0.05, 2.05)
    ax.set_title("CMAC model vs Opponent(1.0), 1 player: the best readings and the default")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def aggregate_figure(grid: dict[tuple, Cell], protocol: str, team_sizes, out_base: Path, seed: int,
                     n_boot: int) -> dict:
    """Every opponent at once, rliable's interval-estimate plot: per team size (a row of two
    panels) and learner label, the mean final-phase points over all five opponents with the
    stratified score interval the claims use (:func:`orchestration.statistics.stratified_mean_interval`,
    each opponent's 95% Wilson interval combined by MOVER), and the IQM of the final phase's
    goal difference with its 95% stratified-bootstrap interval
    (:func:`orchestration.statistics.stratified_interval`, seeds resampled within each
    opponent, seeded by ``(seed, "aggregate", "iqm", protocol, team size, learner)``). Only
    learners with every paper opponent are drawn. Into ``out_base.png``/``.svg``; returns
    ``{"drawn": bool, "estimates": {team size: {learner: {statistic: (point, lo, hi)}}}}``."""
    import numpy as np

    estimates: dict = {}
    for ts in team_sizes:
        labels = sorted({k[2] for k in grid if k[0] == protocol and k[1] == ts}, key=_legend_order)
        for ln in labels:
            got = [grid.get((protocol, ts, ln, pr)) for pr in PAPER_PRS]
            if any(c is None for c in got):
                continue
            pts = [c.points[:, -1] for c in got]
            diffs = [c.goals_for[:, -1] - c.goals_against[:, -1] for c in got]
            estimates.setdefault(ts, {})[ln] = {
                "mean points": stats.stratified_mean_interval(pts, 0, 2),
                "IQM goal difference": stats.stratified_interval(diffs, stats.iqm, (seed, "aggregate", "iqm", protocol,
                                                                                    ts, ln), n_boot)}
    if not estimates:
        return {"drawn": False, "estimates": {}}
    plt = _pyplot()
    sizes = sorted(estimates)
    height = max(len(v) for v in estimates.values())
    fig, axes = plt.subplots(len(sizes), 2, figsize=(11, 0.45 * height * len(sizes) + 1.6), squeeze=False,
                             layout="constrained")
    for row, ts in zip(axes, sizes):
        labels = list(estimates[ts])
        styles = line_styles(labels)
        for ax, stat in zip(row, ("mean points", "IQM goal difference")):
            for y, ln in enumerate(labels[::-1]):
                point, lo, hi = estimates[ts][ln][stat]
                ax.plot([lo, hi], [y, y], color=styles[ln]["color"], lw=6, alpha=0.45, solid_capstyle="butt")
                ax.plot([point], [y], marker="|", color=styles[ln]["color"], ms=14, mew=2)
            ax.set_yticks(range(len(labels)), labels[::-1])
            ax.grid(alpha=0.3, axis="x")
            ax.set_title(f"{ts} player{'s' if ts > 1 else ''}: {stat}, final phase", fontsize=10)
            if stat == "mean points":
                ax.set_xlim(-0.05, 2.05)
                ax.axvline(1, color="0.6", lw=1, ls=":")
            else:
                ax.axvline(0, color="0.6", lw=1, ls=":")
    fig.suptitle(f"Every opponent at once (protocol {protocol}): 95% intervals, mean points by the stratified score "
                 "interval, IQM by the stratified bootstrap", fontsize=11)
    fig.savefig(out_base.with_suffix(".png"), dpi=110)
    fig.savefig(out_base.with_suffix(".svg"), metadata={"Date": None})  # the same file for the same data
    plt.close(fig)
    return {"drawn": True, "estimates": estimates}
