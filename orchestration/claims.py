"""The paper's claims (section 4 "Results", "Score differences", the Discussion and the
Conclusion), each judged from the grid's test phases by a rule declared in
``docs/statistics.md``, one verdict per reading and team size.

A claim is data (:data:`CLAIMS`): the paper's own words, where they stand, the team size it is
about, the rule in words and the function that applies it. A rule sees one reading's cells
(:class:`Grid`); a learner that reading did not run (PIPE under a CMAC filter reading, say)
is taken from the ``default`` reading, since the reading does not change it, and the numbers
say so. Verdicts: ``yes``, ``no``, ``not shown`` (the 95% intervals cannot tell), ``n/a``
(cells missing). Every interval is a closed form or a seeded bootstrap
(:mod:`orchestration.statistics`); no verdict depends on Monte-Carlo luck beyond the one
bootstrap rule (score differences), whose resamples are enough that another seed gives the
same verdicts (tested).

Vocabulary (``docs/statistics.md``): "wins on average" = mean final-phase points above 1 (the
Wilson interval's lower end above 1); "loses on average" = its upper end below 1; "about as well"
= the interval inside [0.5, 1.5]; "does not win" = the win share's upper end below 1/2;
"always" = every seed; "at least once" = some seed in some test phase; "often" = a share above
1/4; "mainly" = above 1/2; "hardly changes" = unchanged in above 80%.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from orchestration import statistics as stats
from orchestration import tables
from orchestration.collect import PAPER_PRS, Cell, cells, method
from orchestration.tables import greedy_note

CM, CQ, PIPE = "cmac_model", "cmac_q", "pipe"
NAMES = {CM: "CMAC model", CQ: "CMAC-Q", PIPE: "PIPE", "random": "random team"}
STRONG = (0.0, 0.25)  # the paper's "good" / "strong" opponents
BETTER = (0.0, 0.25, 0.5)  # "the better teams"
OFTEN, MAINLY, HARDLY = 0.25, 0.5, 0.8
EVEN_MARGIN = 0.5
CLAIM_COLUMNS = ("id", "team_size", "section", "claim", "rule", "reading", "verdict", "numbers")


class Grid:
    """One reading's cells of one protocol: ``cell(learner, pr, team_size)`` -> :class:`Cell`,
    falling back to the ``default`` reading's cell for a learner the reading did not run."""

    def __init__(self, by_reading: dict[str, dict[tuple, Cell]], reading: str):
        self.by_reading = by_reading
        self.reading = reading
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


def _pr(pr: float) -> str:
    return f"Pr {pr:g}"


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


def _greedy_note(learner: str, cell: Cell) -> str:
    note = greedy_note(learner, cell)
    return f"; {note.strip()[1:-1]}, only the final one greedy" if note else ""


# ---- rules -------------------------------------------------------------------------------------
Verdict = tuple[str, str]
Rule = Callable[[Grid], Verdict]


def _per_cell(learner: str, prs, team_size: int, test: Callable[[Cell], str]) -> Rule:
    def rule(g: Grid) -> Verdict:
        parts, numbers = [], []
        for pr in prs:
            cell = g.cell(learner, pr, team_size)
            if cell is None:
                parts.append("n/a")
                numbers.append(f"{_pr(pr)}: missing")
                continue
            parts.append(test(cell))
            numbers.append(f"{_pr(pr)} {parts[-1]}: {points_text(cell)}{_greedy_note(learner, cell)}")
        return _combine(parts), "; ".join(numbers)
    return rule


def wins_on_average(learner: str, prs, team_size: int) -> Rule:
    def test(cell):
        _, lo, hi = tables.points_interval(cell)
        return _decide(lo, hi, 1)
    return _per_cell(learner, prs, team_size, test)


def loses_on_average(learner: str, prs, team_size: int) -> Rule:
    def test(cell):
        _, lo, hi = tables.points_interval(cell)
        return "yes" if hi < 1 else ("no" if lo > 1 else "not shown")
    return _per_cell(learner, prs, team_size, test)


def about_even(learner: str, prs, team_size: int) -> Rule:
    def test(cell):
        _, lo, hi = tables.points_interval(cell)
        if 1 - EVEN_MARGIN <= lo and hi <= 1 + EVEN_MARGIN:
            return "yes"
        return "no" if lo > 1 or hi < 1 else "not shown"
    return _per_cell(learner, prs, team_size, test)


def always_wins(learner: str, prs, team_size: int) -> Rule:
    def test(cell):
        return "yes" if bool(np.all(final_points(cell) == 2)) else "no"
    return _per_cell(learner, prs, team_size, test)


def _share_test(event: Callable[[Cell], np.ndarray], threshold: float, above: bool = True):
    def test(cell):
        hits = event(cell)
        lo, hi = stats.wilson(int(hits.sum()), hits.size)
        if above:
            return _decide(lo, hi, threshold)
        return "yes" if hi < threshold else ("no" if lo > threshold else "not shown")
    return test


def share_rule(learner: str, prs, team_size: int, event: Callable[[Cell], np.ndarray], what: str,
               threshold: float, above: bool = True) -> Rule:
    """The share of seeds with ``event`` (bool (seeds,)), pooled over ``prs``: yes if its
    Wilson interval lies above ``threshold`` (below it, with ``above=False``), no if it lies
    on the other side."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, prs, team_size)
        if got is None:
            return "n/a", "cells missing"
        hits = np.concatenate([event(c) for c in got])
        verdict = _share_test(lambda _: hits, threshold, above)(None)
        per = ", ".join(f"{_pr(pr)} {int(event(c).sum())}/{c.n}" for pr, c in zip(prs, got))
        return verdict, f"{what}: {share_text(int(hits.sum()), hits.size)} ({per})"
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
            parts.append(_share_test(lambda c: final_points(c) == 2, 0.5, above=False)(cell))
            more.append(f"{_pr(pr)} {parts[-1]}: {points_text(cell)}")
        return _combine(parts), "; ".join(more)
    return rule


def _pooled(g: Grid, learner: str, prs, team_size: int, games: Optional[int] = None) -> Optional[np.ndarray]:
    got = g.cells(learner, prs, team_size)
    if got is None:
        return None
    if games is None:
        return np.concatenate([final_points(c) for c in got])
    cols = [np.flatnonzero(c.games == games) for c in got]
    if any(col.size == 0 for col in cols):
        return None
    return np.concatenate([c.points[:, col[0]] for c, col in zip(got, cols)])


def better(a: str, b: str, prs, team_size: int, games: Optional[int] = None) -> Rule:
    """``a``'s mean points above ``b``'s, pooled over ``prs`` (final phase, or the phase after
    ``games`` training games): the Newcombe interval of the difference above 0."""
    def rule(g: Grid) -> Verdict:
        pa, pb = _pooled(g, a, prs, team_size, games), _pooled(g, b, prs, team_size, games)
        if pa is None or pb is None:
            return "n/a", "cells missing"
        d, lo, hi = stats.bounded_difference_interval(pa, pb, 0, 2)
        when = "final phase" if games is None else f"after {games} training games"
        where = "Pr " + ", ".join(f"{p:g}" for p in prs)
        return (_decide(lo, hi, 0),
                f"{NAMES[a]} − {NAMES[b]}, mean points ({when}, {where}): {d:+.2f} [{lo:+.2f}, {hi:+.2f}] "
                f"({pa.mean():.2f} vs {pb.mean():.2f})")
    return rule


def better_against(learner: str, pr_a: float, pr_b: float, team_size: int) -> Rule:
    """``learner``'s final points against Opponent(pr_a) above those against Opponent(pr_b)."""
    def rule(g: Grid) -> Verdict:
        ca, cb = g.cell(learner, pr_a, team_size), g.cell(learner, pr_b, team_size)
        if ca is None or cb is None:
            return "n/a", "cells missing"
        d, lo, hi = stats.bounded_difference_interval(final_points(ca), final_points(cb), 0, 2)
        return (_decide(lo, hi, 0),
                f"{_pr(pr_a)} − {_pr(pr_b)}: {d:+.2f} [{lo:+.2f}, {hi:+.2f}] "
                f"({_pr(pr_a)}: {points_text(ca)}; {_pr(pr_b)}: {points_text(cb)})")
    return rule


def jumps_at_end(learner: str, team_size: int) -> Rule:
    """The final phase's points above the phase before, per seed (a paired difference in
    [-2, 2]), pooled over the five opponents."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, PAPER_PRS, team_size)
        if got is None or any(c.points.shape[1] < 2 for c in got):
            return "n/a", "cells missing"
        d = np.concatenate([c.points[:, -1] - c.points[:, -2] for c in got])
        mean, lo, hi = stats.bounded_mean_interval(d, -2, 2)
        before = np.mean([c.points[:, -2].mean() for c in got])
        after = np.mean([c.points[:, -1].mean() for c in got])
        return (_decide(lo, hi, 0),
                f"final − previous phase, mean points over all opponents: {mean:+.2f} [{lo:+.2f}, {hi:+.2f}] "
                f"({before:.2f} → {after:.2f}, {d.size} trials)")
    return rule


def won_at_least_once(learner: str, team_size: int) -> Rule:
    """Against every opponent some seed wins some test phase."""
    def rule(g: Grid) -> Verdict:
        got = g.cells(learner, PAPER_PRS, team_size)
        if got is None:
            return "n/a", "cells missing"
        won = [int((c.points == 2).any(axis=1).sum()) for c in got]
        return ("yes" if all(w > 0 for w in won) else "no",
                "seeds that win some test phase: " + ", ".join(f"{_pr(pr)} {w}/{c.n}"
                                                             for pr, w, c in zip(PAPER_PRS, won, got)))
    return rule


def _phase_pairs(cell: Cell, after: int = 0):
    """Per seed: (unchanged, steady, increased with a restart, increased) counts over consecutive
    test phases after ``after`` training games; ``steady`` pairs have no restart between them,
    ``unchanged`` ones are steady with equal points (``cell.restarts``: the cumulative restarts)."""
    out = []
    for i in range(cell.n):
        r = cell.restarts[i]
        same = steady = up = up_restart = 0
        for k in range(1, cell.games.size):
            if cell.games[k - 1] < after:
                continue
            restarted = r[k] != r[k - 1]
            if not restarted:
                steady += 1
                same += int(cell.points[i, k] == cell.points[i, k - 1])
            if cell.points[i, k] > cell.points[i, k - 1]:
                up += 1
                up_restart += int(restarted)
        out.append((same, steady, up_restart, up))
    return out


def _restart_shares(g: Grid, team_size: int, share: Callable[[tuple], Optional[tuple[float, int]]],
                    after: int = 0):
    """Per seed of the CMAC model (every opponent): ``share(counts)`` of its
    :func:`_phase_pairs` counts, ``(share, weight)`` or None to leave the seed out. Returns
    (shares, total weight), or None where a cell or its restart counts are missing."""
    shares, total = [], 0
    for pr in PAPER_PRS:
        cell = g.cell(CM, pr, team_size)
        if cell is None or cell.restarts is None:
            return None
        for counts in _phase_pairs(cell, after):
            got = share(counts)
            if got is not None:
                shares.append(got[0])
                total += got[1]
    return shares, total


def _seed_share_rule(team_size: int, threshold: float, share, what: str, unit: str, after: int = 0) -> Rule:
    """The mean over seeds of a per-seed share (seeds the unit: a bounded mean in [0, 1]) above
    ``threshold``."""
    def rule(g: Grid) -> Verdict:
        got = _restart_shares(g, team_size, share, after)
        if got is None:
            return "n/a", "cells or restart counts missing"
        shares, total = got
        if not shares:
            return "n/a", f"no {unit}"
        mean, lo, hi = stats.bounded_mean_interval(shares, 0, 1)
        return (_decide(lo, hi, threshold),
                f"{what}: {100 * mean:.0f}% [{100 * lo:.0f}%, {100 * hi:.0f}%] of {total} {unit}, {len(shares)} seeds")
    return rule


def policy_stability(team_size: int, threshold: float, after: int) -> Rule:
    """Between consecutive test phases with no restart between them, the CMAC model's test
    outcome (points) stays the same: each seed's share of such pairs, their mean over seeds
    above ``threshold``."""
    return _seed_share_rule(
        team_size, threshold, lambda c: (c[0] / c[1], c[1]) if c[1] else None,
        "outcome unchanged between consecutive phases without a restart" + (f" (after {after} games)" if after else ""),
        "pairs", after)


def improvements_from_restarts(team_size: int) -> Rule:
    """Of the CMAC model's increases in points between consecutive test phases, the share with a
    restart between them above 1/2 (per seed, then the mean over seeds that improved)."""
    return _seed_share_rule(team_size, MAINLY, lambda c: (c[2] / c[3], c[3]) if c[3] else None,
                            "improvements with a restart between the phases", "improvements")


def single_agent_better(learners) -> Rule:
    """Every learner's mean final points over the five opponents higher with 1 player than with 3."""
    def rule(g: Grid) -> Verdict:
        parts, numbers = [], []
        for ln in learners:
            p1, p3 = _pooled(g, ln, PAPER_PRS, 1), _pooled(g, ln, PAPER_PRS, 3)
            if p1 is None or p3 is None:
                parts.append("n/a")
                continue
            d, lo, hi = stats.bounded_difference_interval(p1, p3, 0, 2)
            parts.append(_decide(lo, hi, 0))
            numbers.append(f"{NAMES[ln]} {d:+.2f} [{lo:+.2f}, {hi:+.2f}]")
        return _combine(parts), "1 − 3 players, mean final points over all opponents: " + "; ".join(numbers)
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
    independent bootstraps of the whole choice."""
    def rule(g: Grid) -> Verdict:
        ca = g.cell(a, pr, team_size)
        if ca is None:
            return "n/a", "cells missing"
        parts, numbers = [], []
        ha = stats.held_out_best(ca.goals_for, ca.goals_against, seed=(seed, "held_out", a, pr, team_size))
        ba = stats.held_out_bootstrap(ca.goals_for, ca.goals_against, (seed, "held_out_boot", a, pr, team_size),
                                      n_boot)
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
            lo, hi = (float(x) for x in np.quantile(ba[:m] - bb[:m], [0.025, 0.975]))
            lo, hi = min(lo, d), max(hi, d)
            parts.append(_decide(lo, hi, 0))
            numbers.append(f"− {NAMES[b]} ({hb['diff']:+.1f}): {d:+.1f} "
                           + ("(all seeds alike)" if hi - lo < 0.05 else f"[{lo:+.1f}, {hi:+.1f}]"))
        return _combine(parts), f"held-out best goal difference, {NAMES[a]} {ha['diff']:+.1f}; " + "; ".join(numbers)
    return rule


def _never_scores(c: Cell) -> np.ndarray:
    return (c.goals_for == 0).all(axis=1)


def _scores(c: Cell) -> np.ndarray:
    return (c.goals_for > 0).any(axis=1)


def _won_some_phase(c: Cell) -> np.ndarray:
    return (c.points == 2).any(axis=1)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper: ``id``, where it stands, the paper's words, the team size it is
    about (0: both compared), the rule in words, and ``make(seed, n_boot) -> Rule``."""

    id: str
    section: str
    quote: str
    team_size: int
    rule: str
    make: Callable[[int, int], Rule]
    headline: bool = False


def _claims() -> list[Claim]:
    c: list[Claim] = []

    def add(id_, section, quote, ts, rule, make, headline=False):
        c.append(Claim(id_, section, quote, ts, rule, make, headline))

    for ts in (1, 3):
        for other, tag in ((CQ, "q"), (PIPE, "p")):
            add(f"H{ts}{tag}", "Abstract; 5 Conclusion",
                f"CMAC models ... outperform both Q(λ)-learning with CMACs and ... PIPE: vs {NAMES[other]}", ts,
                f"CMAC model − {NAMES[other]}, mean final points over all five opponents: Newcombe interval above 0",
                lambda s, n, ts=ts, other=other: better(CM, other, PAPER_PRS, ts), headline=True)
        add(f"H{ts}b", "5 Conclusion", "Especially against better opponents CMAC models proved superior", ts,
            "CMAC model − CMAC-Q and − PIPE, mean final points over Opponent(0, 0.25, 0.5): both intervals above 0",
            lambda s, n, ts=ts: lambda g: _both(better(CM, CQ, BETTER, ts)(g), better(CM, PIPE, BETTER, ts)(g)))
    add("R1a", "4 Results: 1-player", "on average our CMAC model wins against almost all training programs", 1,
        "wins on average (points interval above 1) against at least 4 of the 5 opponents",
        lambda s, n: wins_against_most(CM, 1, 4))
    add("R1b", "4 Results: 1-player", "Only against the best 1-player team (Pr = 0) it wins as often as it loses", 1,
        f"vs Pr 0: mean final points' interval inside [1 − {EVEN_MARGIN}, 1 + {EVEN_MARGIN}]",
        lambda s, n: about_even(CM, [0.0], 1))
    add("R1c", "4 Results: 1-player", "and often plays ties (it finds a blocking strategy leading to a 0-0 result)", 1,
        "vs Pr 0: share of seeds whose final test is a tie above 1/4",
        lambda s, n: share_rule(CM, [0.0], 1, lambda c: final_points(c) == 1, "final ties", OFTEN))
    add("R1d", "4 Results: 1-player", "Against the worst two teams, CMAC model always finds winning strategies", 1,
        "every seed wins its final test vs Pr 1 and 0.75", lambda s, n: always_wins(CM, [1.0, 0.75], 1), headline=True)
    add("R1e", "4 Results: 1-player", "CMAC-Q(λ) finds programs that on average win against the random team", 1,
        "CMAC-Q wins on average vs Pr 1", lambda s, n: wins_on_average(CQ, [1.0], 1))
    add("R1f", "4 Results: 1-player", "It learns to play about as well as the 75% random and 50% random teams", 1,
        f"CMAC-Q vs Pr 0.75 and 0.5: mean final points' interval inside [1 − {EVEN_MARGIN}, 1 + {EVEN_MARGIN}]",
        lambda s, n: about_even(CQ, [0.75, 0.5], 1))
    add("R1g", "4 Results: 1-player", "CMAC-Q(λ) is no match against the best opponent", 1,
        "CMAC-Q loses on average vs Pr 0 (points interval below 1)", lambda s, n: loses_on_average(CQ, [0.0], 1))
    add("R1h", "4 Results: 1-player", "it seems that performance jumps up at the end of the trial", 1,
        "CMAC-Q: final minus previous phase's points per seed, mean over all opponents above 0 "
        "(its final test is its only greedy one)", lambda s, n: jumps_at_end(CQ, 1))
    add("R1i", "4 Results: 1-player", "PIPE is able to find programs beating the random team", 1,
        "PIPE wins on average vs Pr 1", lambda s, n: wins_on_average(PIPE, [1.0], 1))
    add("R1j", "4 Results: 1-player", "and quite often discovers programs that win against 75% random teams", 1,
        "PIPE vs Pr 0.75: share of seeds that win some test phase above 1/4",
        lambda s, n: share_rule(PIPE, [0.75], 1, _won_some_phase, "seeds winning a phase", OFTEN))
    add("R1k", "4 Results: 1-player", "It encounters great difficulties in learning good strategies against the "
        "better teams", 1, "PIPE loses on average vs Pr 0.5, 0.25 and 0",
        lambda s, n: loses_on_average(PIPE, BETTER, 1))
    add("R3a", "4 Results: 3-players", "Again, CMAC model always learns winning strategies against the worst 2 "
        "opponents", 3, "every seed wins its final test vs Pr 1 and 0.75",
        lambda s, n: always_wins(CM, [1.0, 0.75], 3), headline=True)
    add("R3b", "4 Results: 3-players", "It loses on average against the best 3-player team (with Pr = 0.25)", 3,
        "the CMAC model loses on average vs Pr 0.25", lambda s, n: loses_on_average(CM, [0.25], 3))
    add("R3c", "4 Results: 3-players", "this strategy mixture works better than always using the deterministic "
        "program (Pr = 0)", 3, "the CMAC model's final points vs Pr 0 above those vs Pr 0.25 (Newcombe)",
        lambda s, n: better_against(CM, 0.0, 0.25, 3))
    add("R3d", "4 Results: 3-players", "against which CMAC model plays ties or even wins", 3,
        "vs Pr 0: share of seeds losing their final test below 1/2",
        lambda s, n: share_rule(CM, [0.0], 3, lambda c: final_points(c) == 0, "final losses", 0.5, above=False))
    add("R3e", "4 Results: 3-players", "CMAC-Q is clearly worse than CMAC model", 3,
        "CMAC model − CMAC-Q, mean final points over all opponents above 0 (Newcombe)",
        lambda s, n: better(CM, CQ, PAPER_PRS, 3))
    add("R3f", "4 Results: 3-players", "it learns to win only against the worst opponent", 3,
        "CMAC-Q wins on average vs Pr 1, and its win share is below 1/2 against every other opponent",
        lambda s, n: only_wins_against(CQ, [1.0], 3))
    add("R3g", "4 Results: 3-players", "PIPE performs well only against random and 75% random opponents", 3,
        "PIPE wins on average vs Pr 1 and 0.75, and its win share is below 1/2 against the others",
        lambda s, n: only_wins_against(PIPE, [1.0, 0.75], 3))
    for ts in (1, 3):
        add(f"S{ts}a", "4 Score differences", "PIPE performs better against the weakest opponent than CMAC-models "
            "or CMAC-Q", ts, "vs Pr 1: PIPE's held-out best-phase goal difference above the CMAC model's and "
            "CMAC-Q's (bootstrap of the whole choice)",
            lambda s, n, ts=ts: best_score_above(PIPE, [CM, CQ], 1.0, ts, s, n), headline=ts == 1)
        add(f"S{ts}b", "4 Score differences", "PIPE often cannot score against strong opponents", ts,
            "vs Pr 0 and 0.25: share of PIPE's seeds that score in no test phase above 1/4",
            lambda s, n, ts=ts: share_rule(PIPE, STRONG, ts, _never_scores, "seeds never scoring", OFTEN))
        add(f"S{ts}c", "4 Score differences", "CMAC-models, however, do score against the good opponents", ts,
            "vs Pr 0 and 0.25: share of the CMAC model's seeds that score in some test phase above 1/2",
            lambda s, n, ts=ts: share_rule(CM, STRONG, ts, _scores, "seeds scoring", MAINLY))
        add(f"S{ts}d", "4 Score differences", "and are able to find (at least once) winning policies against all "
            "opponents", ts, "against every opponent some seed of the CMAC model wins some test phase",
            lambda s, n, ts=ts: won_at_least_once(CM, ts))
        add(f"D{ts}a", "4 Discussion", "given sufficient experiences (5-20 learning games), the policy will hardly "
            "change anymore", ts, "the CMAC model's test outcome unchanged between consecutive phases without a "
            "restart, after 20 games: above 80% (seeds the unit)",
            lambda s, n, ts=ts: policy_stability(ts, HARDLY, 20))
        add(f"D{ts}b", "4 Discussion", "tested strategies often remain either winners or losers", ts,
            "the same share over all phases above 1/4", lambda s, n, ts=ts: policy_stability(ts, OFTEN, 0))
        add(f"D{ts}c", "4 Discussion", "the step-wise improvements shown in the learning curves are mainly due to "
            "multiple restarts", ts, "of the CMAC model's improvements between consecutive phases, the share with a "
            "restart between them above 1/2 (seeds the unit)", lambda s, n, ts=ts: improvements_from_restarts(ts))
        add(f"Q{ts}", "1 Introduction", "CMAC models can quickly learn to play a good soccer game", ts,
            "after 20 training games (CMAC-Q's first test), the CMAC model's mean points over all opponents above "
            "CMAC-Q's (Newcombe)", lambda s, n, ts=ts: better(CM, CQ, PAPER_PRS, ts, games=20))
    add("D0", "4 Discussion", "All methods perform better in the single agent case", 0,
        "every learner's mean final points over all opponents higher with 1 player than with 3 (Newcombe)",
        lambda s, n: single_agent_better([CM, CQ, PIPE]), headline=True)
    return c


def _both(a: Verdict, b: Verdict) -> Verdict:
    return _combine([a[0], b[0]]), f"{a[1]}; {b[1]}"


CLAIMS: list[Claim] = _claims()


def judge(rows: list[dict], readings: list[str], seed: int = 0, n_boot: int = 10_000) -> list[dict]:
    """Every claim under every reading in ``readings`` that has trials: a row (dict with
    :data:`CLAIM_COLUMNS` and ``headline``) per claim and reading. ``rows``: one protocol's
    test phases (:func:`orchestration.collect.collect` or :func:`orchestration.collect.read_results`)."""
    by_reading = grids(rows)
    out = []
    for claim in CLAIMS:
        for reading in readings:
            if reading not in by_reading:
                continue
            g = Grid(by_reading, reading)
            verdict, numbers = claim.make(seed, n_boot)(g)
            if g.borrowed:
                numbers += " (" + ", ".join(NAMES.get(b, b) for b in sorted(g.borrowed)) + ": default reading)"
            out.append({"id": claim.id, "team_size": claim.team_size or "1 vs 3", "section": claim.section,
                        "claim": claim.quote, "rule": claim.rule, "reading": reading, "verdict": verdict,
                        "numbers": numbers, "headline": claim.headline})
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


def markdown(rows: list[dict]) -> str:
    """The claims as a markdown table: a row per claim, a verdict column per reading (the
    numbers under the verdict)."""
    readings, table = pivot(rows)
    cols = ["claim (paper, section)", "team", "judged by", *readings]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for first, per in table:
        cells_ = [f"“{first['claim']}” ({first['section']}; {first['id']})", str(first["team_size"]), first["rule"]]
        for reading in readings:
            r = per.get(reading)
            cells_.append("—" if r is None else f"**{r['verdict']}**: {r['numbers']}")
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells_) + " |")
    return "\n".join(lines) + "\n"


def headline_markdown(rows: list[dict]) -> str:
    """The headline claims, one short line each: the claim and each reading's verdict."""
    readings, table = pivot(rows, headline_only=True)
    lines = ["| the paper says | team | " + " | ".join(f"`{x}`" for x in readings) + " |",
             "|---|---|" + "---|" * len(readings)]
    for first, per in table:
        lines.append(f"| “{first['claim']}” ({first['section']}) | {first['team_size']} | "
                     + " | ".join(per[x]["verdict"] if x in per else "—" for x in readings) + " |")
    return "\n".join(lines) + "\n"


def write(rows: list[dict], out: Path, suffix: str = "") -> None:
    """``claims{suffix}.csv`` (a row per claim and reading), ``claims{suffix}.md`` (headline,
    then every claim) and ``headline{suffix}.md`` into ``out``."""
    with open(out / f"claims{suffix}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(CLAIM_COLUMNS), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    (out / f"headline{suffix}.md").write_text(headline_markdown(rows))
    (out / f"claims{suffix}.md").write_text(
        "# The paper's claims, judged from the grid\n\n"
        "Each claim in the paper's words, the rule that judges it (declared in docs/statistics.md), and per "
        "reading the verdict with the numbers it rests on: points are mean final-phase points "
        "[95% Wilson score interval] (wins, ties, losses of the seeds' final tests); differences of points "
        "carry Newcombe's interval; shares carry Wilson's. `yes` / `no`: the intervals decide; "
        "`not shown`: they cannot tell at 95%; `n/a`: cells missing.\n\n"
        "## Headline\n\n" + headline_markdown(rows) + "\n## Every claim\n\n" + markdown(rows))

