"""The paper's claims (section 4 "Results", "Score differences", the Discussion and the
Conclusion), each judged from the grid's test phases by a rule declared in
``docs/statistics.md``, one verdict per reading and team size, and beside it the family-wise
verdict.

A claim is data (:data:`CLAIMS`): the paper's own words with where they stand (one source, or
several quoted apart), the team size it is about, the rule in words and the function that
applies it. A rule sees one reading's cells (:class:`Grid`); a learner that reading did not
run (PIPE under a CMAC filter reading, say) is taken from the ``default`` reading, since the
reading does not change it, and the numbers say so. Verdicts: ``yes``, ``no``, ``not shown``
(the intervals cannot tell), ``n/a`` (cells missing). Every interval is a closed form or a
seeded bootstrap (:mod:`orchestration.statistics`); no verdict depends on Monte-Carlo luck
beyond the one bootstrap rule (score differences), whose resamples are enough that another
seed gives the same verdicts (tested).

Means over opponents are stratified: each opponent's Wilson interval, combined by MOVER
(:func:`orchestration.statistics.stratified_mean_interval`); the seeds of several opponents are
never pooled into one sample.

Family-wise: :func:`judge` counts the rows decided by an interval (m) and judges each again at
level 1 - 0.05/m (Bonferroni); a rule reads its level from :attr:`Grid.level`.

Vocabulary (``docs/statistics.md``): "wins on average" = mean final-phase points above 1 (the
Wilson interval's lower end above 1); "loses on average" = its upper end below 1; "about as well"
= the interval inside [0.5, 1.5]; "does not win" = the win share's upper end below 1/2;
"always" = every seed; "at least once" = some seed in some test phase; "often" = a share above
1/4; "mainly" = above 1/2; "hardly changes" = wins kept in above 80%.
"""

from __future__ import annotations

import csv
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

import learners  # the registry only (no learner module, no numba): names in prose, the paper's methods
from orchestration import statistics as stats
from orchestration import tables
from orchestration.collect import PAPER_PRS, Cell, cells, method
from orchestration.tables import greedy_note

#: the paper's methods its claims are about (registry entries with ``paper``; a claim names the
#: method it is about, a new learner is judged by the claims about "all methods")
CM, CQ, PIPE = "cmac_model", "cmac_q", "pipe"
STRONG = (0.0, 0.25)  # the paper's "good" / "strong" opponents
BETTER = (0.0, 0.25, 0.5)  # "the better teams"
WORSE = (0.75, 1.0)  # the rest: "the worst two teams"
OFTEN, MAINLY, HARDLY = 0.25, 0.5, 0.8
EVEN_MARGIN = 0.5
BAD_LOSS = 50  # goals: a test phase lost by at least this many tests "a really bad policy"
ALMOST_NEVER = 1 / 20  # "almost lets vanish the probability": below one phase in twenty
RESTARTS = (1, 10)  # "1 up to more than 10": the median trial within, the largest above the top
LEVEL = 0.95
FAMILY_ALPHA = 0.05
CLAIM_COLUMNS = ("id", "team_size", "section", "claim", "rule", "reading", "verdict", "familywise", "numbers")


class Grid:
    """One reading's cells of one protocol: ``cell(learner, pr, team_size)`` -> :class:`Cell`,
    falling back to the ``default`` reading's cell for a learner the reading did not run.
    ``level``: the confidence level every interval of a rule is computed at."""

    def __init__(self, by_reading: dict[str, dict[tuple, Cell]], reading: str, level: float = LEVEL):
        self.by_reading = by_reading
        self.reading = reading
        self.level = level
        self.borrowed: set[str] = set()

    def cell(self, learner: str, pr: float, team_size: int) -> Optional[Cell]:
        own = self.by_reading.get(self.reading, {}).get((team_size, learner, float(pr)))
        if own is not None or self.reading == "default":
            return own
        fallback = self.by_reading.get("default", {}).get((team_size, learner, float(pr)))
        if fallback is not None:
            self.borrowed.add(learner)
        return fallback

    def cells(self, learner: str, prs, team_size: int) -> Optional[list[Cell]]:
        got = [self.cell(learner, pr, team_size) for pr in prs]
        return None if any(c is None for c in got) else got


def grids(rows: list[dict]) -> dict[str, dict[tuple, Cell]]:
    """Rows of one protocol -> reading -> {(team size, learner, Pr): Cell} (the learner as its
    method: a side-by-side label ``"cmac_model [joint]"`` is ``cmac_model`` of reading ``joint``)."""
    out: dict[str, dict[tuple, Cell]] = {}
    for reading in sorted({r["reading"] for r in rows}):
        mine = [dict(r, learner=method(r["learner"])) for r in rows if r["reading"] == reading]
        out[reading] = {(k[1], k[2], k[3]): c for k, c in cells(mine).items()}
    return out


# ---- formatting of the numbers a verdict rests on ----------------------------------------------
def final_points(cell: Cell) -> np.ndarray:
    return cell.points[:, -1]


def points_text(cell: Cell) -> str:
    """"1.90 [1.53, 1.98] (19W 0T 1L)": the tables' mean final points [95% Wilson] and the
    seeds' outcomes."""
    p = final_points(cell)
    return f"{tables.points_text(cell)} ({int((p == 2).sum())}W {int((p == 1).sum())}T {int((p == 0).sum())}L)"


def share_text(k: int, n: int) -> str:
    lo, hi = stats.wilson(k, n)
    return f"{k}/{n} [{100 * lo:.0f}%, {100 * hi:.0f}%]"


def percent_text(mean: float, lo: float, hi: float) -> str:
    return f"{100 * mean:.0f}% [{100 * lo:.0f}%, {100 * hi:.0f}%]"


def signed_text(mean: float, lo: float, hi: float, scale: float = 1.0, digits: int = 2) -> str:
    return f"{scale * mean:+.{digits}f} [{scale * lo:+.{digits}f}, {scale * hi:+.{digits}f}]"


def _pr(pr: float) -> str:
    return f"Pr {pr:g}"


def _prs(prs) -> str:
    return "Pr " + ", ".join(f"{p:g}" for p in prs)


def _combine(verdicts: list[str]) -> str:
    """All parts yes: yes; any part no: no; else not shown."""
    if not verdicts or "n/a" in verdicts:
        return "n/a"
    if all(v == "yes" for v in verdicts):
        return "yes"
    return "no" if "no" in verdicts else "not shown"


def _decide(lo: float, hi: float, threshold: float) -> str:
    """yes if the interval lies above ``threshold``, no if below, else not shown."""
    return "yes" if lo > threshold else "no" if hi < threshold else "not shown"


def _decide_below(lo: float, hi: float, threshold: float) -> str:
    """yes if the interval lies below ``threshold``, no if above, else not shown."""
    return "yes" if hi < threshold else "no" if lo > threshold else "not shown"


def _greedy_note(learner: str, cell: Cell) -> str:
    note = greedy_note(learner, cell)
    return f"; {note.strip()[1:-1]}, only the final one greedy" if note else ""


# ---- rules -------------------------------------------------------------------------------------
Verdict = tuple[str, str]
Rule = Callable[[Grid], Verdict]


def _per_cell(learner: str, prs, team_size: int, test: Callable[[Cell, float], str]) -> Rule:
    def rule(g: Grid) -> Verdict:
        parts, numbers = [], []
        for pr in prs:
            cell = g.cell(learner, pr, team_size)
            if cell is None:
                parts.append("n/a")
                numbers.append(f"{_pr(pr)}: missing")
                continue
            parts.append(test(cell, g.level))
            numbers.append(f"{_pr(pr)} {parts[-1]}: {points_text(cell)}{_greedy_note(learner, cell)}")
        return _combine(parts), "; ".join(numbers)
    return rule


def wins_on_average(learner: str, prs, team_size: int) -> Rule:
    def test(cell, level):
        _, lo, hi = tables.points_interval(cell, level)
        return _decide(lo, hi, 1)
    return _per_cell(learner, prs, team_size, test)


def loses_on_average(learner: str, prs, team_size: int) -> Rule:
    def test(cell, level):
        _, lo, hi = tables.points_interval(cell, level)
        return _decide_below(lo, hi, 1)
    return _per_cell(learner, prs, team_size, test)


def about_even(learner: str, prs, team_size: int) -> Rule:
    def test(cell, level):
        _, lo, hi = tables.points_interval(cell, level)
        if 1 - EVEN_MARGIN <= lo and hi <= 1 + EVEN_MARGIN:
            return "yes"
        return "no" if lo > 1 or hi < 1 else "not shown"
    return _per_cell(learner, prs, team_size, test)


def every_seed(learner: str, prs, team_size: int, event: Callable[[Cell], np.ndarray], what: str) -> Rule:
    """Every seed has ``event`` (bool (seeds,)) against every one of ``prs``: yes, else no (a
    count, no interval)."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, prs, team_size)
        if got is None:
            return "n/a", "cells missing"
        hits = [event(c) for c in got]
        return ("yes" if all(h.all() for h in hits) else "no",
                f"{what}: " + "; ".join(f"{_pr(pr)} {int(h.sum())}/{h.size}" for pr, h in zip(prs, hits)))
    return rule


def always_wins(learner: str, prs, team_size: int) -> Rule:
    """Every seed wins its final test against each of ``prs``."""
    return every_seed(learner, prs, team_size, lambda c: final_points(c) == 2, "seeds winning their final test")


def _share_test(event: Callable[[Cell], np.ndarray], threshold: float, above: bool = True):
    def test(cell, level):
        hits = event(cell)
        lo, hi = stats.wilson(int(hits.sum()), hits.size, level)
        return (_decide if above else _decide_below)(lo, hi, threshold)
    return test


def _stratified_shares(strata: list[np.ndarray], threshold: float, above: bool, level: float) -> tuple[str, tuple]:
    """The stratified mean of per-seed values in [0, 1] (a list per opponent) against
    ``threshold``: (verdict, (mean, lo, hi))."""
    est = stats.stratified_mean_interval(strata, 0, 1, level)
    return (_decide if above else _decide_below)(est[1], est[2], threshold), est


def share_rule(learner: str, prs, team_size: int, event: Callable[[Cell], np.ndarray], what: str,
               threshold: float, above: bool = True) -> Rule:
    """The share of seeds with ``event`` (bool (seeds,)), its mean over ``prs`` stratified by
    opponent (one opponent: its Wilson interval): yes if the interval lies above ``threshold``
    (below it, with ``above=False``), no if it lies on the other side."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, prs, team_size)
        if got is None:
            return "n/a", "cells missing"
        hits = [event(c).astype(np.float64) for c in got]
        verdict, est = _stratified_shares(hits, threshold, above, g.level)
        per = ", ".join(f"{_pr(pr)} {share_text(int(h.sum()), h.size)}" for pr, h in zip(prs, hits))
        if len(prs) == 1:
            return verdict, f"{what}: {per}"
        return verdict, f"{what}, mean over {_prs(prs)}: {percent_text(*est)} ({per})"
    return rule


def only_wins_against(learner: str, prs, team_size: int) -> Rule:
    """Wins on average against ``prs`` and does not win (win share below 1/2) against the rest."""
    wins = wins_on_average(learner, prs, team_size)
    others = [pr for pr in PAPER_PRS[::-1] if pr not in prs]

    def rule(g: Grid) -> Verdict:
        verdict, numbers = wins(g)
        parts, more = [verdict], [numbers]
        for pr in others:
            cell = g.cell(learner, pr, team_size)
            if cell is None:
                parts.append("n/a")
                continue
            parts.append(_share_test(lambda c: final_points(c) == 2, 0.5, above=False)(cell, g.level))
            more.append(f"{_pr(pr)} {parts[-1]}: {points_text(cell)}")
        return _combine(parts), "; ".join(more)
    return rule


def _points_strata(g: Grid, learner: str, prs, team_size: int, games: Optional[int] = None) -> Optional[list[np.ndarray]]:
    """Per opponent of ``prs``, the seeds' points at the final phase (or the phase after
    ``games`` training games); None if a cell or that phase is missing."""
    got = g.cells(learner, prs, team_size)
    if got is None:
        return None
    if games is None:
        return [final_points(c) for c in got]
    cols = [np.flatnonzero(c.games == games) for c in got]
    if any(col.size == 0 for col in cols):
        return None
    return [c.points[:, col[0]] for c, col in zip(got, cols)]


def _mean_of_means(strata: list[np.ndarray]) -> float:
    return float(np.mean([s.mean() for s in strata]))


def better(a: str, b: str, prs, team_size: int, games: Optional[int] = None) -> Rule:
    """``a``'s mean points over ``prs`` above ``b``'s (final phase, or the phase after ``games``
    training games): the stratified score interval of the difference above 0."""
    def rule(g: Grid) -> Verdict:
        pa, pb = _points_strata(g, a, prs, team_size, games), _points_strata(g, b, prs, team_size, games)
        if pa is None or pb is None:
            return "n/a", "cells missing"
        est = stats.stratified_difference_interval(pa, pb, 0, 2, g.level)
        when = "final phase" if games is None else f"after {games} training games"
        return (_decide(est[1], est[2], 0),
                f"{learners.title(a)} − {learners.title(b)}, mean points ({when}, mean over {_prs(prs)}, stratified): "
                f"{signed_text(*est)} ({_mean_of_means(pa):.2f} vs {_mean_of_means(pb):.2f})")
    return rule


def better_against(learner: str, pr_a: float, pr_b: float, team_size: int) -> Rule:
    """``learner``'s final points against Opponent(pr_a) above those against Opponent(pr_b)."""
    def rule(g: Grid) -> Verdict:
        ca, cb = g.cell(learner, pr_a, team_size), g.cell(learner, pr_b, team_size)
        if ca is None or cb is None:
            return "n/a", "cells missing"
        est = stats.bounded_difference_interval(final_points(ca), final_points(cb), 0, 2, g.level)
        return (_decide(est[1], est[2], 0),
                f"{_pr(pr_a)} − {_pr(pr_b)}: {signed_text(*est)} "
                f"({_pr(pr_a)}: {points_text(ca)}; {_pr(pr_b)}: {points_text(cb)})")
    return rule


def jumps_at_end(learner: str, pr: float, team_size: int) -> Rule:
    """The paired sign rule: of the seeds whose final points differ from the previous phase's,
    the share that went up, above 1/2."""
    def rule(g: Grid) -> Verdict:
        cell = g.cell(learner, pr, team_size)
        if cell is None or cell.points.shape[1] < 2:
            return "n/a", "cells missing"
        before, after = cell.points[:, -2], cell.points[:, -1]
        ups, downs, lo, hi = stats.sign_interval(before, after, g.level)
        return (_decide(lo, hi, 0.5),
                f"{_pr(pr)}, final vs previous phase per seed: {ups} up, {downs} down, {cell.n - ups - downs} "
                f"unchanged; up among the changed: {share_text(ups, ups + downs)} "
                f"(mean points {before.mean():.2f} → {after.mean():.2f}){_greedy_note(learner, cell)}")
    return rule


def won_at_least_once(learner: str, team_size: int) -> Rule:
    """Against every opponent some seed wins some test phase."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, PAPER_PRS, team_size)
        if got is None:
            return "n/a", "cells missing"
        won = [int(_won_some_phase(c).sum()) for c in got]
        return ("yes" if all(w > 0 for w in won) else "no",
                "seeds that win some test phase: " + ", ".join(f"{_pr(pr)} {w}/{c.n}"
                                                             for pr, w, c in zip(PAPER_PRS, won, got)))
    return rule


def _steady_pairs(cell: Cell, after: int = 0):
    """Per seed, the pairs (k - 1, k) of consecutive test phases with no restart between them
    (``cell.restarts``: the cumulative restarts), the first after ``after`` training games: a
    list of index arrays ``k``."""
    if cell.restarts is None:
        return None
    ks = np.arange(1, cell.games.size)
    ks = ks[cell.games[ks - 1] >= after]
    return [ks[cell.restarts[i, ks] == cell.restarts[i, ks - 1]] for i in range(cell.n)]


def _cm_strata(g: Grid, team_size: int, per_seed: Callable[[Cell, int], Optional[float]],
               prs=PAPER_PRS) -> Optional[tuple[list[np.ndarray], list[float]]]:
    """Per opponent of ``prs``, the CMAC model's ``per_seed(cell, i)`` values (None leaves the
    seed out); opponents with no seed left are dropped. Returns (strata, their Prs), or None
    where a cell or its restart counts are missing."""
    strata, kept = [], []
    for pr in prs:
        cell = g.cell(CM, pr, team_size)
        if cell is None or cell.restarts is None:
            return None
        values = [v for v in (per_seed(cell, i) for i in range(cell.n)) if v is not None]
        if values:
            strata.append(np.array(values, np.float64))
            kept.append(pr)
    return strata, kept


def _seed_mean_rule(team_size: int, per_seed: Callable[[Cell, int], Optional[float]], low: float, threshold: float,
                    what: str, unit: str) -> Rule:
    """A per-seed value in ``[low, 1]`` (a share, or an excess of shares), the CMAC model's,
    its mean over the opponents stratified (seeds the unit): above ``threshold`` yes, below no."""
    def rule(g: Grid) -> Verdict:
        got = _cm_strata(g, team_size, per_seed)
        if got is None:
            return "n/a", "cells or restart counts missing"
        strata, kept = got
        if not strata:
            return "n/a", f"no seed with {unit}"
        est = stats.stratified_mean_interval(strata, low, 1, g.level)
        left = [pr for pr in PAPER_PRS if pr not in kept]
        gone = f"; no seed with {unit} vs {_prs(left)}" if left else ""
        per = ", ".join(f"{_pr(pr)} {100 * s.mean():.0f}% of {s.size}" for pr, s in zip(kept, strata))
        text = percent_text(*est) if low == 0 else signed_text(*est, scale=100, digits=0) + " percentage points"
        return _decide(est[1], est[2], threshold), f"{what}, mean over the opponents: {text} ({per} seeds){gone}"
    return rule


def wins_kept(team_size: int, threshold: float, after: int) -> Rule:
    """Of the CMAC model's pairs of consecutive test phases after ``after`` training games with
    no restart between them and a win in the first, the share whose second is a win: per seed,
    stratified over the opponents, above ``threshold``."""
    def per_seed(cell: Cell, i: int) -> Optional[float]:
        ks = _steady_pairs(cell, after)[i]
        won = ks[cell.points[i, ks - 1] == 2]
        return float((cell.points[i, won] == 2).mean()) if won.size else None
    return _seed_mean_rule(team_size, per_seed, 0, threshold,
                           f"wins kept to the next phase without a restart (after {after} games)", "a steady win")


def kept_beyond_independence(team_size: int) -> Rule:
    """Per seed, the share of its steady pairs whose outcome is kept minus the share expected
    if each second outcome were independent of the first (drawn from the opponent's outcome
    shares over its steady pairs' phases): stratified over the opponents, above 0."""
    def per_seed(cell: Cell, i: int) -> Optional[float]:
        pairs = _steady_pairs(cell, 0)
        ends = np.concatenate([np.concatenate([cell.points[j, ks - 1], cell.points[j, ks]]) for j, ks in enumerate(pairs)])
        ks = pairs[i]
        if not ks.size:
            return None
        share = {o: float((ends == o).mean()) for o in (0, 1, 2)}
        first, second = cell.points[i, ks - 1], cell.points[i, ks]
        return float((first == second).mean() - np.mean([share[int(o)] for o in first]))
    return _seed_mean_rule(team_size, per_seed, -1, 0,
                           "outcome kept without a restart, minus the share kept if phases were independent",
                           "a steady pair")


def improvements_from_restarts(team_size: int) -> Rule:
    """Of the CMAC model's increases in points between consecutive test phases, the share with a
    restart between them above 1/2 (per seed, stratified over the opponents; seeds that never
    improved left out)."""
    def per_seed(cell: Cell, i: int) -> Optional[float]:
        up = np.flatnonzero(np.diff(cell.points[i]) > 0) + 1
        return float((cell.restarts[i, up] != cell.restarts[i, up - 1]).mean()) if up.size else None
    return _seed_mean_rule(team_size, per_seed, 0, MAINLY, "improvements with a restart between the phases",
                           "an improvement")


def single_agent_better(methods) -> Rule:
    """Every method's mean final points over the five opponents higher with 1 player than with 3
    (the stratified score interval of the difference)."""
    def rule(g: Grid) -> Verdict:
        parts, numbers = [], []
        for ln in methods:
            p1, p3 = _points_strata(g, ln, PAPER_PRS, 1), _points_strata(g, ln, PAPER_PRS, 3)
            if p1 is None or p3 is None:
                parts.append("n/a")
                continue
            est = stats.stratified_difference_interval(p1, p3, 0, 2, g.level)
            parts.append(_decide(est[1], est[2], 0))
            numbers.append(f"{learners.title(ln)} {signed_text(*est)}")
        return (_combine(parts),
                "1 − 3 players, mean final points over all opponents (stratified): " + "; ".join(numbers))
    return rule


def wins_against_most(learner: str, team_size: int, at_least: int) -> Rule:
    """Wins on average against at least ``at_least`` of the five opponents."""
    def rule(g: Grid) -> Verdict:
        verdicts, numbers = [], []
        for pr in PAPER_PRS[::-1]:
            v, n = wins_on_average(learner, [pr], team_size)(g)
            verdicts.append(v)
            numbers.append(n)
        if "n/a" in verdicts:
            return "n/a", "cells missing"
        yes, no = verdicts.count("yes"), verdicts.count("no")
        verdict = "yes" if yes >= at_least else ("no" if len(verdicts) - no < at_least else "not shown")
        return verdict, f"wins on average against {yes} of {len(verdicts)}: " + "; ".join(numbers)
    return rule


def best_score_above(a: str, others, pr: float, team_size: int, seed: int, n_boot: int) -> Rule:
    """``a``'s held-out best-phase goal difference above each of ``others``' against Opponent(pr)
    (the phase chosen on half of the seeds and scored on the other half, so a learner with more
    test phases gains nothing from choosing among them); the interval of the difference from
    independent bootstraps of the whole choice, its quantiles at the grid's level."""
    def rule(g: Grid) -> Verdict:
        ca = g.cell(a, pr, team_size)
        if ca is None:
            return "n/a", "cells missing"
        parts, numbers = [], []
        ha = stats.held_out_best(ca.goals_for, ca.goals_against, seed=(seed, "held_out", a, pr, team_size))
        ba = stats.held_out_bootstrap(ca.goals_for, ca.goals_against, (seed, "held_out_boot", a, pr, team_size),
                                      n_boot)
        tail = (1 - g.level) / 2
        for b in others:
            cb = g.cell(b, pr, team_size)
            if cb is None:
                parts.append("n/a")
                continue
            hb = stats.held_out_best(cb.goals_for, cb.goals_against, seed=(seed, "held_out", b, pr, team_size))
            bb = stats.held_out_bootstrap(cb.goals_for, cb.goals_against, (seed, "held_out_boot", b, pr, team_size),
                                          n_boot)
            m = min(ba.size, bb.size)
            d = ha["diff"] - hb["diff"]
            if m == 0:
                parts.append("not shown")
                continue
            lo, hi = (float(x) for x in np.quantile(ba[:m] - bb[:m], [tail, 1 - tail]))
            lo, hi = min(lo, d), max(hi, d)
            parts.append(_decide(lo, hi, 0))
            numbers.append(f"− {learners.title(b)} ({hb['diff']:+.1f}): {d:+.1f} "
                           + ("(all seeds alike)" if hi - lo < 0.05 else f"[{lo:+.1f}, {hi:+.1f}]"))
        return _combine(parts), f"held-out best goal difference, {learners.title(a)} {ha['diff']:+.1f}; " + "; ".join(numbers)
    return rule


def continually_losing(team_size: int) -> Rule:
    """Some seed of the CMAC model loses every test phase, and the share of such seeds over the
    better opponents (stratified) above that over the worse two."""
    def rule(g: Grid) -> Verdict:
        better_, worse = g.cells(CM, BETTER, team_size), g.cells(CM, WORSE, team_size)
        if better_ is None or worse is None:
            return "n/a", "cells missing"
        lost = [(c.points == 0).all(axis=1).astype(np.float64) for c in better_ + worse]
        some = "yes" if any(x.any() for x in lost) else "no"
        est = stats.stratified_difference_interval(lost[:len(BETTER)], lost[len(BETTER):], 0, 1, g.level)
        per = ", ".join(f"{_pr(pr)} {int(x.sum())}/{x.size}" for pr, x in zip(BETTER + WORSE, lost))
        return (_combine([some, _decide(est[1], est[2], 0)]),
                f"seeds losing every test phase: {per}; share over {_prs(BETTER)} − over {_prs(WORSE)} (stratified): "
                f"{signed_text(*est, scale=100, digits=0)} percentage points")
    return rule


def restart_range(team_size: int, low: int, high: int) -> Rule:
    """The CMAC model's restarts per trial (its count at the final phase), over every opponent:
    yes if the median trial lies in [low, high] and the largest above ``high``, else no."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(CM, PAPER_PRS, team_size)
        if got is None or any(c.restarts is None for c in got):
            return "n/a", "cells or restart counts missing"
        counts = np.concatenate([c.restarts[:, -1] for c in got])
        median, top = float(np.median(counts)), int(counts.max())
        return ("yes" if low <= median <= high and top > high else "no",
                f"restarts per trial ({counts.size} trials): median {median:g}, smallest {int(counts.min())}, "
                f"largest {top}")
    return rule


def bad_policies(team_size: int, goals: int, threshold: float) -> Rule:
    """Per seed the share of test phases lost by at least ``goals``; over the five opponents
    (stratified) PIPE's below ``threshold`` and below the CMAC model's."""
    def rule(g: Grid) -> Verdict:
        shares = {}
        for ln in (PIPE, CM):
            got = g.cells(ln, PAPER_PRS, team_size)
            if got is None:
                return "n/a", "cells missing"
            shares[ln] = [((c.goals_against - c.goals_for) >= goals).mean(axis=1) for c in got]
        own = stats.stratified_mean_interval(shares[PIPE], 0, 1, g.level)
        diff = stats.stratified_difference_interval(shares[PIPE], shares[CM], 0, 1, g.level)
        return (_combine([_decide_below(own[1], own[2], threshold), _decide_below(diff[1], diff[2], 0)]),
                f"test phases lost by {goals} goals or more, per seed, mean over all opponents (stratified): "
                f"PIPE {percent_text(*own)}; the CMAC model "
                f"{percent_text(*stats.stratified_mean_interval(shares[CM], 0, 1, g.level))}; "
                f"PIPE − CMAC model {signed_text(*diff, scale=100, digits=0)} percentage points")
    return rule


def extreme(side: str, paper: float, pr: float, team_size: int) -> Rule:
    """The largest goals ``side`` ("for" or "against") of any of the CMAC model's test phases
    against Opponent(pr), judged against the paper's ``paper`` by the table band
    (:func:`orchestration.tables.match_band`): inside yes, outside no."""
    def rule(g: Grid) -> Verdict:
        cell = g.cell(CM, pr, team_size)
        if cell is None:
            return "n/a", "cells missing"
        goals = cell.goals_for if side == "for" else cell.goals_against
        top = float(goals.max())
        lo, hi = tables.match_band(paper)
        seed, phase = np.unravel_index(int(np.argmax(goals)), goals.shape)
        return ("yes" if lo <= top <= hi else "no",
                f"{_pr(pr)}, the largest goals {side} of a test phase: {top:g} (seed {cell.seeds[seed]}, after "
                f"{int(cell.games[phase])} games); the paper's {paper:g}, matching band [{lo:g}, {hi:g}]")
    return rule


def _never_scores(c: Cell) -> np.ndarray:
    return (c.goals_for == 0).all(axis=1)


def _no_final_goal(c: Cell) -> np.ndarray:
    return c.goals_for[:, -1] == 0


def _scores(c: Cell) -> np.ndarray:
    return (c.goals_for > 0).any(axis=1)


def _won_some_phase(c: Cell) -> np.ndarray:
    return (c.points == 2).any(axis=1)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: ``id``; ``sources``, the paper's words as written with where they
    stand, ``((section, words), ...)`` (several where the paper says it in several places);
    ``part``, which comparison of the words this row judges ("vs PIPE"); the team size it is
    about (0: both compared); the rule in words; ``make(seed, n_boot) -> Rule``; ``headline``;
    ``by_interval``: False for a rule decided by counting (no interval, so outside the
    family-wise correction)."""

    id: str
    sources: tuple[tuple[str, str], ...]
    team_size: int
    rule: str
    make: Callable[[int, int], Rule]
    headline: bool = False
    by_interval: bool = True
    part: str = ""

    @property
    def section(self) -> str:
        return "; ".join(s for s, _ in self.sources)

    @property
    def quote(self) -> str:
        """The words, sources joined by " — ", and the part judged."""
        return " — ".join(w for _, w in self.sources) + (f": {self.part}" if self.part else "")


def cite(claim: Claim) -> str:
    """“words” (section), each source apart, then the part judged: the claim as the tables print it."""
    return "; ".join(f"“{w}” ({s})" for s, w in claim.sources) + (f", {claim.part}" if claim.part else "")


R1, R3, SD, DISC = "4 Results: 1-player", "4 Results: 3-players", "4 Score differences", "4 Discussion"
OUTPERFORM = (("Abstract", "Variants thereof outperform both Q(λ)-learning with CMACs and the evolutionary method "
               "... PIPE"),
              ("5 Conclusion", "tends to outperform both PIPE and a Q(λ)/CMAC combination"))


def _claims() -> list[Claim]:
    c: list[Claim] = []

    def add(id_, section, quote, ts, rule, make, headline=False, by_interval=True, part="", sources=None):
        c.append(Claim(id_, sources or ((section, quote),), ts, rule, make, headline, by_interval, part))

    for ts in (1, 3):
        for other, tag in ((CQ, "q"), (PIPE, "p")):
            add(f"H{ts}{tag}", None, None, ts,
                f"CMAC model − {learners.title(other)}, mean final points over all five opponents: stratified score interval "
                "above 0", lambda s, n, ts=ts, other=other: better(CM, other, PAPER_PRS, ts), headline=True,
                part=f"vs {learners.title(other)}", sources=OUTPERFORM)
        add(f"H{ts}b", "5 Conclusion", "Especially against better opponents CMAC models proved superior", ts,
            "CMAC model − CMAC-Q and − PIPE, mean final points over Opponent(0, 0.25, 0.5): both stratified "
            "intervals above 0",
            lambda s, n, ts=ts: lambda g: _both(better(CM, CQ, BETTER, ts)(g), better(CM, PIPE, BETTER, ts)(g)))
    add("R1a", R1, "on average our CMAC model wins against almost all training programs", 1,
        "wins on average (points interval above 1) against at least 4 of the 5 opponents",
        lambda s, n: wins_against_most(CM, 1, 4))
    add("R1b", R1, "Only against the best 1-player team (Pr = 0) it wins as often as it loses", 1,
        f"vs Pr 0: mean final points' interval inside [1 − {EVEN_MARGIN}, 1 + {EVEN_MARGIN}]",
        lambda s, n: about_even(CM, [0.0], 1))
    add("R1c", R1, "and often plays ties (it finds a blocking strategy leading to a 0-0 result)", 1,
        "vs Pr 0: share of seeds whose final test is a tie above 1/4",
        lambda s, n: share_rule(CM, [0.0], 1, lambda c: final_points(c) == 1, "final ties", OFTEN))
    for ts, id_, section, words in ((1, "R1d", R1, "Against the worst two teams, CMAC model always finds winning "
                                     "strategies"),
                                    (3, "R3a", R3, "Again, CMAC model always learns winning strategies against the "
                                     "worst 2 opponents")):
        add(id_, section, words, ts, "every seed wins its final test vs Pr 1 and 0.75",
            lambda s, n, ts=ts: always_wins(CM, [1.0, 0.75], ts), headline=True, by_interval=False,
            part="as: every seed wins its final test")
        add(f"{id_}-alt", section, words, ts, "other operationalisation: every seed wins some test phase vs Pr 1 "
            "and 0.75", lambda s, n, ts=ts: every_seed(CM, [1.0, 0.75], ts, _won_some_phase,
                                                      "seeds winning some test phase"),
            headline=True, by_interval=False, part="as: every seed wins some test phase")
        if ts == 1:
            add("R1e", R1, "CMAC-Q(λ) finds programs that on average win against the random team", 1,
                "CMAC-Q wins on average vs Pr 1", lambda s, n: wins_on_average(CQ, [1.0], 1))
            add("R1f", R1, "It learns to play about as well as the 75% random and 50% random teams", 1,
                f"CMAC-Q vs Pr 0.75 and 0.5: mean final points' interval inside [1 − {EVEN_MARGIN}, 1 + {EVEN_MARGIN}]",
                lambda s, n: about_even(CQ, [0.75, 0.5], 1))
            add("R1g", R1, "CMAC-Q(λ) is no match against the best opponent", 1,
                "CMAC-Q loses on average vs Pr 0 (points interval below 1)", lambda s, n: loses_on_average(CQ, [0.0], 1))
            add("R1h", R1, "CMAC-Q(λ) is no match against the best opponent, and although it seems that performance "
                "jumps up at the end of the trial", 1,
                "CMAC-Q vs Pr 0, the paired rule: of the seeds whose final points differ from the previous phase's, "
                "the share that went up above 1/2 (its final test is its only greedy one)",
                lambda s, n: jumps_at_end(CQ, 0.0, 1))
            add("R1i", R1, "PIPE is able to find programs beating the random team", 1,
                "PIPE wins on average vs Pr 1", lambda s, n: wins_on_average(PIPE, [1.0], 1))
            add("R1j", R1, "and quite often discovers programs that win against 75% random teams", 1,
                "PIPE vs Pr 0.75: share of seeds that win some test phase above 1/4",
                lambda s, n: share_rule(PIPE, [0.75], 1, _won_some_phase, "seeds winning a phase", OFTEN))
            add("R1k", R1, "It encounters great difficulties in learning good strategies against the better teams", 1,
                "PIPE loses on average vs Pr 0.5, 0.25 and 0", lambda s, n: loses_on_average(PIPE, BETTER, 1))
    add("R3b", R3, "It loses on average against the best 3-player team (with Pr = 0.25)", 3,
        "the CMAC model loses on average vs Pr 0.25", lambda s, n: loses_on_average(CM, [0.25], 3))
    add("R3c", R3, "this strategy mixture works better than always using the deterministic program (Pr = 0)", 3,
        "the CMAC model's final points vs Pr 0 above those vs Pr 0.25 (Newcombe)",
        lambda s, n: better_against(CM, 0.0, 0.25, 3))
    add("R3d", R3, "against which CMAC model plays ties or even wins", 3,
        "vs Pr 0: share of seeds losing their final test below 1/2",
        lambda s, n: share_rule(CM, [0.0], 3, lambda c: final_points(c) == 0, "final losses", 0.5, above=False))
    add("R3e", R3, "CMAC-Q is clearly worse than CMAC model", 3,
        "CMAC model − CMAC-Q, mean final points over all opponents: stratified score interval above 0",
        lambda s, n: better(CM, CQ, PAPER_PRS, 3))
    add("R3f", R3, "it learns to win only against the worst opponent", 3,
        "CMAC-Q wins on average vs Pr 1, and its win share is below 1/2 against every other opponent",
        lambda s, n: only_wins_against(CQ, [1.0], 3))
    add("R3g", R3, "PIPE performs well only against random and 75% random opponents", 3,
        "PIPE wins on average vs Pr 1 and 0.75, and its win share is below 1/2 against the others",
        lambda s, n: only_wins_against(PIPE, [1.0, 0.75], 3))
    add("R3h", R3, "For the better opponents it runs into the same problems as mentioned above", 3,
        "PIPE loses on average vs Pr 0.5, 0.25 and 0 (the rule of R1k, great difficulties)",
        lambda s, n: loses_on_average(PIPE, BETTER, 3))
    for ts in (1, 3):
        add(f"S{ts}a", SD, "PIPE performs better against the weakest opponent than CMAC-models or CMAC-Q", ts,
            "vs Pr 1: PIPE's held-out best-phase goal difference above the CMAC model's and CMAC-Q's (bootstrap of "
            "the whole choice)", lambda s, n, ts=ts: best_score_above(PIPE, [CM, CQ], 1.0, ts, s, n),
            headline=ts == 1)
        add(f"S{ts}b", SD, "PIPE often cannot score against strong opponents", ts,
            "vs Pr 0 and 0.25: share of PIPE's seeds that score in no test phase, mean over the two (stratified), "
            "above 1/4",
            lambda s, n, ts=ts: share_rule(PIPE, STRONG, ts, _never_scores, "seeds never scoring", OFTEN),
            part="as: seeds that score in no test phase")
        add(f"S{ts}b-alt", SD, "PIPE often cannot score against strong opponents", ts,
            "other operationalisation: vs Pr 0 and 0.25, share of PIPE's seeds that score no goal in their final "
            "test, mean over the two (stratified), above 1/4",
            lambda s, n, ts=ts: share_rule(PIPE, STRONG, ts, _no_final_goal, "seeds without a final goal", OFTEN),
            part="as: seeds that score no goal in their final test")
        add(f"S{ts}c", SD, "CMAC-models, however, do score against the good opponents", ts,
            "vs Pr 0 and 0.25: share of the CMAC model's seeds that score in some test phase, mean over the two "
            "(stratified), above 1/2",
            lambda s, n, ts=ts: share_rule(CM, STRONG, ts, _scores, "seeds scoring", MAINLY))
        add(f"S{ts}d", SD, "and are able to find (at least once) winning policies against all opponents", ts,
            "against every opponent some seed of the CMAC model wins some test phase",
            lambda s, n, ts=ts: won_at_least_once(CM, ts), by_interval=False)
        if ts == 1:
            add("S1e", SD, "in some experiments with the 1-player CMAC model, opponent(0.0) may continuously win "
                "760-0 in test matches", 1, "the largest goals against of any of the CMAC model's test phases vs "
                "Pr 0 within the table band of 760 (a factor of 2)",
                lambda s, n: extreme("against", 760, 0.0, 1), by_interval=False)
            add("S1f", "Table 1 note", "Although CMAC-models were sometimes able to score 7 goals", 1,
                "the largest goals for of any of the CMAC model's test phases vs Pr 0 within the table band of 7 (a "
                "factor of 2)", lambda s, n: extreme("for", 7, 0.0, 1), by_interval=False)
        add(f"S{ts}g", SD, "PIPE has a small advantage here, since it uses the best program of the last generation "
            "for testing and thus almost lets vanish the probability of testing a really bad policy", ts,
            f"per seed, the share of test phases lost by {BAD_LOSS} goals or more, mean over all opponents "
            f"(stratified): PIPE's below 1/{round(1 / ALMOST_NEVER)} and below the CMAC model's",
            lambda s, n, ts=ts: bad_policies(ts, BAD_LOSS, ALMOST_NEVER))
        add(f"D{ts}a", DISC, "given sufficient experiences (5-20 learning games), the policy will hardly change "
            "anymore", ts, "wins kept: of the CMAC model's consecutive phases after 20 games without a restart "
            "between them and a win in the first, the share whose second is a win, per seed, mean over the "
            "opponents (stratified) above 80%", lambda s, n, ts=ts: wins_kept(ts, HARDLY, 20))
        add(f"D{ts}b", DISC, "tested strategies often remain either winners or losers", ts,
            "the CMAC model's outcome kept between consecutive phases without a restart, minus the share kept if "
            "the phases were independent, per seed, mean over the opponents (stratified) above 0",
            lambda s, n, ts=ts: kept_beyond_independence(ts))
        add(f"D{ts}c", DISC, "the step-wise improvements shown in the learning curves are mainly due to multiple "
            "restarts", ts, "of the CMAC model's improvements between consecutive phases, the share with a restart "
            "between them, per seed, mean over the opponents (stratified) above 1/2",
            lambda s, n, ts=ts: improvements_from_restarts(ts))
        add(f"D{ts}d", DISC, "They may result in continually losing policies (especially against better opponents)",
            ts, "some seed of the CMAC model loses every test phase, and the share of such seeds over Pr 0, 0.25, "
            "0.5 minus that over Pr 0.75, 1 (stratified) above 0", lambda s, n, ts=ts: continually_losing(ts))
        add(f"D{ts}e", DISC, "For such reasons we performed multiple restarts (1 up to more than 10)", ts,
            f"the CMAC model's restarts per trial, every opponent: the median within [{RESTARTS[0]}, {RESTARTS[1]}] "
            f"and the largest above {RESTARTS[1]}", lambda s, n, ts=ts: restart_range(ts, *RESTARTS),
            by_interval=False)
        add(f"Q{ts}", "1 Introduction", "CMAC models can quickly learn to play a good soccer game", ts,
            "after 20 training games (CMAC-Q's first test), the CMAC model's mean points over all opponents above "
            "CMAC-Q's (stratified score interval)", lambda s, n, ts=ts: better(CM, CQ, PAPER_PRS, ts, games=20))
    add("D0", DISC, "All methods perform better in the single agent case", 0,
        "every learner's mean final points over all opponents higher with 1 player than with 3 (stratified score "
        "interval)", lambda s, n: single_agent_better(learners.paper_methods()), headline=True)
    return c


def _both(a: Verdict, b: Verdict) -> Verdict:
    return _combine([a[0], b[0]]), f"{a[1]}; {b[1]}"


CLAIMS: list[Claim] = _claims()
BY_ID: dict[str, Claim] = {c.id: c for c in CLAIMS}


def family_level(rows: list[dict], alpha: float = FAMILY_ALPHA) -> tuple[int, float]:
    """The family of the claims table: the rows decided by an interval (``by_interval``, not
    n/a), m of them, and Bonferroni's level ``1 - alpha / m`` for each (1 - alpha for m = 0)."""
    m = sum(1 for r in rows if r["by_interval"] and r["verdict"] != "n/a")
    return m, 1 - alpha / max(m, 1)


def judge(rows: list[dict], readings: list[str], seed: int = 0, n_boot: int = 10_000) -> list[dict]:
    """Every claim under every reading in ``readings`` that has trials: a row (dict with
    :data:`CLAIM_COLUMNS`, ``headline``, ``by_interval`` and ``cite``) per claim and reading.
    ``verdict`` is at 95%; ``familywise`` the verdict with every interval at the family's
    Bonferroni level (:func:`family_level`; a counted rule keeps its verdict). ``rows``: one
    protocol's test phases (:func:`orchestration.collect.collect` or
    :func:`orchestration.collect.read_results`)."""
    by_reading = grids(rows)
    out = []
    for claim in CLAIMS:
        rule = claim.make(seed, n_boot)
        for reading in readings:
            if reading not in by_reading:
                continue
            g = Grid(by_reading, reading)
            verdict, numbers = rule(g)
            if g.borrowed:
                numbers += " (" + ", ".join(learners.title(b) for b in sorted(g.borrowed)) + ": default reading)"
            out.append({"id": claim.id, "team_size": claim.team_size or "1 vs 3", "section": claim.section,
                        "claim": claim.quote, "rule": claim.rule, "reading": reading, "verdict": verdict,
                        "numbers": numbers, "headline": claim.headline, "by_interval": claim.by_interval,
                        "cite": cite(claim)})
    _, level = family_level(out)
    for r in out:
        r["familywise"] = BY_ID[r["id"]].make(seed, n_boot)(Grid(by_reading, r["reading"], level))[0] \
            if r["by_interval"] and r["verdict"] != "n/a" else r["verdict"]
    return out


def pivot(rows: list[dict], headline_only: bool = False) -> tuple[list[str], list[tuple[dict, dict]]]:
    """The claims' rows (one per claim and reading) as a table: the readings in order of
    appearance, and per claim (its first row, {reading: row})."""
    readings = list(dict.fromkeys(r["reading"] for r in rows))
    by_id: dict[str, dict[str, dict]] = {}
    for r in rows:
        if r["headline"] or not headline_only:
            by_id.setdefault(r["id"], {})[r["reading"]] = r
    return readings, [(next(iter(per.values())), per) for per in by_id.values()]


def both_verdicts(r: dict) -> str:
    """"yes (family-wise: not shown)", or the one word where both agree."""
    return r["verdict"] if r["familywise"] == r["verdict"] else f"{r['verdict']} (family-wise: {r['familywise']})"


def markdown(rows: list[dict]) -> str:
    """The claims as a markdown table: a row per claim, a verdict column per reading (the
    family-wise verdict beside it where it differs, the numbers under it)."""
    readings, table = pivot(rows)
    cols = ["claim (paper, section)", "team", "judged by", *readings]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for first, per in table:
        cells_ = [f"{first['id']}: {first['cite']}", str(first["team_size"]), first["rule"]]
        for reading in readings:
            r = per.get(reading)
            cells_.append("—" if r is None else f"**{both_verdicts(r)}**: {r['numbers']}")
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells_) + " |")
    return "\n".join(lines) + "\n"


def headline_markdown(rows: list[dict]) -> str:
    """The headline claims, one short line each: the claim and per reading its verdict at 95%
    and its family-wise verdict."""
    readings, table = pivot(rows, headline_only=True)
    lines = ["| the paper says | team | " + " | ".join(f"`{x}` | `{x}` family-wise" for x in readings) + " |",
             "|---|---|" + "---|---|" * len(readings)]
    for first, per in table:
        lines.append(f"| {first['cite']} | {first['team_size']} | "
                     + " | ".join(f"{per[x]['verdict']} | {per[x]['familywise']}" if x in per else "— | —"
                                  for x in readings) + " |")
    return "\n".join(lines) + "\n"


VERDICTS = ("yes", "no", "not shown", "n/a")


def verdict_counts_markdown(rows: list[dict]) -> str:
    """Per reading, how many claim rows say each verdict, at 95% and family-wise, and the size
    and level of the family."""
    m, level = family_level(rows)
    lines = [f"The family: {m} rows decided by an interval, each at level 1 − 0.05/{m} = {level:.5f} (Bonferroni).",
             "", "| reading | verdicts | rows | " + " | ".join(VERDICTS) + " |", "|---|---|---|" + "---|" * len(VERDICTS)]
    for reading in dict.fromkeys(r["reading"] for r in rows):
        mine = [r for r in rows if r["reading"] == reading]
        for key, label in (("verdict", "at 95%"), ("familywise", "family-wise")):
            n = Counter(r[key] for r in mine)
            lines.append(f"| `{reading}` | {label} | {len(mine)} | " + " | ".join(str(n[v]) for v in VERDICTS) + " |")
    return "\n".join(lines) + "\n"


def write(rows: list[dict], out: Path, suffix: str = "") -> None:
    """``claims{suffix}.csv`` (a row per claim and reading), ``claims{suffix}.md`` (headline,
    then every claim), ``headline{suffix}.md`` and ``verdicts{suffix}.md`` (the counts) into
    ``out``."""
    with open(out / f"claims{suffix}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(CLAIM_COLUMNS), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    (out / f"headline{suffix}.md").write_text(headline_markdown(rows))
    (out / f"verdicts{suffix}.md").write_text(verdict_counts_markdown(rows))
    (out / f"claims{suffix}.md").write_text(
        "# The paper's claims, judged from the grid\n\n"
        "Each claim in the paper's words (each source quoted as written), the rule that judges it (declared in "
        "docs/statistics.md), and per reading the verdict with the numbers it rests on: points are mean "
        "final-phase points [95% Wilson score interval] (wins, ties, losses of the seeds' final tests); a mean "
        "over several opponents is the mean of the opponents' means with the stratified score interval (each "
        "opponent's Wilson interval, combined by MOVER); a difference of two cells carries Newcombe's interval; "
        "shares carry Wilson's. `yes` / `no`: the intervals decide; `not shown`: they cannot tell at 95%; "
        "`n/a`: cells missing. Where the family-wise verdict (every interval-decided row of the table at "
        "Bonferroni's level) differs, it is given in brackets.\n\n"
        "## Verdicts\n\n" + verdict_counts_markdown(rows) + "\n## Headline\n\n" + headline_markdown(rows)
        + "\n## Every claim\n\n" + markdown(rows))
