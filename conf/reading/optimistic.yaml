# @package _global_
# Fidelity study reading (docs/fidelity.md): optimistic initial values. Every (cell, action) starts at
# Q = 1, the largest return a goal can give (the paper: Q = 0), and keeps it until it is tried,
# so greedy play tries every action of a cell before it settles (optimism under uncertainty).
reading: optimistic
learner:
  q_init: 1.0
