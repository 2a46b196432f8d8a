# Curriculum of the motion-imitation tasks (flip, flip_table, lateral_jump): Table S10, column "Motion Imitation"
# (termination terms switched on by iteration), and Table S7 footnote 1 (regularisation weights switched on at the
# first completed reference: FirstSuccess of the command `phase`, metric `success`: some env finished an episode
# that began at the reference's start and reached phase 1). docs/imitation_tasks.md
motor_effort:                   # motor effort limit after 1000 iter.
  func: termination_after
  params: {term: motor_effort, after_iteration: 1000}
joint_power:                    # mechanical joint power limit after 5000 iter.
  func: termination_after
  params: {term: joint_power, after_iteration: 5000}
wheel_impact:                   # high contact velocity limit after 5000 iter.
  func: termination_after
  params: {term: wheel_impact, after_iteration: 5000}

# Table S7 footnote 1 (q_w's "*" read as the same footnote): the table's weight once the reference is completed.
action_rate_w:    {func: reward_weight_after_success, params: {term: action_rate_w, weight: -1.0e-5, command: phase}}
action_rate_h:    {func: reward_weight_after_success, params: {term: action_rate_h, weight: -1.0e-4, command: phase}}
action_rate_n:    {func: reward_weight_after_success, params: {term: action_rate_n, weight: -1.0e-4, command: phase}}
joint_torques:    {func: reward_weight_after_success, params: {term: joint_torques, weight: -1.0e-5, command: phase}}
