# Lateral-jump pre-training pi_lj0: waypoint following on the Yoll robot onto a table beside it, with task rewards
# only (paper: Table 1 row 6; S9 "Training Policies with the Yoll Joint"; Tables S1, S2, S3(A), S8, S9, S10, S11,
# S12, column "Waypoint Following"). Its rollouts become pi_lj's reference: `umv motion record checkpoint=<run>`.
# docs/imitation_tasks.md
name: lateral_jump0
formulation: waypoint           # PD gains and action scales of Table S2, column "Waypoint Following"
description: Reach a goal on a table beside the robot (Yoll robot; lateral jumps emerge), task rewards only.
defaults:
  curriculum: lateral_jump0     # curricula/lateral_jump0.yaml: Table S10, column "Waypoint Following"

sim:
  robot_version: yoll
  head: box
  num_obstacles: 1              # the side table

env:
  num_envs: 4096                # Table S11
  episode_length_s: 5.0         # not in the paper
  compile: auto

  actions:
    joints:
      func: joint_setpoints     # Table S1(D) + the Yoll joint; scales of Table S2(A), q_y as the neck
      params: {joints: [q_s, q_w, q_h, q_n, q_y]}

  commands:
    goal:                       # on the side table: 0.3-1.0 m ahead, 0.3-0.6 m past its near edge (not in the paper)
      func: side_table_goal
      params: {ahead: [0.3, 1.0], inset: [0.3, 0.6], success_radius: 0.3}

  observations:
    actor:                      # Table S1(A) common + the Yoll joint + (B) waypoint following, with the S1 noise column
      enable_noise: true
      terms:
        base_ang_vel:     {func: base_ang_vel, noise: {type: uniform, low: -0.1, high: 0.1}}
        projected_gravity: {func: projected_gravity, noise: {type: uniform, low: -0.015, high: 0.015}}
        steer_pos:        {func: joint_pos, params: {joint: q_s}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        steer_vel:        {func: joint_vel, params: {joint: q_s}, noise: {type: gaussian, mean: 0.0, std: 0.1}}
        wheel_vel:        {func: joint_vel, params: {joint: q_w}, noise: {type: gaussian, mean: 0.0, std: 0.5}}
        head_pos:         {func: joint_pos, params: {joint: q_h}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        head_vel:         {func: joint_vel, params: {joint: q_h}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
        neck_pos:         {func: joint_pos, params: {joint: q_n}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        neck_vel:         {func: joint_vel, params: {joint: q_n}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
        yoll_pos:         {func: joint_pos, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        yoll_vel:         {func: joint_vel, params: {joint: q_y}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
        last_action:      {func: last_action}
        goal_command:     {func: generated_command, params: {command: goal}}                         # S1(B) x_goal
        bike_height:      {func: base_height, noise: {type: gaussian, mean: -0.1, std: 0.1}}         # S1(B) z_bike, biased as written
        height_map_h1:    # S1(B) H1's 16 x 7 cells turned across the bike, toward the table on its left (S8(E) noise)
          func: height_map
          params: {size: [0.6, 1.5], resolution: 0.1, offset: [0.3, 0.75], bias: [-0.05, 0.05], drift: [-0.1, 0.1]}
    critic:                     # the actor's terms noise-free (H1 without bias/drift) + S1(C); no terrain level (no terrain curriculum)
      enable_noise: false
      terms:
        base_ang_vel:     {func: base_ang_vel}
        projected_gravity: {func: projected_gravity}
        steer_pos:        {func: joint_pos, params: {joint: q_s}}
        steer_vel:        {func: joint_vel, params: {joint: q_s}}
        wheel_vel:        {func: joint_vel, params: {joint: q_w}}
        head_pos:         {func: joint_pos, params: {joint: q_h}}
        head_vel:         {func: joint_vel, params: {joint: q_h}}
        neck_pos:         {func: joint_pos, params: {joint: q_n}}
        neck_vel:         {func: joint_vel, params: {joint: q_n}}
        yoll_pos:         {func: joint_pos, params: {joint: q_y}}
        yoll_vel:         {func: joint_vel, params: {joint: q_y}}
        last_action:      {func: last_action}
        goal_command:     {func: generated_command, params: {command: goal}}
        bike_height:      {func: base_height}
        height_map_h1:    {func: height_map, params: {size: [0.6, 1.5], resolution: 0.1, offset: [0.3, 0.75]}}
        base_lin_vel:     {func: base_lin_vel}                                                       # S1(C) v_bike
        height_map_h2:    {func: height_map, params: {size: [1.2, 3.0], resolution: 0.2, offset: [0.3, 1.0]}}  # S1(C) H2, turned as H1

  rewards:                      # "task rewards only": Table S3(A); weights multiply value * dt
    goal_distance:    {func: goal_distance_exp, weight: 6.0, params: {command: goal}}                 # exp(-||x_goal^bike||)
    goal_heading:     {func: goal_velocity_cos, weight: 1.5, params: {command: goal}}                 # cos(theta_goal), guarded at rest

  terminations:                 # Table S9, column "Waypoint Following"; switches of Table S10 in curricula/lateral_jump0.yaml
    time_out:         {func: time_out, time_out: true}
    steer_pos_limit:  {func: joint_pos_limit, params: {joint: q_s, margin: 0.05}, enabled: false}     # (a) on after 5000 it
    wheel_vel_limit:  {func: joint_vel_limit, params: {joint: q_w}}                                  # (a) 77 rad/s
    neck_pos_limit:   {func: joint_pos_limit, params: {joint: q_n, margin: 0.05}, enabled: false}    # (a) on after 5000 it
    head_pos_limit:   {func: joint_pos_limit, params: {joint: q_h, margin: 0.05}, enabled: false}    # (a) on after 5000 it
    yoll_pos_limit:   {func: joint_pos_limit, params: {joint: q_y, margin: 0.05}}                    # (a) "fin joints": the Yoll joint is the fins' difference
    head_contact:     {func: body_contact, params: {bodies: [head], threshold: 1.0}}                 # (b) ground collision, head only
    ang_vel_limit:    {func: base_ang_vel_limit, params: {limit: 10.0}, enabled: false}              # (b) on after 5000 it
    motor_effort:     {func: motor_effort_limit, params: {ratio: 2.0, reference: stall}}             # (c) as jump
    wheel_impact:     {func: wheel_contact_force_limit, params: {threshold: 3500.0}, enabled: false}  # (d) on after 6000 it

  events:                       # Table S8, column "Waypoint Following"
    side_table:                 # the table beside the robot; before the robot placement
      func: reset_side_table
      mode: reset
      params: {edge: [0.3, 0.5], height: [0.0, 0.4], width: [1.0, 3.0], length: 4.0, x_start: -1.0}
    reset_state:
      func: reset_robot_state
      mode: reset
      params:                   # S8(B, C)
        x: [-0.1, 0.1]
        y: [-0.1, 0.1]
        z: [0.0, 0.1]
        roll: [-0.1, 0.1]
        pitch: [-0.05, 0.05]
        yaw: [-0.1, 0.1]
        lin_vel_x: [-0.1, 0.1]
        joint_pos: {q_n: [0.0, 0.05], q_h: [-0.05, 0.0], q_s: [-0.5, 0.5]}
    friction:         {func: randomize_friction, mode: reset, params: {range: [0.6, 1.6]}}           # S8(A)
    added_mass:       {func: randomize_mass, mode: reset, params: {scale: [0.9, 1.1]}}               # S8(A)
    added_com:        {func: randomize_com, mode: reset, params: {offset: [-0.02, 0.02]}}            # S8(A)
    motor_strength:   {func: randomize_motor_strength, mode: reset, params: {scale: [0.85, 1.05]}}   # S8(A)
    action_delay:     {func: randomize_action_delay, mode: reset, params: {steps: [0, 1]}}           # S8(A)
    joint_friction:   {func: randomize_joint_friction, mode: reset, params: {range: [0.0, 0.04]}}    # S8(A)
    push:                       # S8(D); the interval is not in the paper
      func: push_robot
      mode: interval
      interval_s: [6.0, 10.0]
      params: {lin_vel_x: [-0.7, 0.7], lin_vel_y: [-0.2, 0.2]}

agent:                          # Tables S11, S12 (waypoint following)
  seed: 42
  num_steps_per_env: 24
  max_iterations: 30000
  save_interval: 100
  experiment_name: lateral_jump0
  obs_groups: {actor: [actor], critic: [critic]}
  actor:
    class_name: MLPModel
    hidden_dims: [256, 128, 128, 64, 32]
    activation: elu
    obs_normalization: true
    distribution_cfg: {class_name: GaussianDistribution, init_std: 1.0, std_type: scalar}
  critic:
    class_name: MLPModel
    hidden_dims: [256, 128, 128, 64, 32]
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: umv_lab.rl.fast_ppo:FastPPO
    cuda_graph_update: true
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    clip_param: 0.2
    entropy_coef: 0.006
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 1.0e-3
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
