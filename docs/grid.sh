#!/usr/bin/env bash
# The paper's grid at the paper's scale, into one MLflow experiment, then the results as one CSV
# (docs/paper/results.csv, the data of record) and the report rebuilt from that file alone, with
# the readings side by side: everything docs/paper/ shows (it is replaced as a whole by the
# report, so this script lives beside it). The report from the CSV is the report from MLflow
# (tests/orchestration/test_report_sources.py). Resumable: rerun after a
# stop and the farm skips the finished trials (trial keys). Each sweep prints its wall time.
#   bash docs/grid.sh [TRACKING_URI]      # default: sqlite:///$HOME/soccer-runs/paper.db
set -euo pipefail
cd "$(dirname "$0")/.."
uri=${1:-sqlite:///$HOME/soccer-runs/paper.db}
case "$uri" in sqlite:///*) mkdir -p "$(dirname "${uri#sqlite:///}")" ;; esac
store="mlflow.tracking_uri=$uri mlflow.experiment=paper"
# the paper-literal default reading: every learner and the random team, 1 and 3 players (800 trials)
SECONDS=0
python launch.py -m learner=cmac_model,cmac_q,pipe,random opponent.pr=0,0.25,0.5,0.75,1 team.size=1,3 $store
echo "grid.sh: default grid: $SECONDS s of wall" >&2
# the preferred departure (docs/fidelity.md, round 3: chosen by the rule declared there; 400 trials)
SECONDS=0
python launch.py -m learner=cmac_model,cmac_q reading=joint opponent.pr=0,0.25,0.5,0.75,1 team.size=1,3 $store
echo "grid.sh: joint grid: $SECONDS s of wall" >&2
# the random team under the departure's name (scripted teams ignore its learner.* keys), the
# baseline the report compares `joint` with for 1 player against Opponent(1.0) (20 trials)
python launch.py learner=random reading=joint opponent.pr=1 team.size=1 $store
# PIPE's preferred reading (docs/fidelity.md, round 4: chosen by the rule declared there; 200 trials)
SECONDS=0
python launch.py -m learner=pipe reading=pipe_beta10_eps100 opponent.pr=0,0.25,0.5,0.75,1 team.size=1,3 $store
echo "grid.sh: pipe_beta10_eps100 grid: $SECONDS s of wall" >&2
results=docs/paper/results.csv
python launch.py stage=export $store export.path=$results
python launch.py stage=report report.results=$results "report.reading=[default,joint,pipe_beta10_eps100]" report.dir=docs/paper
python docs/include.py README.md docs/results.md   # the tables the README and docs/results.md show
