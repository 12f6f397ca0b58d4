#!/usr/bin/env bash
# The PIPE study (docs/fidelity.md, round 4), every run behind its tables in order:
# `bash docs/fidelity/pipe_study.sh` from the repository root (extra words, such as
# mlflow.tracking_uri=..., are added to every launch). Resume makes a rerun cheap: trials already
# FINISHED in the store are skipped.
set -euo pipefail
cd "$(dirname "$0")/../.."
STUDY="protocol=paper seeds=20 seed_base=1000 team.size=1 mlflow.experiment=pipe-study"

# the mechanism: the default and the readings it explains, generation by generation
python docs/fidelity/pipe_mechanism.py 10 default pipe_beta3 pipe_argmax pipe_replay pipe_eps100 > docs/fidelity/pipe_mechanism.txt

# stage 1: the default and the eight single departures, 1 player vs Opponent(1.0) and (0.75), seeds 1000-1019
S1=default,pipe_beta3,pipe_beta10,pipe_argmax,pipe_greed,pipe_fit3,pipe_replay,pipe_rc10,pipe_eps100
python launch.py -m learner=pipe reading=$S1 opponent.pr=1,0.75 $STUDY "$@"
