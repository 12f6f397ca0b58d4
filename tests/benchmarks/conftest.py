"""The benchmarks' command line run once for the tests of several modules: ``python -m benchmarks
--quick --json PATH``, every benchmark's real code path on its tiny sizes. The modules that read
it share one pytest-xdist group (``pytestmark = pytest.mark.xdist_group("benchmarks-quick-run")``),
so it runs once per test session. Those tests are marked slow: the run is a measurement (about
half a minute), taken with the slow tests."""

import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@dataclass
class QuickRun:
    """The finished ``--quick`` run: exit status, stdout, stderr and the JSON it wrote."""
    returncode: int
    stdout: str
    stderr: str
    data: dict


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory) -> QuickRun:
    out = tmp_path_factory.mktemp("benchmarks") / "bench.json"
    proc = subprocess.run([sys.executable, "-m", "benchmarks", "--quick", "--json", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    data = json.loads(out.read_text()) if out.is_file() else {}
    return QuickRun(proc.returncode, proc.stdout, proc.stderr, data)
