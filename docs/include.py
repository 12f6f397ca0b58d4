"""Keep the generated tables of the README and the docs pages equal to the files the report
writes: every block between ``<!-- include: PATH -->`` and ``<!-- end include -->`` holds the
markdown table of PATH (relative to the repository root; the table is the file's lines that
start with ``|``).

    python docs/include.py README.md docs/results.md          # rewrite the blocks
    python docs/include.py --check README.md docs/results.md  # exit 1 naming a stale block

``docs/grid.sh`` runs it after the report; tests/test_docs.py checks it.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- include: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- end include -->)", re.S)


def table(path: str) -> str:
    """The markdown table of the file ``path``: its lines that start with ``|``."""
    lines = (REPO / path).read_text().splitlines()
    return "".join(line + "\n" for line in lines if line.startswith("|"))


def render(text: str) -> str:
    """``text`` with every include block's body replaced by its file's table."""
    return BLOCK.sub(lambda m: m.group(1) + table(m.group("path")) + m.group(4), text)


def stale(page: Path) -> list[str]:
    """The include paths of ``page`` whose block differs from the file's table."""
    text = page.read_text()
    return [m.group("path") for m in BLOCK.finditer(text) if m.group("body") != table(m.group("path"))]


def main(argv: list[str]) -> int:
    check = "--check" in argv
    pages = [REPO / a for a in argv if a != "--check"]
    bad = []
    for page in pages:
        if check:
            bad += [f"{page.relative_to(REPO)}: the block of {p} is stale" for p in stale(page)]
        else:
            page.write_text(render(page.read_text()))
    for line in bad:
        print(line, file=sys.stderr)
    if bad:
        print("rerun: python docs/include.py " + " ".join(a for a in argv if a != "--check"), file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
