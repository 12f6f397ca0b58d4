"""Run by test_cluster.py in its own process: a real 2-node Ray cluster
(ray.cluster_utils.Cluster), a sweep on it, and the worker node removed while trials run.
Prints one JSON line: trials, finished child runs per trial_key, removal time."""

import json
import sys
import threading
import time

import ray
from mlflow.tracking import MlflowClient
from ray.cluster_utils import Cluster

from orchestration.config import compose, validate
from orchestration.farm import run_sweep

uri = sys.argv[1]
cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "include_dashboard": False})
worker = cluster.add_node(num_cpus=2)
cluster.wait_for_nodes()
ray.init(address=cluster.address, logging_level="ERROR", log_to_driver=False)
cfg = compose(["protocol=smoke", "seeds=6", "protocol.t_end=1500", "protocol.schedules.default.train_games=6",
               f"mlflow.tracking_uri={uri}", "mlflow.experiment=cluster"])
spec = validate(cfg)
out = {}
th = threading.Thread(target=lambda: out.setdefault("result", run_sweep([cfg], [spec], progress=False)))
th.start()
client = None
removed_at = None
deadline = time.time() + 120
while time.time() < deadline and removed_at is None:
    time.sleep(0.2)
    try:
        client = client or MlflowClient(uri)
        exp = client.get_experiment_by_name("cluster")
        running = client.search_runs([exp.experiment_id], "attributes.status = 'RUNNING' and tags.kind = 'trial'") if exp else []
    except Exception:
        continue
    if len(running) >= 2:  # trials are under way (the head has one CPU: one runs on the worker)
        cluster.remove_node(worker)
        removed_at = time.time()
th.join()
exp = client.get_experiment_by_name("cluster")
children = client.search_runs([exp.experiment_id], "tags.kind = 'trial'", max_results=1000)
finished = {}
for r in children:
    if r.info.status == "FINISHED":
        finished[r.data.tags["trial_key"]] = finished.get(r.data.tags["trial_key"], 0) + 1
print(json.dumps({"trials": 6, "done": out["result"].done, "failed": out["result"].failed,
                  "finished_per_key": list(finished.values()), "children": len(children),
                  "statuses": sorted(r.info.status for r in children), "removed": removed_at is not None}))
ray.shutdown()
cluster.shutdown()
