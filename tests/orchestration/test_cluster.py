"""Fault tolerance on a real 2-node Ray cluster: a node removed while its trials run; the sweep
still completes with exactly one FINISHED child run per trial."""

import json
import subprocess
import sys
from pathlib import Path

import pytest


@pytest.mark.slow
def test_node_removed_mid_sweep(tmp_path):
    script = Path(__file__).with_name("cluster_sweep.py")
    res = subprocess.run([sys.executable, str(script), f"sqlite:///{tmp_path}/mlflow.db"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=400)
    assert res.returncode == 0, res.stderr[-3000:]
    line = next(ln for ln in res.stdout.splitlines() if ln.startswith('{"trials"'))
    out = json.loads(line)
    assert out["removed"]
    assert out["done"] == 6 and out["failed"] == 0
    assert sorted(out["finished_per_key"]) == [1] * 6
    assert "RUNNING" not in out["statuses"]
