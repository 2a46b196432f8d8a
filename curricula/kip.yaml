# Curriculum of the pose-reaching kip tasks (kip_up, kip_down): Table S10, column "Pose Reaching", and
# Table S4 footnote 1. Final thresholds and the lenient starts of the ramps: docs/kip_tasks.md.

# Joint position limits: switched on after 1000 iterations.
steer_pos_limit:
  func: termination_after
  params: {term: steer_pos_limit, after_iteration: 1000}
neck_pos_limit:
  func: termination_after
  params: {term: neck_pos_limit, after_iteration: 1000}
head_pos_limit:
  func: termination_after
  params: {term: head_pos_limit, after_iteration: 1000}

# "linear interp. A to B": on from A at the lenient start, the threshold ramped to its final value at B, in steps
# of 0.01 (a captured env step is re-captured once a step: 50-200 times, not every iteration of the ramp).
motor_velocity:                 # 4000 -> 5000: motor speed over no-load speed, 1.5x -> 1.0x
  func: termination_param_ramp
  params: {term: motor_velocity, param: ratio, start: 1.5, end: 1.0, from_iteration: 4000, to_iteration: 5000, step: 0.01}
motor_effort:                   # 5500 -> 6500: PD command over the stall torque, 4x -> 2x (jump's final 2x)
  func: termination_param_ramp
  params: {term: motor_effort, param: ratio, start: 4.0, end: 2.0, from_iteration: 5500, to_iteration: 6500, step: 0.01}
head_neck_torque:               # 6500 -> 7500: applied torque over the joint's stall torque alone, 2.0x -> 1.25x
  func: termination_param_ramp       # (the best open-loop kip: 1.16x on q_h, whose motors also take the fins' reaction)
  params: {term: head_neck_torque, param: ratio, start: 2.0, end: 1.25, from_iteration: 6500, to_iteration: 7500, step: 0.01}

# Table S4 footnote 1: -1e-12 at first, the table's weight after 2000 iterations.
action_rate_s:
  func: reward_weight_after
  params: {term: action_rate_s, weight: -1.0e-4, after_iteration: 2000}
action_rate_w:
  func: reward_weight_after
  params: {term: action_rate_w, weight: -1.0e-8, after_iteration: 2000}
action_rate_h:
  func: reward_weight_after
  params: {term: action_rate_h, weight: -1.0e-4, after_iteration: 2000}
action_rate_n:
  func: reward_weight_after
  params: {term: action_rate_n, weight: -1.0e-4, after_iteration: 2000}
joint_torques:
  func: reward_weight_after
  params: {term: joint_torques, weight: -1.0e-4, after_iteration: 2000}
joint_vel:
  func: reward_weight_after
  params: {term: joint_vel, weight: -1.0e-4, after_iteration: 2000}
