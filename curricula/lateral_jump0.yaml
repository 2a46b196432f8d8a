# Curriculum of the lateral-jump pre-training pi_lj0 (tasks/lateral_jump0.yaml): Table S10, column "Waypoint
# Following", as curricula/rings.yaml without the terrain levels (no ring world) and without the Table S3 reward
# switches (pi_lj0 has the task rewards only).
steer_pos_limit:                # joint position limits after 5000 iter.
  func: termination_after
  params: {term: steer_pos_limit, after_iteration: 5000}
neck_pos_limit:
  func: termination_after
  params: {term: neck_pos_limit, after_iteration: 5000}
head_pos_limit:
  func: termination_after
  params: {term: head_pos_limit, after_iteration: 5000}
ang_vel_limit:                  # orientation rate limit after 5000 iter.
  func: termination_after
  params: {term: ang_vel_limit, after_iteration: 5000}
wheel_impact:                   # high contact velocity limit after 6000 iter.
  func: termination_after
  params: {term: wheel_impact, after_iteration: 6000}
