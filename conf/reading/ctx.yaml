# @package _global_
# A DEPARTURE from the paper (docs/fidelity.md round 3): the paper's own 32 / 48 filters (two per input
# component, learner.n_c cells), each conjoined with the player's own-ball bit (so every filter
# keeps a separate model with and without the ball). The smallest step from the paper's design.
reading: ctx
learner:
  filters:
    - design: single
      with: [{component: has_ball}]
