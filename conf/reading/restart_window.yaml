# @package _global_
# Fidelity study reading (docs/fidelity.md): restart if the opponent scored in any of the last 5 games (paper: the most recent).
reading: restart_window
learner:
  restart:
    rule: window
