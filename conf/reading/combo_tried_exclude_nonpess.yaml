# @package _global_
# Fidelity study reading (docs/fidelity.md): combination: tried-filter Q, tried-action V and non-pessimistic values.
reading: combo_tried_exclude_nonpess
learner:
  combine: tried
  v_untried: exclude
  non_pessimistic:
    team1: true
