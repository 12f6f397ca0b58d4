"""Figures 3-4 of the paper (section 4: points against training games, one panel per opponent
Pr) and the fidelity study's learning curves, drawn with matplotlib (Agg) into files.

Plotting only: the cells come from :mod:`orchestration.collect`, the bands from
:mod:`orchestration.statistics` (seeded by ``(seed, "band", protocol, team size, learner,
opponent Pr)``, so a line's band does not depend on which other lines are drawn).
"""

from __future__ import annotations

from pathlib import Path

from orchestration import statistics as stats
from orchestration.collect import BASELINES, LEARNER_ORDER, PAPER_PRS, Cell, method

FIGURE_NUMBER = {1: 3, 3: 4}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure(grid: dict[tuple, Cell], protocol: str, team_size: int, out_base: Path, seed: int, n_boot: int) -> dict:
    """Figure 3/4 into ``out_base.png`` and ``.svg``: one panel per opponent Pr, one line per
    learner (seed-mean points, 95% bootstrap band of ``n_boot`` resamples). Returns what was
    drawn: ``panels`` (Prs), ``lines`` (Pr -> learners), ``missing`` ((learner, Pr) pairs)."""
    plt = _pyplot()

    prs = sorted({k[3] for k in grid if k[0] == protocol and k[1] == team_size} | set(PAPER_PRS), reverse=True)
    learners = [ln for ln in LEARNER_ORDER if any(k[2] == ln for k in grid if k[0] == protocol and k[1] == team_size)]
    learners += sorted({k[2] for k in grid if k[0] == protocol and k[1] == team_size} - set(learners))
    fig, axes = plt.subplots(1, len(prs), figsize=(3.2 * len(prs), 3.4), sharey=True, squeeze=False)
    drawn = {"panels": [], "lines": {}, "missing": []}
    colors = {ln: ("grey" if method(ln) in BASELINES else f"C{i}") for i, ln in enumerate(learners)}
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
            mean, lo, hi = stats.interval(cell.points, (seed, "band", protocol, team_size, ln, pr), n_boot)
            target = ax
            if method(ln) == "pipe" and len(learners) > 1:  # PIPE plays 5x more games: its own x scale (top)
                twin = twin or ax.twiny()
                target = twin
                twin.set_xlabel("PIPE training games", color=colors[ln], fontsize=8)
                twin.tick_params(axis="x", colors=colors[ln], labelsize=7)
            style = "--" if method(ln) in BASELINES else "-"  # the baseline, not a method of the paper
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
