# @package _global_
# Fidelity study reading (docs/fidelity.md): non-pessimistic values (Wilson lower bound, z = 1.96) for 1-player teams too (low counts).
reading: nonpess
learner:
  non_pessimistic:
    team1: true
