"""``python -m benchmarks [--json PATH] [--only PREFIX ...] [--quick] [--list]``.

Imports the benchmark modules (:data:`benchmarks.registry.MODULES`), runs the
registered benchmarks (those whose id starts with an ``--only`` prefix, if given), prints a
table and writes the same figures, with machine facts, as one flat JSON dict.
Exit status 1 if a benchmark failed; a missed target is shown but is not a failure.
"""

from __future__ import annotations

import argparse
import json
import sys
from datetime import datetime, timezone
from pathlib import Path

from benchmarks.measure import machine_facts
from benchmarks.registry import REGISTRY, Report, load


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n\n")[1])
    p.add_argument("--json", metavar="PATH", type=Path, help="write the figures as a flat JSON dict")
    p.add_argument("--only", metavar="PREFIX", action="append", default=[],
                   help="run only benchmarks whose id starts with PREFIX (repeatable, or comma-separated)")
    p.add_argument("--quick", action="store_true",
                   help="tiny sizes: checks the machinery in seconds; the figures mean nothing")
    p.add_argument("--list", action="store_true", help="list the registered benchmarks and exit")
    return p


def _unit(key: str) -> str:
    leaf = key.rsplit(".", 1)[-1]
    if leaf.endswith("steps_per_s"):
        return "steps/s"
    if leaf.endswith("_per_s"):
        return "/s"
    if leaf.startswith("ms_"):
        return "ms"
    if leaf.startswith("ns_"):
        return "ns"
    if leaf.startswith("s_per_"):
        return "s"
    if "_over_" in leaf or leaf.startswith("vs_"):
        return "×"
    if key.split(".", 1)[0].endswith("_s") or leaf.endswith("_s") or leaf.startswith(("wall_s_", "cpu_s_")):
        return "s"
    if leaf.endswith("steps_per_game"):
        return "steps"
    return ""


def _fmt(x: float) -> str:
    if x == 0:
        return "0"
    if x == int(x) and abs(x) >= 1:
        return f"{int(x):,}"
    if abs(x) >= 1000:
        return f"{x:,.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.3g}" if abs(x) >= 0.01 else f"{x:.2e}"


def print_report(report: Report, facts: dict, quick: bool) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    title = "benchmarks" + (" (--quick: machinery check, figures not meaningful)" if quick else "")
    table = Table(title=title, caption=_caption(facts), show_lines=False)
    table.add_column("figure", style="cyan", no_wrap=True)
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_column("target", justify="right")
    table.add_column("", justify="center")
    previous = None
    for key, value in report.figures.items():
        section = key.rsplit(".", 1)[0]
        if previous is not None and section != previous:
            table.add_section()
        previous = section
        target = report.targets.get(key)
        mark = "" if target is None else ("[green]ok[/]" if target.met(value) else "[red]missed[/]")
        table.add_row(key, _fmt(value), _unit(key), str(target) if target else "", mark)
    console.print(table)
    for bid, message in report.errors.items():
        console.print(f"[red]FAILED[/] {bid}: {message}")


def _caption(facts: dict) -> str:
    return (f"{facts.get('machine.cpus')} CPUs ({facts.get('machine.cpu_model', '?')}), "
            f"load {facts.get('machine.loadavg_1m', '?')}; Python {facts.get('machine.python')}, "
            f"numba {facts.get('machine.numba')}, numpy {facts.get('machine.numpy')}")


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    load()
    only = [p.strip() for arg in args.only for p in arg.split(",") if p.strip()]
    if args.list:
        for b in REGISTRY:
            print(f"{b.id:24s} {b.doc}")
        return 0
    try:
        REGISTRY.select(only)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    facts = machine_facts()  # before the run: the load average is the one the run met
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    report = REGISTRY.run(only, quick=args.quick,
                          progress=lambda bid: print(f"running {bid} ...", file=sys.stderr, flush=True))
    meta = {**facts, "run.started": started, "run.quick": args.quick, "run.only": ",".join(only)}
    print_report(report, facts, args.quick)
    if args.json is not None:
        data = report.to_json_dict(meta)
        data.update({f"run.error.{bid}": msg for bid, msg in report.errors.items()})
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(data, indent=2) + "\n")
        print(f"wrote {args.json}", file=sys.stderr)
    return 1 if report.errors else 0


if __name__ == "__main__":
    sys.exit(main())
