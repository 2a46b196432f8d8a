# Table jump pi_j on the Yoll robot (paper: Table 1 rows 22 and 24 chain pi_aw, pi_lj and pi_j on the Yoll version;
# "Training Policies with the Yoll Joint": the Yoll joint is added to the observations and actions, the rest of the
# problem follows the waypoint formulation). Everything else is tasks/jump.yaml's, inherited through `base`.
base: jump
name: jump_yoll
description: Reach a 2-D goal outside a ring of tables (emergent table jumps) on the Yoll robot, q_y actuated.

sim:
  robot_version: yoll           # the unlocked Yoll joint q_y (A0/A1 differential); gains and scale: the neck's

env:
  actions:
    joints:
      params: {joints: [q_s, q_w, q_h, q_n, q_y]}   # Table S1(D) + a_y (appended)
  observations:
    actor:
      terms:                    # appended after the height map; noise as the neck's
        yoll_pos:         {func: joint_pos, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        yoll_vel:         {func: joint_vel, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
    critic:
      terms:
        yoll_pos:         {func: joint_pos, params: {joint: q_y}}
        yoll_vel:         {func: joint_vel, params: {joint: q_y}}
  rewards:
    head_neck_vel:    {params: {joints: [q_h, q_n, q_y]}}  # |q_h_dot| + |q_n_dot| + |q_y_dot|, Table S3's weight

agent:
  experiment_name: jump_yoll
