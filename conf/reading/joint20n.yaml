# @package _global_
# A DEPARTURE from the paper (docs/fidelity.md round 3): `joint` with equal angle cells, 20 per angle (18 deg,
# the paper's n_c = 20): own ball (2) x ball angle (20) x opponent goal angle (20) x nearest
# opponent within 0.15 field units (2) = 1600 cells in one filter. 3 players: as `joint`.
reading: joint20n
learner:
  filters:
    - factors:
        - {component: has_ball}
        - {component: ball_angle, cells: 20}
        - {component: opp_goal_angle, cells: 20}
        - {component: opp1_dist, cuts_units: [0.15]}
