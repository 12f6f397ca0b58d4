# @package _global_
# Fidelity study reading (docs/fidelity.md): the game's last transition is terminal.
reading: last_terminal
learner:
  last_step: terminal
