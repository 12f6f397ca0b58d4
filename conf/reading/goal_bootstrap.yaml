# @package _global_
# Fidelity study reading (docs/fidelity.md): goal transitions bootstrap from the kick-off state (default: terminal).
reading: goal_bootstrap
learner:
  goal: bootstrap
