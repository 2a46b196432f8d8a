# Curriculum of the guided-tracking tasks (hop, three_point_turn): everything counts from the first completed
# guideline (FirstSuccess of the command `guide`, metric `success`: some env finished an episode having completed it).
# Table S10, column "Guided Tracking": termination terms switched on N iterations after that success.
neck_pos_limit:                 # joint position limits: 2000 iter. after success
  func: termination_after_success
  params: {term: neck_pos_limit, after_iterations: 2000, command: guide}
head_pos_limit:
  func: termination_after_success
  params: {term: head_pos_limit, after_iterations: 2000, command: guide}
wheel_impact:                   # high contact velocity limit: 500 iter. after success
  func: termination_after_success
  params: {term: wheel_impact, after_iterations: 500, command: guide}
motor_effort:                   # motor effort limit: 3000 iter. after success
  func: termination_after_success
  params: {term: motor_effort, after_iterations: 3000, command: guide}

# Table S6 footnote 1: activated after the robot first completes the full guideline.
action_rate_w:    {func: reward_weight_after_success, params: {term: action_rate_w, weight: -1.0e-5, command: guide}}
action_rate_h:    {func: reward_weight_after_success, params: {term: action_rate_h, weight: -1.0e-5, command: guide}}
action_rate_n:    {func: reward_weight_after_success, params: {term: action_rate_n, weight: -1.0e-5, command: guide}}
joint_torques:    {func: reward_weight_after_success, params: {term: joint_torques, weight: -1.0e-5, command: guide}}
head_upper_limit: {func: reward_weight_after_success, params: {term: head_upper_limit, weight: -10.0, command: guide}}
head_lower_limit: {func: reward_weight_after_success, params: {term: head_lower_limit, weight: -10.0, command: guide}}
neck_upper_limit: {func: reward_weight_after_success, params: {term: neck_upper_limit, weight: -10.0, command: guide}}
neck_lower_limit: {func: reward_weight_after_success, params: {term: neck_lower_limit, weight: -10.0, command: guide}}
wheel_vel_limit:  {func: reward_weight_after_success, params: {term: wheel_vel_limit, weight: -1.0e-5, command: guide}}
contact_forces:   {func: reward_weight_after_success, params: {term: contact_forces, weight: -1.0e-5, command: guide}}
