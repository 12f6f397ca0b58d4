# @package _global_
# Fidelity study reading (docs/fidelity.md): Q(x, a) averages only the filters that tried (f_k, a).
reading: combine_tried
learner:
  combine: tried
