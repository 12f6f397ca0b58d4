"""Shared fixtures: one real local Ray per test session, a real MLflow SQLite store per test."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """On pytest-xdist's workers (``-n``, ``--dist loadgroup``): every test of a module on one
    worker, so a module's fixtures (a recorded game, a store with a grid in it) are made once,
    and every test of the shared Ray on one worker, so one Ray is started. ``tryfirst``: xdist
    reads the groups in its own hook of this name."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            group = "ray" if "ray_local" in item.fixturenames else item.nodeid.split("::")[0]
            item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="session")
def ray_local():
    """A real local Ray on 2 CPUs, shared by the whole session (~5 s to start)."""
    import ray

    if not ray.is_initialized():
        ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False,
                 object_store_memory=256 * 2**20)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="session")
def new_store(tmp_path_factory):
    """``new_store(folder, name="mlflow.db")``: the tracking URI of a new, empty MLflow SQLite
    store at ``folder/name``. MLflow creates and migrates a store's tables on its first open
    (several seconds); that is done once per test process, and each new store is a copy of the
    result: the same file a first open writes. (A store that does not exist yet, its creation
    and its concurrent first opens: tests/orchestration/test_concurrent_start.py.)"""
    import shutil
    from pathlib import Path

    template = tmp_path_factory.mktemp("empty-store") / "mlflow.db"

    def make(folder, name: str = "mlflow.db") -> str:
        if not template.exists():  # made by the first test that asks for a store
            from mlflow.tracking import MlflowClient

            MlflowClient(f"sqlite:///{template}").search_experiments()
        path = Path(folder) / name
        shutil.copyfile(template, path)
        return f"sqlite:///{path}"

    return make


@pytest.fixture
def mlflow_uri(tmp_path, new_store):
    """A tracking URI of a new, empty SQLite store in the test's temp folder (:func:`new_store`)."""
    return new_store(tmp_path)


@pytest.fixture
def app_in_process(monkeypatch, capsys):
    """``python launch.py *args`` run in this process: ``app_in_process(args, cwd)`` calls
    ``orchestration.app.main`` (what launch.py runs) with ``sys.argv`` set and ``cwd`` the
    working folder, and returns (exit status, stdout, stderr): 0 if main returned, else the
    status it exited with. For tests whose point is what the app does, not the process boundary
    (a real ``launch.py`` process costs its own imports, Ray and MLflow start)."""
    from pathlib import Path
    import sys

    from orchestration import app

    launch_py = str(Path(__file__).resolve().parents[1] / "launch.py")
    # main's own default for the process, kept out of the later tests' environment
    monkeypatch.setenv("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")

    def run(args, cwd):
        monkeypatch.chdir(cwd)
        monkeypatch.setattr(sys, "argv", [launch_py, *args])
        capsys.readouterr()
        try:
            app.main()
            code = 0
        except SystemExit as exc:
            code = exc.code
        out = capsys.readouterr()
        return code, out.out, out.err

    return run
