#!/usr/bin/env bash
# The PIPE study (docs/fidelity.md, round 4), every run behind its tables in order:
# `bash docs/fidelity/pipe_study.sh` from the repository root (extra words, such as
# mlflow.tracking_uri=..., are added to every launch). Resume makes a rerun cheap: trials already
# FINISHED in the store are skipped.
set -euo pipefail
cd "$(dirname "$0")/../.."
STUDY="protocol=paper seeds=20 seed_base=1000 team.size=1 mlflow.experiment=pipe-study"

# the mechanism: the default and the readings it explains, generation by generation
python docs/fidelity/pipe_mechanism.py 10 default pipe_beta3 pipe_beta10 pipe_argmax pipe_replay pipe_eps100 pipe_beta10_eps100 > docs/fidelity/pipe_mechanism.txt

# stage 1: the default and the eight single departures, 1 player vs Opponent(1.0) and (0.75), seeds 1000-1019
S1=default,pipe_beta3,pipe_beta10,pipe_argmax,pipe_greed,pipe_fit3,pipe_replay,pipe_rc10,pipe_eps100
python launch.py -m learner=pipe reading=$S1 opponent.pr=1,0.75 $STUDY "$@"

# stage 2 (the rule, amended for stage 1's tie): both tied mapping readings with each other reading
# above the default; the sensitivity of stage 1's pipe_beta10 (beta 5, 30)
S2=pipe_beta10_replay,pipe_beta10_eps100,pipe_argmax_replay,pipe_argmax_eps100,pipe_beta5,pipe_beta30
python launch.py -m learner=pipe reading=$S2 opponent.pr=1,0.75 $STUDY "$@"

# the winner's neighbours: beta one step either side at epsilon 100, epsilon one step either side at beta 10
S3=pipe_beta5_eps100,pipe_beta30_eps100,pipe_beta10_eps10,pipe_beta10_eps1000
python launch.py -m learner=pipe reading=$S3 opponent.pr=1,0.75 $STUDY "$@"
python launch.py stage=export mlflow.experiment=pipe-study export.path=docs/fidelity/pipe_study.csv "$@"
python docs/fidelity/pipe_study.py docs/fidelity/pipe_study.csv > docs/fidelity/pipe_study.md

# the budget: the winner and the default with 5000 training games (paper protocol otherwise; seeds 0-19)
BUDGET="protocol=paper protocol.schedules.pipe.train_games=5000 team.size=1 mlflow.experiment=pipe-budget"
python launch.py -m learner=pipe reading=default,pipe_beta10_eps100 opponent.pr=1,0.75 $BUDGET "$@"
python launch.py stage=export mlflow.experiment=pipe-budget export.path=docs/fidelity/pipe_budget.csv "$@"
python docs/fidelity/pipe_study.py docs/paper/results.csv pipe_beta10_eps100 > docs/fidelity/pipe_paper.md
python docs/fidelity/pipe_study.py docs/fidelity/pipe_budget.csv pipe_beta10_eps100 > docs/fidelity/pipe_budget.md
