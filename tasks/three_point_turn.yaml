# Three-point turn pi_tpt: guided tracking of a three-point-turn guideline (paper: Table 1 row 13; Tables S1, S2,
# S6, S8, S9, S10, S11, S12, column "Guided Tracking"): the rows of tasks/hop.yaml with its own guideline, approach
# and episode. Readings of the rows and every choice: docs/guided_tasks.md.
name: three_point_turn
formulation: guided             # PD gains and action scales of Table S2, column "Guided Tracking"
description: On the stunt trigger turn the heading by pi along a forward-reverse-forward Hermite guideline.
defaults:
  curriculum: guided            # curricula/guided.yaml: Table S6 footnote 1 + Table S10 "after success"

sim:
  robot_version: locked
  head: box
  num_obstacles: 0

env:
  num_envs: 4096                # Table S11
  episode_length_s: 16.0        # not in the paper: trigger at 0.5-1.5 s, ~5.6 m of guideline at >= 0.4 m/s, then still
  compile: auto

  actions:
    joints:
      func: joint_setpoints     # Table S1(D)
      params: {joints: [q_s, q_w, q_h, q_n]}

  commands:
    twist:                      # Table S1(B) v_c: slow approach, half of the episodes from a track stand
      func: twist
      params: {lin_vel_x: [0.0, 0.6], yaw_rate: [0.0, 0.0], resampling_s: [100.0, 100.0], standing_ratio: 0.5}
    guide:                      # the guideline (heading 0 -> pi): forward left, reverse, forward left
      func: three_point_turn_guideline
      params:
        radius: 1.2             # m, the forward legs
        reverse_radius: 1.2     # m, the reverse leg
        reverse_angle: 0.7854   # rad of heading turned while reversing
        lead_out: 0.5           # m
        trigger_s: [0.5, 1.5]
        lookahead: 0.3
        window: 0.6
        min_speed: 0.4          # m/s: the pace the deviation termination holds the progress to
        completion_tol: 0.05

  observations:
    actor:                      # Table S1(A) common + (B) guided tracking, with the S1 noise column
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
        last_action:      {func: last_action}
        twist_command:    {func: generated_command, params: {command: twist}}                        # S1(B) v_c
        stunt_trigger:    {func: generated_command, params: {command: guide}}                        # S1(B) c_stunt
        bike_height:      {func: base_height, noise: {type: gaussian, mean: -0.1, std: 0.1}}         # S1(B) z_bike, biased as written
        bike_position:    {func: guideline_position, params: {command: guide}, noise: {type: gaussian, mean: 0.0, std: 0.1}}  # S1(B) x_bike
    critic:                     # the actor's terms noise-free + S1(C)
      enable_noise: false
      include: [actor]
      terms:
        base_lin_vel:     {func: base_lin_vel}

  rewards:                      # Table S6; weights multiply value * dt (Isaac Lab convention)
    # (A) task
    guideline_tracking: {func: guideline_progress, weight: 200.0, params: {command: guide, max_speed: 0.6}}  # (d_{t-1} - d_t) / dt, capped at the v_c range's top
    keyframe_orientation: {func: keyframe_orientation_progress, weight: 150.0, params: {command: guide}}  # S6's "or" form -(theta_t - theta_{t-1}), as a rate: the kernel form paid standing at the cusp
    drive_speed:      {func: guided_lin_vel_x_exp, weight: 3.0, params: {twist: twist, command: guide}}  # not in S6: v_c outside the guideline
    # (B) style
    flat_orientation: {func: flat_orientation_l1, weight: -1.0, params: {axis: 1}}                    # "|g_x|", read as roll |g_y| (description)
    lin_vel_above:    {func: lin_vel_above_l2, weight: -3.0, params: {threshold: 2.5}}
    yaw_rate:         {func: yaw_rate_l1, weight: -0.1}
    head_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_h, sigma: 0.5}}
    neck_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_n, sigma: 0.5}}
    # (C) regularization; footnote 1: weight 0 until the first completed guideline (curricula/guided.yaml)
    steer_vel:        {func: joint_vel_l1, weight: -1.0e-3, params: {joints: [q_s]}}
    joint_power:      {func: joint_power_l1, weight: -1.0e-7}
    action_rate_s:    {func: action_rate_l1, weight: -1.0e-4, params: {joints: [q_s]}}
    action_rate_w:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_w]}}                    # 1: -1e-5
    action_rate_h:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_h]}}                    # 1: -1e-5
    action_rate_n:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_n]}}                    # 1: -1e-5
    joint_torques:    {func: joint_torques_l1, weight: 0.0}                                           # 1: -1e-5
    head_upper_limit: {func: joint_limit_excess, weight: 0.0, params: {joint: q_h, side: upper, scale: 0.05}}  # 1: -10
    head_lower_limit: {func: joint_limit_excess, weight: 0.0, params: {joint: q_h, side: lower, scale: 0.03}}  # 1: -10
    neck_upper_limit: {func: joint_limit_excess, weight: 0.0, params: {joint: q_n, side: upper, scale: 0.05}}  # 1: -10
    neck_lower_limit: {func: joint_limit_excess, weight: 0.0, params: {joint: q_n, side: lower, scale: 0.03}}  # 1: -10
    wheel_vel_limit:  {func: joint_vel_above, weight: 0.0, params: {joint: q_w, limit: 77.0}}         # 1: -1e-5
    contact_forces:   {func: contact_force_above, weight: 0.0, params: {bodies: [front_wheel, rear_wheel], threshold: 350.0}}  # 1: -1e-5

  terminations:                 # Table S9, column "Guided Tracking"; Table S10 switches in curricula/guided.yaml
    time_out:         {func: time_out, time_out: true}
    neck_pos_limit:   {func: joint_pos_limit, params: {joint: q_n, margin: 0.05}, enabled: false}     # (a) 2000 it after success
    head_pos_limit:   {func: joint_pos_limit, params: {joint: q_h, margin: 0.05}, enabled: false}     # (a) 2000 it after success
    motor_effort:     {func: motor_effort_limit, params: {ratio: 2.0, reference: stall}, enabled: false}                # (c) 3000 it after success; 2x as jump
    wheel_impact:     {func: wheel_contact_force_limit, params: {threshold: 3500.0}, enabled: false}  # (d) 500 it after success; as jump
    guideline_deviation: {func: guideline_deviation, params: {command: guide, margin: 0.5, max_lag: 1.0}}  # (d) margins: docs/guided_tasks.md
    keyframe_deviation: {func: keyframe_deviation, params: {command: guide, margin: 0.8}}               # (d) rad

  events:                       # Table S8, column "Guided Tracking"
    reset_state:
      func: reset_robot_state
      mode: reset
      params:
        x: [-0.03, 0.03]
        y: [-0.03, 0.03]
        z: [0.0, 0.05]
        roll: [-0.1, 0.1]
        pitch: [-0.02, 0.02]
        yaw: [-0.1, 0.1]
        lin_vel_x: [-0.1, 0.1]
        joint_pos: {q_n: [0.0, 0.05], q_h: [-0.05, 0.0], q_s: [-0.5, 0.5]}
    friction:         {func: randomize_friction, mode: reset, params: {range: [0.6, 1.6]}}
    added_mass:       {func: randomize_mass, mode: reset, params: {scale: [0.9, 1.1]}}
    added_com:        {func: randomize_com, mode: reset, params: {offset: [-0.02, 0.02]}}
    motor_strength:   {func: randomize_motor_strength, mode: reset, params: {scale: [0.85, 1.05]}}
    action_delay:     {func: randomize_action_delay, mode: reset, params: {steps: [0, 1]}}
    push:                       # S8(D); the interval is not in the paper
      func: push_robot
      mode: interval
      interval_s: [6.0, 10.0]
      params: {lin_vel_x: [-0.7, 0.7], lin_vel_y: [-0.2, 0.2]}

agent:                          # Tables S11, S12 (guided tracking)
  seed: 42
  num_steps_per_env: 24
  max_iterations: 25000
  save_interval: 100
  experiment_name: three_point_turn
  obs_groups: {actor: [actor], critic: [critic]}
  actor:
    class_name: MLPModel
    hidden_dims: [512, 256, 128]
    activation: elu
    obs_normalization: true
    distribution_cfg: {class_name: GaussianDistribution, init_std: 1.0, std_type: scalar}
  critic:
    class_name: MLPModel
    hidden_dims: [512, 256, 128]
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: umv_lab.rl.fast_ppo:FastPPO
    cuda_graph_update: true
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    clip_param: 0.2
    entropy_coef: 0.002
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 1.0e-3
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
