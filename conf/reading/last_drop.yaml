# @package _global_
# Fidelity study reading (docs/fidelity.md): the game's last transition is not stored.
reading: last_drop
learner:
  last_step: drop
