"""The paper's claims (section 4 "Results", "Score differences", the Discussion and the
Conclusion), each judged from the grid's test phases by a rule declared in
``docs/statistics.md``, one verdict per reading and team size, and beside it the family-wise
verdict.

The claims are data: ``orchestration/claims.yaml`` holds, per claim, the paper's own words with
where they stand (one source, or several quoted apart), the team size it is about, the rule in
words and the rule function (:data:`orchestration.claim_rules.RULES`) with its arguments that
applies it; :data:`CLAIMS` is that file read. :func:`judge` applies every claim to the grid's
rows; :mod:`orchestration.verdicts` writes the tables.

Family-wise: :func:`judge` counts the rows decided by an interval (m) and judges each again at
level 1 - 0.05/m (Bonferroni); a rule reads its level from :attr:`~orchestration.claim_rules.Grid.level`.
"""

from __future__ import annotations

import importlib.resources
import inspect
from dataclasses import dataclass
from typing import Any, Mapping

import yaml

import learners  # the registry only (no learner module, no numba): names in prose
from orchestration.claim_rules import EVENTS, RULES, Grid, Rule, all_of, grids

FAMILY_ALPHA = 0.05
CLAIM_COLUMNS = ("id", "team_size", "section", "claim", "rule", "reading", "verdict", "familywise", "numbers")


@dataclass(frozen=True)
class Claim:
    """One claim of the paper (an entry of ``claims.yaml``): ``id``; ``sources``, the paper's
    words as written with where they stand, ``((section, words), ...)`` (several where the
    paper says it in several places); ``part``, which comparison of the words this row judges
    ("vs PIPE"); the team size it is about (0: both compared); the rule in words; ``tests``,
    the rule functions' names and arguments (every one must hold); ``headline``;
    ``by_interval``: False for a rule decided by counting (no interval, so outside the
    family-wise correction)."""

    id: str
    sources: tuple[tuple[str, str], ...]
    team_size: int
    rule: str
    tests: tuple[Mapping[str, Any], ...]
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

    def make(self, seed: int, n_boot: int) -> Rule:
        """The rule that judges the claim: each test's rule function called with its arguments,
        the claim's team size, and the bootstrap's ``seed`` and ``n_boot`` where it takes them."""
        parts = []
        for test in self.tests:
            args = dict(test)
            fn = RULES[args.pop("rule")]
            takes = inspect.signature(fn).parameters
            if "event" in args:
                args["event"] = EVENTS[args["event"]]
            extra = {"team_size": self.team_size, "seed": seed, "n_boot": n_boot}
            args.update({k: v for k, v in extra.items() if k in takes})
            parts.append(fn(**args))
        return parts[0] if len(parts) == 1 else all_of(*parts)


def cite(claim: Claim) -> str:
    """“words” (section), each source apart, then the part judged: the claim as the tables print it."""
    return "; ".join(f"“{w}” ({s})" for s, w in claim.sources) + (f", {claim.part}" if claim.part else "")


def load_claims(text: str | None = None) -> list[Claim]:
    """The claims table (``orchestration/claims.yaml``, or its ``text``) as :class:`Claim`
    records; ValueError naming the claim for a rule, event or argument the rules do not have."""
    if text is None:
        text = importlib.resources.files("orchestration").joinpath("claims.yaml").read_text(encoding="utf-8")
    out = []
    for entry in yaml.safe_load(text):
        tests = entry["test"] if isinstance(entry["test"], list) else [entry["test"]]
        for test in tests:
            fn = RULES.get(test.get("rule"))
            if fn is None:
                raise ValueError(f"claims.yaml: {entry['id']}: rule {test.get('rule')!r} is not allowed "
                                 f"(allowed: {' | '.join(RULES)})")
            unknown = set(test) - {"rule"} - set(inspect.signature(fn).parameters)
            if unknown or "event" in test and test["event"] not in EVENTS:
                raise ValueError(f"claims.yaml: {entry['id']}: {test} does not fit {fn.__name__}"
                                 f"{inspect.signature(fn)} (events: {' | '.join(EVENTS)})")
        out.append(Claim(entry["id"], tuple((s, w) for s, w in entry["sources"]), int(entry["team_size"]),
                         entry["rule"], tuple(tests), bool(entry.get("headline", False)),
                         bool(entry.get("by_interval", True)), entry.get("part", "")))
    return out


CLAIMS: list[Claim] = load_claims()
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
