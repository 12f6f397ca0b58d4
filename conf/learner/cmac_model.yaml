# CMAC model (paper section 3 and section 4 "CMAC model set-up"; docs/reading.md §2.2)
name: cmac_model
gamma: 0.98            # paper
n_c: 20                # paper: 20 cells (21 for the offset distance/speed filters)
epsilon: 0.01          # paper: PS cutoff
u_max: 1000            # paper: at most 1000 updates per sweep
p_max: 1.0             # paper: greedy (Max-random with P_max = 1)
z_alpha: 1.96          # paper
non_pessimistic:       # paper: non-pessimistic value functions only for 3-player teams
  team1: false
  team3: true
restart:               # paper: multiple restarts
  enabled: true
  every: 5             # check every 5 training games
  no_goal_games: 5     # ... whether the team has not scored for 5 successive games
  rule: recent         # ... and the opponent scored in the most recent game (paper) | window: in any of them
# Readings the paper leaves open (the fidelity study sweeps them; the first value is ours):
ties: random           # argmax ties: random | first
combine: mean          # Q(x, a): mean over all filters (paper) | tried: over filters that tried (f_k, a)
v_untried: include     # V_k(c) = max over all actions, untried Q = 0 | exclude: over tried actions
goal: terminal         # a goal transition: terminal | bootstrap (from the kick-off state)
last_step: transition  # the game's last transition: transition | terminal | drop
q_init: 0.0            # paper: Q-values are initially zero (untried pairs keep it; > 0 = optimistic)
q_floor: 0.0           # ours: 0 = exact arithmetic | e.g. 1e-200: |Q| below it stored as 0 (long runs stay out of slow subnormal floats)
filters: single        # paper: two filters per input component | polar: 2-D (distance, angle) filters
