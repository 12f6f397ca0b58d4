#!/usr/bin/env bash
# The fidelity study (docs/fidelity.md), every run behind its table, figure and the
# paper-protocol side by side: `bash docs/fidelity/study.sh` from the repository root.
# Resume makes a rerun cheap: trials already FINISHED in the store are skipped.
# Wall time on the 2-core machine: about an hour in all (docs/fidelity.md gives each part).
set -euo pipefail
cd "$(dirname "$0")/../.."
S="protocol=study mlflow.experiment=fidelity"

# round 1: 17 readings, the CMAC model vs Opponent(1.0) and Opponent(0), the simulator facts
# (the random, still and forward teams vs Opponent(0)) and the random baseline vs Opponent(1.0)
R1=combine_tried,combo_tried_exclude,combo_tried_exclude_nonpess,default,goal_bootstrap,last_drop,last_terminal,nc10,no_restart,nonpess,restart_window,sim_centre,sim_dist_length,sim_steal,sim_swept,ties_first,v_exclude
python launch.py -m reading=$R1 learner=cmac_model opponent.pr=0,1 $S
python launch.py -m reading=$R1 learner=random,still,forward opponent.pr=0 $S
python launch.py -m reading=$R1 learner=random opponent.pr=1 $S

# round 2: five more readings, and the default with 3 players, each with the same baselines
R2=optimistic,polar,polar_nc10,optimistic_polar,sim_goal_wide
python launch.py -m reading=$R2 learner=cmac_model opponent.pr=0,1 $S
python launch.py -m reading=$R2 learner=random,still,forward opponent.pr=0 $S
python launch.py -m reading=$R2 learner=random opponent.pr=1 $S
python launch.py -m reading=default learner=cmac_model opponent.pr=0,1 team.size=3 $S
python launch.py -m reading=default learner=random,still,forward opponent.pr=0 team.size=3 $S
python launch.py -m reading=default learner=random opponent.pr=1 team.size=3 $S

# round 2: the confirmation, seeds 10..29 of the five best readings that keep F3 and F4, with
# their random baselines
python launch.py -m reading=default,nc10,polar,combine_tried,sim_goal_wide learner=cmac_model,random opponent.pr=0,1 seed_base=10 seeds=20 $S
python launch.py stage=fidelity $S report.dir=docs/fidelity

# the paper protocol: the defaults and paper_fit side by side, with the random baseline
P="protocol=paper mlflow.experiment=paper-protocol"
python launch.py -m learner=cmac_model,random opponent.pr=0.5,1 $P
python launch.py -m reading=paper_fit learner=cmac_model opponent.pr=0.5,1 $P
python launch.py stage=report "report.reading=[default,paper_fit]" $P report.dir=docs/fidelity/paper-protocol
