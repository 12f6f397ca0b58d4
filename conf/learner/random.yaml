# The random baseline (not in the paper): uniformly random actions, no learning (docs/reading.md §1.11).
name: random
