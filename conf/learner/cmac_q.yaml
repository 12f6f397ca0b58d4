# CMAC-Q(lambda) (paper section 4 "CMAC Q(lambda) set-up" and appendix "Q(lambda)-learning";
# docs/reading.md §2.3). Schedule (200 training games, tests every 20): conf/protocol.
name: cmac_q
gamma: 0.98            # paper: discount factor
n_c: 10                # paper: 10 cells (11 for the offset distance/speed filters)
alpha_c: 1.0           # paper: initial learning rate alpha_c
beta: 0.3              # paper: learning rate decay, alpha_n = alpha_c / n^beta (n-th update of an FCAP)
lambda:                # paper: lambda by team size
  team1: 0.8           # paper: 1-player teams
  team3: 0.5           # paper: 3-player teams
p_max_start: 0.7       # paper: Max-random P_max in the first training game ...
p_max_end: 1.0         # paper: ... rising linearly to 1.0 in the last one (tests use the current value)
q_init: 0.0            # paper: all Q-values are initially zero
filters: single        # paper: two filters per input component (learners/filters.py; readings such as joint depart)
traces: fast           # ours: fast (lazy fast online Q(lambda), Wiering & Schmidhuber 1998) | plain (reference, O(table) per step)
rescale_below: 1.0e-6  # ours: fast form: fold (gamma lambda)^t into the traces before it falls below this (rounding ~ 1e-16 / this)
alpha_table: 1048576   # ours: alpha_c / n^beta is tabulated for n below this (a speed cache; same numbers as computed)
