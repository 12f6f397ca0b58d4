# @package _global_
# A DEPARTURE from the paper (docs/fidelity.md round 3): one filter that combines input components, instead of
# the paper's 32 / 48 single-component filters ("input components are treated in a mutually
# independent way"). Own ball (2) x the ball's angle (9 sectors) x the opponent goal's angle (9
# sectors) x the nearest opponent within 0.15 field units (2) = 324 cells. Sector edges at +-2,
# +-8, +-30, +-90 degrees (the back sector split at 180). For 3 players the same four components
# of each player's own view: its own possession bit and its nearest opponent (opp1); team-mates
# do not enter. Everything else of the learner (counts, Our PS, epsilon, U_max, gamma, Q = 0,
# greedy play, restarts) is the paper's. Works with learner=cmac_model and learner=cmac_q.
reading: joint
learner:
  filters:
    - factors:
        - {component: has_ball}
        - {component: ball_angle, cuts_deg: [-90, -30, -8, -2, 2, 8, 30, 90]}
        - {component: opp_goal_angle, cuts_deg: [-90, -30, -8, -2, 2, 8, 30, 90]}
        - {component: opp1_dist, cuts_units: [0.15]}
