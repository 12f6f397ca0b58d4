# @package _global_
# Fidelity study reading (docs/fidelity.md): 10 (11) cells per filter, as CMAC-Q uses (the paper reports similar performance).
reading: nc10
learner:
  n_c: 10
