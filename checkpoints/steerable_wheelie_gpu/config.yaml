task: steerable_wheelie
formulation: twist
description: Track an SE2 twist on the rear wheel alone (Yoll robot), lifting the
  front wheel from driving.
curriculum: wheelie
sim:
  device: cuda
  physics_dt: 0.005
  decimation: 4
  robot_version: yoll
  head: box
  num_obstacles: 0
  use_graph: true
  nconmax: 32
  njmax: 64
  solver_iterations: 20
  ls_iterations: 10
  ground_friction: 1.0
  recompute_inertial_constants: false
  tyre_shape: mesh
  tyre_capsules: 32
  tyre_sections: 0
  tyre_profile_points: 0
env:
  num_envs: 4096
  episode_length_s: 20.0
  compile: auto
  actions:
    joints:
      func: joint_setpoints
      params:
        joints:
        - q_s
        - q_w
        - q_h
        - q_n
        - q_y
  commands:
    twist:
      func: twist
      params:
        lin_vel_x:
        - 0.5
        - 2.5
        yaw_rate:
        - -1.0
        - 1.0
        resampling_s:
        - 4.0
        - 6.0
        standing_ratio: 0.0
  observations:
    actor:
      enable_noise: true
      terms:
        base_ang_vel:
          func: base_ang_vel
          noise:
            type: uniform
            low: -0.1
            high: 0.1
        projected_gravity:
          func: projected_gravity
          noise:
            type: uniform
            low: -0.015
            high: 0.015
        steer_pos:
          func: joint_pos
          params:
            joint: q_s
          noise:
            type: gaussian
            mean: 0.0
            std: 0.001
        steer_vel:
          func: joint_vel
          params:
            joint: q_s
          noise:
            type: gaussian
            mean: 0.0
            std: 0.1
        wheel_vel:
          func: joint_vel
          params:
            joint: q_w
          noise:
            type: gaussian
            mean: 0.0
            std: 0.5
        head_pos:
          func: joint_pos
          params:
            joint: q_h
          noise:
            type: gaussian
            mean: 0.0
            std: 0.001
        head_vel:
          func: joint_vel
          params:
            joint: q_h
          noise:
            type: gaussian
            mean: 0.0
            std: 0.22
        neck_pos:
          func: joint_pos
          params:
            joint: q_n
          noise:
            type: gaussian
            mean: 0.0
            std: 0.001
        neck_vel:
          func: joint_vel
          params:
            joint: q_n
          noise:
            type: gaussian
            mean: 0.0
            std: 0.22
        yoll_pos:
          func: joint_pos
          params:
            joint: q_y
          noise:
            type: gaussian
            mean: 0.0
            std: 0.001
        yoll_vel:
          func: joint_vel
          params:
            joint: q_y
          noise:
            type: gaussian
            mean: 0.0
            std: 0.22
        last_action:
          func: last_action
        twist_command:
          func: generated_command
          params:
            command: twist
    critic:
      enable_noise: false
      include:
      - actor
      terms:
        base_lin_vel:
          func: base_lin_vel
        wheel_contacts:
          func: wheel_contacts
  rewards:
    track_lin_vel:
      func: wheelie_track_lin_vel_x_exp
      weight: 3.0
      params:
        command: twist
    track_yaw_rate:
      func: wheelie_track_yaw_rate_exp
      weight: 0.5
      params:
        command: twist
    rear_wheel_only:
      func: rear_wheel_only
      weight: 2.0
    pitch_band:
      func: pitch_band_exp
      weight: 1.0
      params:
        band:
        - 0.3
        - 0.8
        sigma: 0.5
    roll:
      func: flat_orientation_l1
      weight: -1.0
      params:
        axis: 1
    yoll_limits:
      func: joint_out_of_limits
      weight: -1.0
      params:
        joint: q_y
    stay_alive:
      func: stay_alive
      weight: 2.0
    action_rate_s:
      func: action_rate_l1
      weight: -0.0002
      params:
        joints:
        - q_s
    action_rate_w:
      func: action_rate_l1
      weight: -2.0e-05
      params:
        joints:
        - q_w
    action_rate_h:
      func: action_rate_l1
      weight: -0.001
      params:
        joints:
        - q_h
    action_rate_n:
      func: action_rate_l1
      weight: -0.001
      params:
        joints:
        - q_n
    action_rate_y:
      func: action_rate_l1
      weight: -0.001
      params:
        joints:
        - q_y
    head_neck_torque:
      func: joint_torques_l1
      weight: -0.001
      params:
        joints:
        - q_h
        - q_n
        - q_y
    steer_vel:
      func: joint_vel_l1
      weight: -0.001
      params:
        joints:
        - q_s
    head_neck_vel:
      func: joint_vel_l1
      weight: -0.1
      params:
        joints:
        - q_h
        - q_n
    yoll_vel:
      func: joint_vel_l1
      weight: -0.01
      params:
        joints:
        - q_y
    head_limits:
      func: joint_out_of_limits
      weight: -2.0
      params:
        joint: q_h
    neck_limits:
      func: joint_out_of_limits
      weight: -2.0
      params:
        joint: q_n
  terminations:
    time_out:
      func: time_out
      time_out: true
    steer_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_s
        margin: 0.05
    steer_vel_limit:
      func: joint_vel_limit
      params:
        joint: q_s
    wheel_vel_limit:
      func: joint_vel_limit
      params:
        joint: q_w
    neck_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_n
        margin: 0.05
    yoll_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_y
        margin: 0.05
    base_head_contact:
      func: body_contact
      params:
        bodies:
        - bike
        - head
        threshold: 1.0
    front_touchdown:
      func: front_wheel_touchdown
      params:
        arm_s: 0.2
        threshold: 1.0
    lift_deadline:
      func: wheelie_lift_deadline
      params:
        lift_s: 2.0
        arm_s: 0.2
        threshold: 1.0
    fell_back:
      func: pitch_above
      params:
        limit: 1.2
    roll_limit:
      func: base_roll_limit
      params:
        limit: 0.6
  events:
    reset_state:
      func: reset_wheelie_state
      mode: reset
      params:
        wheelie_ratio: 0.7
        pitch:
        - 0.45
        - 0.7
        lin_vel_x:
        - 0.5
        - 2.5
        x:
        - -0.1
        - 0.1
        y:
        - -0.1
        - 0.1
        yaw:
        - -3.14159
        - 3.14159
        roll:
        - -0.05
        - 0.05
        drive_pitch:
        - -0.05
        - 0.05
        drive_z:
        - 0.0
        - 0.05
        joint_pos:
          q_n:
          - 0.0
          - 0.5
          q_h:
          - -0.5
          - 0.0
          q_s:
          - -0.2
          - 0.2
          q_y:
          - -0.1
          - 0.1
    friction:
      func: randomize_friction
      mode: reset
      params:
        range:
        - 0.7
        - 1.6
    added_mass:
      func: randomize_mass
      mode: reset
      params:
        scale:
        - 0.9
        - 1.1
    push:
      func: push_robot
      mode: interval
      interval_s:
      - 6.0
      - 10.0
      params:
        lin_vel_x:
        - -0.4
        - 0.4
        lin_vel_y:
        - -0.1
        - 0.1
  curriculum:
    heading_tracking:
      func: reward_weight_after
      params:
        term: track_yaw_rate
        weight: 1.5
        after_iteration: 2000
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 25000
  save_interval: 100
  experiment_name: steerable_wheelie
  obs_groups:
    actor:
    - actor
    critic:
    - critic
  actor:
    class_name: MLPModel
    hidden_dims:
    - 256
    - 128
    - 64
    - 32
    - 16
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: MLPModel
    hidden_dims:
    - 256
    - 128
    - 64
    - 32
    - 16
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: umv_lab.rl.fast_ppo:FastPPO
    cuda_graph_update: true
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    clip_param: 0.2
    entropy_coef: 0.0035
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 0.001
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
run:
  logdir: /tmp/cpu_runs
  run_name: null
  checkpoint: null
