"""What the app (``soccer-farm``, ``python launch.py``; :mod:`orchestration.app`) does: the
pre-check of the command line, then the stage for the composed configurations."""

from __future__ import annotations

import sys

from omegaconf import DictConfig
from rich.console import Console
from rich.table import Table

from orchestration.config import check_group_overrides, compose, validate
from orchestration.statistics import seed_mean

console = Console(stderr=True)


def fail(message: str, code: int = 2) -> None:
    """One clear line on stderr, exit status ``code``."""
    console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    sys.exit(code)


#: ``hydra.main``'s flags as its ``--help`` lists them (flag names, argparse keywords): what the
#: pre-check must recognise to find the overrides and ``-m``, and to leave Hydra's pages alone
HYDRA_FLAGS = ((("-h", "--help"), {"action": "store_true"}), (("--hydra-help",), {"action": "store_true"}),
               (("--version",), {"action": "store_true"}), (("-c", "--cfg"), {}), (("--resolve",), {"action": "store_true"}),
               (("-p", "--package"), {}), (("-r", "--run"), {"action": "store_true"}),
               (("-m", "--multirun"), {"action": "store_true"}), (("-sc", "--shell-completion"), {"action": "store_true"}),
               (("-cp", "--config-path"), {}), (("-cn", "--config-name"), {}), (("-cd", "--config-dir"), {}),
               (("--experimental-rerun",), {}), (("-i", "--info"), {"nargs": "?", "const": "all"}))


def command_line(argv: list[str]):
    """The command line as Hydra reads it (its overrides and flags: :data:`HYDRA_FLAGS`), by
    argparse; flags Hydra adds later are left to Hydra."""
    import argparse

    parser = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    parser.add_argument("overrides", nargs="*")
    for flags, kwargs in HYDRA_FLAGS:
        parser.add_argument(*flags, **kwargs)
    args, _ = parser.parse_known_args(argv)
    return args


def precheck(argv: list[str]) -> None:
    """Check the command line before Hydra starts (Hydra's own errors are several lines): every
    override read by Hydra's grammar, every config group value (each value of a sweep: ``a,b``,
    ``choice``, ``range``, ``glob``) checked, and what Hydra composes first composed (a run's
    configuration, or a sweep's base: its overrides that are not sweeps), so that a bad type or
    key is one line. The values are validated where every run ends, :func:`run_configs` (the
    farm launcher's jobs too), and with Hydra's ``--cfg`` here, before Hydra prints them. One
    line and exit 2 on the first error; Hydra's own pages (``--help``, ...) are left alone."""
    args = command_line(argv)
    if args.help or args.hydra_help or args.info or args.shell_completion or args.config_path \
            or args.config_name or args.config_dir or args.experimental_rerun:
        return  # Hydra's own pages and other configurations: nothing of ours to check
    try:
        parsed = check_group_overrides(args.overrides, multirun=args.multirun)
        overrides = args.overrides
        if args.multirun:  # the sweep's base
            overrides = [ov for ov, p in zip(overrides, parsed) if not p.is_sweep_override()]
        cfg = compose(overrides, checked=True)
        if args.cfg and not args.multirun:
            validate(cfg)
    except ValueError as exc:
        fail(str(exc))


def main_task(cfg: DictConfig) -> None:
    """Hydra's task for a run without ``-m``: one configuration."""
    run_configs([cfg])


def run_configs(cfgs: list[DictConfig]) -> list:
    """Validate every configuration, then run the stage (the sweep or the report). Returns one
    value per configuration: a sweep's mean final points (:func:`configuration_value`), None for
    the other stages."""
    try:
        specs = [validate(cfg) for cfg in cfgs]
    except ValueError as exc:
        fail(str(exc))
    stages = {c.stage for c in cfgs}
    if len(stages) > 1:
        fail("stage: one sweep runs one stage, not several")
    if stages != {"run"}:
        from orchestration.export import run_export
        from orchestration.fidelity import run_fidelity
        from orchestration.replay import run_replay
        from orchestration.report import run_report

        stage_fn = {"report": run_report, "replay": run_replay, "fidelity": run_fidelity, "export": run_export}
        try:
            for cfg in cfgs:
                stage_fn[cfg.stage](cfg)
        except ValueError as exc:
            fail(str(exc))
        return [None for _ in cfgs]
    from orchestration.farm import run_sweep

    try:
        result = run_sweep(cfgs, specs)
    except ValueError as exc:
        fail(str(exc))
    except KeyboardInterrupt:
        fail("interrupted: finished trials are kept; rerun the same command to resume", 130)
    print_summary(cfgs, result)
    print_ui_hint(cfgs[0], result)
    if result.failed:
        for line in result.failures:
            console.print(f"[red]failed:[/] {line}", highlight=False)
        fail(f"{result.failed} trial(s) failed; rerun the same command to retry them", 1)
    return [configuration_value(sums) for sums in result.summaries]


def configuration_value(summaries: list) -> float:
    """What a sweeper optimises for one configuration: its mean final-phase points over the seeds
    that finished (NaN if none did)."""
    done = [x["final_points"] for x in summaries if x is not None]
    return float(seed_mean(done)) if done else float("nan")


def _label(cfg: DictConfig, key: str) -> str:
    return str(cfg.protocol.name) if key == "protocol" else str(cfg.reading)


def print_summary(cfgs: list[DictConfig], result) -> None:
    table = Table(title=f"{result.done} trials run, {result.skipped} resumed, {result.failed} failed "
                        f"in {result.wall_s:.0f} s (MLflow experiment {cfgs[0].mlflow.experiment!r})")
    # a sweep over readings or protocols needs them to tell its rows apart
    extra = [key for key in ("reading", "protocol") if len({str(_label(c, key)) for c in cfgs}) > 1
             or (key == "reading" and str(cfgs[0].reading) != "default")]
    # each seed's own best, a quick look at what the seeds reached; the report's best phase is
    # the best of the seed means (docs/statistics.md), a different statistic, hence the name
    for col in (*extra, "learner", "opp. Pr", "team", "seeds", "final points (mean)",
                "each seed's best phase (mean)"):
        table.add_column(col, no_wrap=col in ("reading", "protocol", "learner"))  # names stay whole
    for cfg, sums in zip(cfgs, result.summaries):
        done = [x for x in sums if x is not None]
        cells = ("-", "-")
        if done:
            keys = ("final_points", "best_goals_for", "best_goals_against")
            mean = dict(zip(keys, seed_mean([[x[k] for k in keys] for x in done])))
            cells = (f"{mean['final_points']:.2f}", f"{mean['best_goals_for']:.1f}-{mean['best_goals_against']:.1f}")
        table.add_row(*(str(_label(cfg, k)) for k in extra), cfg.learner.name, f"{cfg.opponent.pr:g}", str(cfg.team.size), f"{len(done)}/{len(sums)}", *cells)
    Console().print(table)


def print_ui_hint(cfg: DictConfig, result) -> None:
    """After the summary table: how to open the sweep's runs as charts in the MLflow UI."""
    from orchestration.tracking import ui_hint

    command, url = ui_hint(cfg.mlflow.tracking_uri, result.experiment_id)
    lines = [f"MLflow UI: {command}", f"  then open {url}"] if command else [f"MLflow UI: open {url}"]
    for line in lines:
        Console().print(line, highlight=False, markup=False, soft_wrap=True)
