# @package _global_
# Fidelity study reading (docs/fidelity.md): combination: combine over tried filters and V over tried actions.
reading: combo_tried_exclude
learner:
  combine: tried
  v_untried: exclude
