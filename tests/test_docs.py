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
