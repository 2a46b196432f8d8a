# Lateral table jump pi_lj: motion imitation on the Yoll robot (paper: Table 1 row 15; S9 "Training Policies with
# the Yoll Joint"; Tables S1, S2, S7-S12, column "Motion Imitation"): the flip task's formulation with the full
# imitation reward set, the Yoll joint added to the observations and actions. The paper's reference is a rollout of
# pi_lj0 (tasks/lateral_jump0.yaml): `umv motion record checkpoint=<pi_lj0 run> out=<file.npz>`, then
# env.commands.phase.params.reference=<file.npz> env.commands.phase.params.generator=null. Until pi_lj0 is trained
# the reference is a keyframe stand-in (umv_lab/motion/lateral.py). docs/imitation_tasks.md
base: flip
name: lateral_jump
description: Imitate a lateral jump onto a table beside the robot (Yoll robot), then stand still on it.

sim:
  robot_version: yoll
  num_obstacles: 1              # the reference's table

env:
  actions:
    joints:
      params: {joints: [q_s, q_w, q_h, q_n, q_y], scales: {q_h: 0.1, q_n: 0.1}}   # Table S2 (flip's 1.0 not carried over)
  commands:
    phase:
      params:
        reference: null
        generator: {name: lateral_jump, speed: 1.0, flight_s: 0.45, table_height: 0.3}   # every key of flip's, replaced
  observations:
    actor:
      terms:                    # the Yoll joint, with the neck's noise (Table S1 has no Yoll row)
        yoll_pos:         {func: joint_pos, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        yoll_vel:         {func: joint_vel, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
  rewards:
    ref_joint_pos:    {params: {joints: [q_h, q_n, q_y, q_s]}}
    default_joint_pos: {params: {joints: [q_h, q_n, q_y, q_s]}}
    jitter:           {params: {joints: [q_h, q_n, q_y, q_s]}}
  events:
    table:
      func: reference_table
      mode: reset
      params: {box: 0}
    rsi:
      params:                   # no Yoll row in S8(C): the steering's "+ ref." noise; at the start the reference's q_y
        joint_pos_noise: {q_y: [-0.1, 0.1]}
        joint_vel_noise: {q_y: [-0.1, 0.1]}

agent:
  experiment_name: lateral_jump
