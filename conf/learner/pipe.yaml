# PIPE, Probabilistic Incremental Program Evolution (paper sections 3 and 4 "PIPE set-up";
# Salustowicz & Schmidhuber, Evolutionary Computation 5(2), 1997; docs/reading.md §2.4).
# The paper defers PIPE's parameters to its reference [22]; every value below is the
# project's default. Module docstring of learners/pipe.py: what each one does.
name: pipe
population: 10         # default: programs per generation, one training game each
                       #   (1000 games = 100 generations)
p_t: 0.8               # default: initial total probability of the terminals in a PPT node
epsilon: 1.0           # default: fitness constant eps in P_TARGET
lr: 0.2                # default: learning rate
c_lr: 0.1              # PIPE paper: each increment raises P by c_lr * lr * (1 - P)
p_el: 0.0              # default: probability of elitist learning before a generation (< 1)
p_m: 0.1               # default: mutation probability P_M (per entry: P_M / (|S| sqrt|PROG_b|))
mr: 0.2                # default: mutation rate (P += mr * (1 - P))
t_r: 0.3               # default: a node reuses its constant R_{d,w} when P(R) > T_R
t_p: 0.999999          # default: pruning threshold T_P
fitness_offset: null   # ours: null = fitness measured from the elitist's (FIT - FIT(el) >= 0) in
                       #   P_TARGET's ratio; a number c = use max(FIT + c, 0) (FIT = against - for)
random_constant:       # ours: R_{d,w} and fresh constants are uniform in [low, high) (PIPE paper)
  low: 0.0
  high: 1.0
eval:                  # ours: the protected operators (learners/_pipe.py)
  exp_clip: 20.0       #   exp(a) = exp(min(a, exp_clip))
  div_eps: 1.0e-6      #   a % b = 1 if |b| < div_eps
  log_eps: 1.0e-6      #   rlog(a) = 0 if |a| < log_eps, else log|a|
  value_bound: 1.0e12  #   every +, -, *, %, exp result is clamped to [-value_bound, value_bound]
guard:                 # ours: bounds on a sampled tree (almost never binding with p_t = 0.8)
  max_depth: 17        #   a node at this depth (root = 0) draws only terminals (Koza's limit)
  max_nodes: 256       #   no function is drawn whose arity would make a tree exceed this
