"""The report from a results CSV equals the report from MLflow: a real smoke grid through the
farm, its report built from the store, its export written, and the report built again from the
export alone (``report.results``) — every table, claim and data file byte for byte."""

import filecmp
import subprocess
import sys
from pathlib import Path

import pytest

from orchestration.config import compose, validate
from orchestration.export import run_export
from orchestration.farm import run_sweep
from orchestration.report import run_report

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def smoke_grid(tmp_path_factory, ray_local, new_store):
    folder = tmp_path_factory.mktemp("sources")
    uri = new_store(folder)
    cfgs = []
    for learner in ("cmac_model", "cmac_q", "random"):
        for pr in (0, 1):
            cfg = compose(["protocol=smoke", f"learner={learner}", f"opponent.pr={pr}", "seeds=3",
                           f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid"])
            cfgs.append(cfg)
    result = run_sweep(cfgs, [validate(c) for c in cfgs], progress=False)
    assert result.failed == 0
    return folder, uri


def test_report_from_csv_is_the_report_from_mlflow(smoke_grid):
    folder, uri = smoke_grid
    store = [f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid", "report.bootstrap=500", "report.replay=false"]
    from_mlflow = run_report(compose(["stage=report", *store, f"report.dir={folder}/from_mlflow"]))
    run_export(compose(["stage=export", *store, f"export.path={folder}/results.csv"]))
    from_csv = run_report(compose(["stage=report", *store, f"report.results={folder}/results.csv",
                                   f"report.dir={folder}/from_csv"]))
    names = sorted(p.name for p in from_mlflow.iterdir())
    assert names == sorted(p.name for p in from_csv.iterdir())
    data = [n for n in names if n.endswith((".md", ".csv", ".json", ".svg", ".png"))]
    assert {"table1.md", "points1.csv", "claims.csv", "claims.md", "headline.md", "phases.csv",
            "summary.json", "figure3.svg", "figure3.png"} <= set(data)
    match, mismatch, errors = filecmp.cmpfiles(from_mlflow, from_csv, data, shallow=False)
    assert mismatch == [] and errors == [] and len(match) == len(data)
    # the export is the report's data: the same rows in the same columns
    assert (from_csv / "phases.csv").read_bytes() == (folder / "results.csv").read_bytes()
    page = (from_csv / "report.html").read_text()
    assert "results file <b>results.csv</b>" in page and str(folder) not in page
    assert str(folder) not in (from_mlflow / "report.html").read_text()  # the store by its file name only


def test_a_results_file_inside_the_report_folder_is_kept(smoke_grid):
    """docs/grid.sh builds docs/paper/ from docs/paper/results.csv: replacing the folder keeps it."""
    folder, uri = smoke_grid
    store = [f"mlflow.tracking_uri={uri}", "mlflow.experiment=grid", "report.bootstrap=200", "report.replay=false"]
    run_export(compose(["stage=export", *store, f"export.path={folder}/pub/results.csv"]))
    before = (folder / "pub" / "results.csv").read_bytes()
    (folder / "pub" / "stale.md").write_text("from an older report")
    out = run_report(compose(["stage=report", *store, f"report.results={folder}/pub/results.csv",
                              f"report.dir={folder}/pub"]))
    assert (out / "results.csv").read_bytes() == before and not (out / "stale.md").exists()
    assert (out / "claims.md").exists()


def test_a_bad_results_file_is_one_line_and_writes_nothing(tmp_path, app_in_process):
    """The missing file in a real launch.py process, the bad one through the same entry point here."""
    (tmp_path / "bad.csv").write_text("learner,seed\ncmac_model,0\n")
    for path, says in ((tmp_path / "none.csv", "is not a file"), (tmp_path / "bad.csv", "lacks the column(s)")):
        args = ["stage=report", f"report.results={path}", f"report.dir={tmp_path}/rep"]
        if path.name == "none.csv":
            res = subprocess.run([sys.executable, str(REPO / "launch.py"), *args], cwd=tmp_path, capture_output=True,
                                 text=True, timeout=120)
            code, err = res.returncode, res.stderr
        else:
            code, _, err = app_in_process(args, tmp_path)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and len(lines) == 1 and "report.results" in lines[0] and says in lines[0], err
        assert not (tmp_path / "rep").exists()
