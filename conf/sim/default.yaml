# The simulator (docs/reading.md §1). Paper values are marked "paper"; everything else is our
# declared default (docs/deviations.md). Every key is sweepable: -m sim.catch=end_of_step,swept
field:
  length: 4.0          # default: x in [0, length]
  width: 2.0           # default: y in [0, width]
goal_width: 0.5        # default: mouth y in [width/2 - 0.25, width/2 + 0.25]
player_radius: 0.05    # default, calibrated (docs/reading.md §1.12)
ball_radius: 0.05      # default, calibrated (docs/reading.md §1.12)
t_end: 5000            # paper: a game is t = 0 .. 5000
move_step: 0.025       # paper: go_forward moves 0.025
shot_speed: 0.12       # paper: initial ball speed of a shot
friction: 0.005        # paper: speed lost per step (a free ball travels at most 1.5)
shot_noise_deg: 5.0    # paper: shot direction += U[-5, 5] degrees
facing_tol_deg: 1.0    # default: the good program "faces" a target within 1 degree
catch: end_of_step     # end_of_step | swept (docs/reading.md §1.5)
owned_ball: front      # front | centre
steal_on_touch: false  # an opponent touching an owned ball takes it
mates_block: true      # team-mates collide with each other
learner_side: west     # west | east: the side the learning team plays
dist_scale: diagonal   # diagonal | length: what distances are divided by (speed: by shot_speed)
ball_start_direction_deg: 0.0   # default: direction a ball at rest has before anyone touched it
start:                 # default kick-off positions of the west team (east mirrored x -> length - x)
  ball: [2.0, 1.0]
  team1: [[0.5, 1.0]]
  team3: [[0.5, 1.0], [1.4, 0.6], [1.4, 1.4]]
