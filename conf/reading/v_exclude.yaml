# @package _global_
# Fidelity study reading (docs/fidelity.md): V_k(c) is the max over tried actions only (untried pairs do not hold V at 0).
reading: v_exclude
learner:
  v_untried: exclude
