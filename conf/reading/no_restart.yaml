# @package _global_
# Fidelity study reading (docs/fidelity.md): no restarts at all (isolates the restart rule's effect).
reading: no_restart
learner:
  restart:
    enabled: false
