"""The rules that judge the paper's claims (declared in ``docs/statistics.md``), as pure
functions of the grid's cells: each ``rule(...)`` returns a :data:`Rule`, a function of one
reading's cells (:class:`Grid`) to a verdict and the numbers it rests on. The claims table
(``orchestration/claims.yaml``, read by :mod:`orchestration.claims`) names a rule of
:data:`RULES` and its arguments for every claim.

A rule sees one reading's cells; a learner that reading did not run (PIPE under a CMAC filter
reading, say) is taken from the ``default`` reading, since the reading does not change it, and
the numbers say so. Verdicts: ``yes``, ``no``, ``not shown`` (the intervals cannot tell),
``n/a`` (cells missing). Every interval is a closed form or a seeded bootstrap
(:mod:`orchestration.statistics`); no verdict depends on Monte-Carlo luck beyond the one
bootstrap rule (score differences), whose resamples are enough that another seed gives the same
verdicts (tested).

Means over opponents are stratified: each opponent's Wilson interval, combined by MOVER
(:func:`orchestration.statistics.stratified_mean_interval`); the seeds of several opponents are
never pooled into one sample. A rule reads its confidence level from :attr:`Grid.level` (the
family-wise verdicts judge again at Bonferroni's level).

Vocabulary (``docs/statistics.md``): "wins on average" = mean final-phase points above 1 (the
Wilson interval's lower end above 1); "loses on average" = its upper end below 1; "about as well"
= the interval inside [0.5, 1.5]; "does not win" = the win share's upper end below 1/2;
"always" = every seed; "at least once" = some seed in some test phase; "often" = a share above
1/4; "mainly" = above 1/2; "hardly changes" = wins kept in above 80%.
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np

import learners  # the registry only (no learner module, no numba): names in prose, the paper's methods
from orchestration import statistics as stats
from orchestration import tables
from orchestration.collect import PAPER_PRS, Cell, cells, method
from orchestration.tables import greedy_note

#: the paper's methods its claims are about (registry entries with ``paper``); the rules about
#: the CMAC model's own behaviour (wins kept, restarts) name it
CM, CQ, PIPE = "cmac_model", "cmac_q", "pipe"
BETTER = (0.0, 0.25, 0.5)  # "the better teams"
WORSE = (0.75, 1.0)  # the rest: "the worst two teams"
MAINLY = 0.5
EVEN_MARGIN = 0.5
LEVEL = 0.95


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


def single_agent_better(methods=None) -> Rule:
    """Every method's mean final points over the five opponents higher with 1 player than with 3
    (the stratified score interval of the difference)."""
    methods = learners.paper_methods() if methods is None else methods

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


def all_of(*parts: Rule) -> Rule:
    """Every part must hold: the verdicts combined (:func:`_combine`), the numbers side by side."""
    def rule(g: Grid) -> Verdict:
        verdicts = [part(g) for part in parts]
        return _combine([v for v, _ in verdicts]), "; ".join(n for _, n in verdicts)
    return rule


def _final_tie(c: Cell) -> np.ndarray:
    return final_points(c) == 1


def _final_loss(c: Cell) -> np.ndarray:
    return final_points(c) == 0


#: the per-seed events a share or every-seed rule counts, by the name the claims table uses
EVENTS: dict[str, Callable[[Cell], np.ndarray]] = {
    "final_tie": _final_tie, "final_loss": _final_loss, "never_scores": _never_scores,
    "no_final_goal": _no_final_goal, "scores": _scores, "won_some_phase": _won_some_phase}

#: the rules the claims table may name
RULES: dict[str, Callable[..., Rule]] = {f.__name__: f for f in (
    wins_on_average, loses_on_average, about_even, every_seed, always_wins, share_rule, only_wins_against,
    better, better_against, jumps_at_end, won_at_least_once, wins_kept, kept_beyond_independence,
    improvements_from_restarts, single_agent_better, wins_against_most, best_score_above, continually_losing,
    restart_range, bad_policies, extreme)}
