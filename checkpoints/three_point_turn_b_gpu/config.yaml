task: three_point_turn
formulation: guided
description: On the stunt trigger turn the heading by pi along a forward-reverse-forward
  Hermite guideline.
curriculum: guided
sim:
  device: cuda
  physics_dt: 0.005
  decimation: 4
  robot_version: locked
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
  episode_length_s: 16.0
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
  commands:
    twist:
      func: twist
      params:
        lin_vel_x:
        - 0.0
        - 0.6
        yaw_rate:
        - 0.0
        - 0.0
        resampling_s:
        - 100.0
        - 100.0
        standing_ratio: 0.5
    guide:
      func: three_point_turn_guideline
      params:
        radius: 1.2
        reverse_radius: 1.2
        reverse_angle: 0.7854
        lead_out: 0.5
        trigger_s:
        - 0.5
        - 1.5
        lookahead: 0.3
        window: 0.6
        min_speed: 0.4
        completion_tol: 0.05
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
        last_action:
          func: last_action
        twist_command:
          func: generated_command
          params:
            command: twist
        stunt_trigger:
          func: generated_command
          params:
            command: guide
        bike_height:
          func: base_height
          noise:
            type: gaussian
            mean: -0.1
            std: 0.1
        bike_position:
          func: guideline_position
          params:
            command: guide
          noise:
            type: gaussian
            mean: 0.0
            std: 0.1
    critic:
      enable_noise: false
      include:
      - actor
      terms:
        base_lin_vel:
          func: base_lin_vel
  rewards:
    guideline_tracking:
      func: guideline_progress
      weight: 200.0
      params:
        command: guide
        max_speed: 0.6
    keyframe_orientation:
      func: keyframe_orientation_progress
      weight: 150.0
      params:
        command: guide
    drive_speed:
      func: guided_lin_vel_x_exp
      weight: 3.0
      params:
        twist: twist
        command: guide
    flat_orientation:
      func: flat_orientation_l1
      weight: -1.0
      params:
        axis: 1
    lin_vel_above:
      func: lin_vel_above_l2
      weight: -3.0
      params:
        threshold: 2.5
    yaw_rate:
      func: yaw_rate_l1
      weight: -0.1
    head_near_zero:
      func: joint_near_zero_exp
      weight: 1.0
      params:
        joint: q_h
        sigma: 0.5
    neck_near_zero:
      func: joint_near_zero_exp
      weight: 0.0
      params:
        joint: q_n
        sigma: 0.5
    steer_vel:
      func: joint_vel_l1
      weight: -0.001
      params:
        joints:
        - q_s
    joint_power:
      func: joint_power_l1
      weight: -1.0e-07
    action_rate_s:
      func: action_rate_l1
      weight: -0.0001
      params:
        joints:
        - q_s
    action_rate_w:
      func: action_rate_l1
      weight: 0.0
      params:
        joints:
        - q_w
    action_rate_h:
      func: action_rate_l1
      weight: 0.0
      params:
        joints:
        - q_h
    action_rate_n:
      func: action_rate_l1
      weight: 0.0
      params:
        joints:
        - q_n
    joint_torques:
      func: joint_torques_l1
      weight: 0.0
    head_upper_limit:
      func: joint_limit_excess
      weight: 0.0
      params:
        joint: q_h
        side: upper
        scale: 0.05
    head_lower_limit:
      func: joint_limit_excess
      weight: 0.0
      params:
        joint: q_h
        side: lower
        scale: 0.03
    neck_upper_limit:
      func: joint_limit_excess
      weight: 0.0
      params:
        joint: q_n
        side: upper
        scale: 0.05
    neck_lower_limit:
      func: joint_limit_excess
      weight: 0.0
      params:
        joint: q_n
        side: lower
        scale: 0.03
    wheel_vel_limit:
      func: joint_vel_above
      weight: 0.0
      params:
        joint: q_w
        limit: 77.0
    contact_forces:
      func: contact_force_above
      weight: 0.0
      params:
        bodies:
        - front_wheel
        - rear_wheel
        threshold: 350.0
  terminations:
    time_out:
      func: time_out
      time_out: true
    neck_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_n
        margin: 0.05
      enabled: false
    head_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_h
        margin: 0.05
      enabled: false
    motor_effort:
      func: motor_effort_limit
      params:
        ratio: 2.0
        reference: stall
      enabled: false
    wheel_impact:
      func: wheel_contact_force_limit
      params:
        threshold: 3500.0
      enabled: false
    guideline_deviation:
      func: guideline_deviation
      params:
        command: guide
        margin: 0.5
        max_lag: 1.0
    keyframe_deviation:
      func: keyframe_deviation
      params:
        command: guide
        margin: 0.8
  events:
    reset_state:
      func: reset_robot_state
      mode: reset
      params:
        x:
        - -0.03
        - 0.03
        y:
        - -0.03
        - 0.03
        z:
        - 0.0
        - 0.05
        roll:
        - -0.1
        - 0.1
        pitch:
        - -0.02
        - 0.02
        yaw:
        - -0.1
        - 0.1
        lin_vel_x:
        - -0.1
        - 0.1
        joint_pos:
          q_n:
          - 0.0
          - 0.05
          q_h:
          - -0.05
          - 0.0
          q_s:
          - -0.5
          - 0.5
    friction:
      func: randomize_friction
      mode: reset
      params:
        range:
        - 0.6
        - 1.6
    added_mass:
      func: randomize_mass
      mode: reset
      params:
        scale:
        - 0.9
        - 1.1
    added_com:
      func: randomize_com
      mode: reset
      params:
        offset:
        - -0.02
        - 0.02
    motor_strength:
      func: randomize_motor_strength
      mode: reset
      params:
        scale:
        - 0.85
        - 1.05
    action_delay:
      func: randomize_action_delay
      mode: reset
      params:
        steps:
        - 0
        - 1
    push:
      func: push_robot
      mode: interval
      interval_s:
      - 6.0
      - 10.0
      params:
        lin_vel_x:
        - -0.7
        - 0.7
        lin_vel_y:
        - -0.2
        - 0.2
  curriculum:
    neck_pos_limit:
      func: termination_after_success
      params:
        term: neck_pos_limit
        after_iterations: 2000
        command: guide
    head_pos_limit:
      func: termination_after_success
      params:
        term: head_pos_limit
        after_iterations: 2000
        command: guide
    wheel_impact:
      func: termination_after_success
      params:
        term: wheel_impact
        after_iterations: 500
        command: guide
    motor_effort:
      func: termination_after_success
      params:
        term: motor_effort
        after_iterations: 3000
        command: guide
    action_rate_w:
      func: reward_weight_after_success
      params:
        term: action_rate_w
        weight: -1.0e-05
        command: guide
    action_rate_h:
      func: reward_weight_after_success
      params:
        term: action_rate_h
        weight: -1.0e-05
        command: guide
    action_rate_n:
      func: reward_weight_after_success
      params:
        term: action_rate_n
        weight: -1.0e-05
        command: guide
    joint_torques:
      func: reward_weight_after_success
      params:
        term: joint_torques
        weight: -1.0e-05
        command: guide
    head_upper_limit:
      func: reward_weight_after_success
      params:
        term: head_upper_limit
        weight: -10.0
        command: guide
    head_lower_limit:
      func: reward_weight_after_success
      params:
        term: head_lower_limit
        weight: -10.0
        command: guide
    neck_upper_limit:
      func: reward_weight_after_success
      params:
        term: neck_upper_limit
        weight: -10.0
        command: guide
    neck_lower_limit:
      func: reward_weight_after_success
      params:
        term: neck_lower_limit
        weight: -10.0
        command: guide
    wheel_vel_limit:
      func: reward_weight_after_success
      params:
        term: wheel_vel_limit
        weight: -1.0e-05
        command: guide
    contact_forces:
      func: reward_weight_after_success
      params:
        term: contact_forces
        weight: -1.0e-05
        command: guide
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 25000
  save_interval: 100
  experiment_name: three_point_turn
  obs_groups:
    actor:
    - actor
    critic:
    - critic
  actor:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: MLPModel
    hidden_dims:
    - 512
    - 256
    - 128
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
    learning_rate: 0.001
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
run:
  logdir: /tmp/runs/tpt_kp
  run_name: null
  checkpoint: null
