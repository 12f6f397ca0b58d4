# @package _global_
# Fidelity study reading (docs/fidelity.md): one simulator switch (docs/reading.md §1.13) changed.
reading: sim_dist_length
sim:
  dist_scale: length
