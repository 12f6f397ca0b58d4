# @package _global_
# Fidelity study reading (docs/fidelity.md): argmax ties go to the first action (default: uniformly random).
reading: ties_first
learner:
  ties: first
