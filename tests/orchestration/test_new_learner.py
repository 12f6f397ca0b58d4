"""A new learner is its module, its schema and one registry entry: with nothing else edited,
the command line composes and checks it, its trials run and are recorded in MLflow as the farm
records them, and the report stage (its real code path, from the MLflow store) draws its lines,
puts it in the tables beside the random team, leaves it out of the claims about the paper's
methods, and the fingerprints and the registry's matrix cover it.

The learner is defined here: a team that plays the good program with a probability that grows
by ``learner.step`` with every training game (the simulator's compiled scripted loop)."""

from dataclasses import dataclass

import pytest
from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

import learners
from learners.base import LearnerConf
from learners.scripted import ScriptedTeam
from orchestration import config as config_
from orchestration.config import compose, validate
from orchestration.report import run_report
from orchestration.tracking import FINISHED, Tracker
from orchestration.trial import run_trial
from soccer.opponents import Opponent
from soccer.schema import number
from tests.orchestration import test_behaviour, test_registry


@dataclass
class EagerConf(LearnerConf):
    name: str = "eager"
    step: float = number(0.5, 0, 1, doc="the good program's probability gained per training game")


class EagerTeam(ScriptedTeam):
    """Opponent(1 - step * games trained) as a team: it 'learns' by training games alone."""

    name = "eager"
    Conf = EagerConf

    def team(self):
        return Opponent(max(0.0, 1.0 - self.cfg.step * self.games_trained))


NAME = "eager"


@pytest.fixture
def eager(monkeypatch):
    """``eager`` in the registry (and so in Hydra's ConfigStore) for one test."""
    monkeypatch.setitem(learners.LEARNERS, NAME, learners.Entry(f"{__name__}:EagerTeam", title="eager team"))
    config_.register()
    yield NAME
    ConfigStore.instance().repo["learner"].pop(f"{NAME}.yaml", None)


def trials_into_mlflow(uri: str, names: list[str], prs=(1.0, 0.0)) -> None:
    """Two seeds of each learner x opponent of a tiny protocol, run and recorded by the farm's
    MLflow writer in the order the farm calls it (parent, child, phases, finished child)."""
    tracker = Tracker(uri, "new")
    try:
        for name in names:
            for pr in prs:
                cfg = compose([f"learner={name}", f"opponent.pr={pr}", "protocol=smoke", "protocol.t_end=200",
                               "protocol.test_games=2", f"mlflow.tracking_uri={uri}", "mlflow.experiment=new"])
                spec = validate(cfg)
                seeds = range(cfg.seeds)
                parent = tracker.parent_run(cfg, {f"{name}-{pr}-{seed}" for seed in seeds})
                for seed in seeds:
                    record = run_trial(spec, seed)
                    run_id = tracker.start_child(parent, cfg, seed, f"{name}-{pr}-{seed}", "a")
                    for phase in record["phases"]:
                        tracker.log_phase(run_id, phase)
                    tracker.finish_child(run_id, parent, record, OmegaConf.to_container(cfg, resolve=True))
                tracker.flush()
                tracker.end_run(parent, FINISHED)
    finally:
        tracker.close()


def test_a_registered_learner_is_composed_checked_run_and_reported(eager, mlflow_uri, tmp_path):
    assert eager in learners.order() and eager in config_.group_options("learner")
    with pytest.raises(ValueError, match=r"^learner.step: 2(\.0)? is not allowed \(allowed: a number in \[0, 1\]\)"):
        validate(compose([f"learner={eager}", "learner.step=2"]))

    trials_into_mlflow(mlflow_uri, [eager, "random"])
    out = tmp_path / "report"
    run_report(compose(["stage=report", f"mlflow.tracking_uri={mlflow_uri}", "mlflow.experiment=new",
                        f"report.dir={out}", "report.replay=false", "report.bootstrap=200"]))
    summary = __import__("json").loads((out / "summary.json").read_text())
    # its lines, beside the random team's, in every panel it ran; a colour of its own
    lines = summary["figures"]["figure3"]["lines"]
    assert lines["1.0"] == lines["0.0"] == [eager, "random"]
    # its rows in Table 1, each compared with the random team, and its column in the points table
    rows = [r for r in summary["tables"]["table1"] if r["learner"] == eager]
    assert {r["opponent_pr"] for r in rows if r["seeds"] == 2} == {0.0, 1.0}
    assert all(r["vs_random"] for r in rows if r["seeds"])
    assert eager in summary["points"]["points1"]["columns"]
    assert eager in (out / "table1.md").read_text() and (out / "figure3.svg").is_file()
    # the paper's claims are about the paper's methods: none of them names it
    assert summary["claims"]["claims"] and not any("eager" in r["numbers"] for r in summary["claims"]["claims"])


def test_the_registry_matrix_and_the_fingerprints_cover_it(eager):
    test_registry.test_every_entry_loads_composes_and_validates(eager, 1)
    test_registry.test_every_entry_runs_a_trial_deterministically(eager)
    with pytest.raises(pytest.skip.Exception, match=rf"learner '{eager}' has no recorded fingerprints: record "):
        test_behaviour.test_fingerprints_match_the_behaviour_version(eager)
