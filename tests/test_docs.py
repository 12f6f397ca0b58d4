"""The project speaks of itself: no tracked file cites the out-of-tree specification (the
project's own reading of the paper is docs/reading.md) or tells the project's development history
(an issue or session number, what an issue measured); commit messages hold the history."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: the tracked files that are the project's text: code, configuration, tests, docs, scripts
TEXT = re.compile(r"\.(py|ya?ml|md|sh|toml|txt|cfg|ini)$|^\.ci/|^README")
# Spelled in pieces so that this file does not match itself.
SPEC_WORD = "SP" + "EC"
FORBIDDEN = [
    (re.compile(rf"\b{SPEC_WORD}\b"), "cites the out-of-tree specification: point to docs/reading.md"),
    (re.compile(r"\b(?:[Ii]ssue|[Ss]ession)s? #?\d+"), "development history: name the concept instead"),
    (re.compile(r"\b(?:[Ii]ssue|[Ss]ession)'s\b"), "development history: state the fact instead"),
]


def tracked_text_files() -> list[str]:
    out = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    return [p for p in out.splitlines() if TEXT.search(p) and (REPO / p).is_file()]


def test_no_specification_citations_or_history_in_tracked_files():
    hits = []
    for path in tracked_text_files():
        try:
            text = (REPO / path).read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), 1):
            for pattern, why in FORBIDDEN:
                if pattern.search(line):
                    hits.append(f"{path}:{number}: {why}: {line.strip()[:100]}")
    assert not hits, "\n" + "\n".join(hits)


def test_generated_tables_in_the_readme_and_docs_are_fresh():
    """Every ``<!-- include: PATH -->`` block holds PATH's table as the report wrote it."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("include", REPO / "docs" / "include.py")
    include = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(include)
    for page in ("README.md", "docs/results.md", "docs/fidelity.md"):
        text = (REPO / page).read_text()
        assert include.BLOCK.search(text), f"{page} has no generated block"
        assert include.stale(REPO / page) == [], f"{page}: rerun python docs/include.py {page}"


def test_the_results_summary_counts_the_published_verdicts():
    """docs/results.md counts the verdicts through the generated verdicts.md blocks (never typed),
    and each block's counts are those of the claims.csv beside it."""
    import csv
    from collections import Counter

    text = (REPO / "docs" / "results.md").read_text()
    for folder in ("paper", "quick"):
        assert f"<!-- include: docs/{folder}/verdicts.md -->" in text
        with open(REPO / "docs" / folder / "claims.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        table = (REPO / "docs" / folder / "verdicts.md").read_text()
        for reading in dict.fromkeys(r["reading"] for r in rows):
            mine = [r for r in rows if r["reading"] == reading]
            for key, label in (("verdict", "at 95%"), ("familywise", "family-wise")):
                n = Counter(r[key] for r in mine)
                assert (f"| `{reading}` | {label} | {len(mine)} | {n['yes']} | {n['no']} | {n['not shown']} | "
                        f"{n['n/a']} |") in table


ZERO_WIDTH = re.compile(r"\[([+-]?\d+(?:\.\d+)?), \1\]")


def test_no_interval_of_zero_width_is_printed():
    hits = []
    for path in tracked_text_files():
        if not path.endswith(".md") or path == "docs/statistics.md":
            continue
        for number, line in enumerate((REPO / path).read_text().splitlines(), 1):
            if ZERO_WIDTH.search(line):
                hits.append(f"{path}:{number}: {ZERO_WIDTH.search(line).group(0)}")
    assert not hits, "\n" + "\n".join(hits)
