task: flip
formulation: imitation
description: Imitate a front-flip reference (phase clock, RSI), then stand still on
  both wheels.
curriculum: imitation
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
  episode_length_s: 4.0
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
        scales:
          q_h: 1.0
          q_n: 1.0
  commands:
    phase:
      func: reference_phase
      params:
        reference: assets/references/flip_open_loop_settled.npz
        generator: null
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
        phase:
          func: generated_command
          params:
            command: phase
    critic:
      enable_noise: false
      include:
      - actor
      terms:
        base_lin_vel:
          func: base_lin_vel
        reference_error:
          func: reference_error
        com_offset:
          func: com_offset
          params:
            bodies:
            - bike
            - neck
            - head
            - fork
            - front_wheel
            - rear_wheel
  rewards:
    ref_position:
      func: reference_position_exp
      weight: 4.0
      params:
        sigma: 1.0
    ref_orientation:
      func: reference_orientation_exp
      weight: 20.0
      params:
        sigma: 1.0
    ref_joint_pos:
      func: reference_joint_pos_exp
      weight: 1.0
      params:
        joints:
        - q_h
        - q_n
        - q_s
        sigma: 1.0
    default_joint_pos:
      func: default_joint_pos_exp
      weight: 1.0
      params:
        joints:
        - q_h
        - q_n
        - q_s
        alpha: 1.0
    jitter:
      func: joint_jitter
      weight: -0.0001
      params:
        joints:
        - q_h
        - q_n
        - q_s
    velocity:
      func: base_lin_vel_l2
      weight: -3.0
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
    steer_vel:
      func: joint_vel_l1
      weight: -0.001
      params:
        joints:
        - q_s
    head_neck_vel:
      func: joint_vel_l1
      weight: -0.01
      params:
        joints:
        - q_h
        - q_n
    contact_forces:
      func: contact_force_above
      weight: -1.0e-05
      params:
        bodies:
        - front_wheel
        - rear_wheel
        threshold: 350.0
    head_limits:
      func: joint_out_of_limits
      weight: -1.0
      params:
        joint: q_h
        margin: -0.02
    neck_limits:
      func: joint_out_of_limits
      weight: -1.0
      params:
        joint: q_n
        margin: -0.02
    motor_effort_excess:
      func: motor_effort_excess
      weight: -1.0
      params:
        ratio: 1.0
        reference: stall
    termination:
      func: is_terminated
      weight: -500.0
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
    head_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_h
        margin: 0.05
    body_contact:
      func: body_contact
      params:
        bodies:
        - bike
        - head
        threshold: 1.0
    motor_effort:
      func: motor_effort_limit
      params:
        ratio: 2.0
        reference: stall
      enabled: false
    joint_power:
      func: mechanical_power_limit
      params:
        limit: 5000.0
      enabled: false
    wheel_impact:
      func: wheel_contact_force_limit
      params:
        threshold: 3500.0
      enabled: false
    ref_position:
      func: reference_position_deviation
      params:
        limit: 0.25
        axes:
        - z
    ref_orientation:
      func: reference_orientation_deviation
      params:
        limit: 1.0
        measure: tilt
  events:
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
    pd_gains:
      func: randomize_pd_gains
      mode: reset
      params:
        scale:
        - 0.85
        - 1.15
    joint_friction:
      func: randomize_joint_friction
      mode: reset
      params:
        range:
        - 0.0
        - 0.04
    rsi:
      func: reference_state_init
      mode: reset
      params:
        absolute_ratio: 0.5
        phase_range:
        - -0.9
        - 0.9
        base:
          x:
          - -0.02
          - 0.02
          y:
          - -0.02
          - 0.02
          z:
          - 0.0
          - 0.02
          roll:
          - -0.1
          - 0.1
          pitch:
          - -0.05
          - 0.05
          yaw:
          - -0.1
          - 0.1
          lin_vel_x:
          - -0.1
          - 0.1
          lin_vel_y:
          - -0.1
          - 0.1
          lin_vel_z:
          - -0.1
          - 0.1
          ang_vel_x:
          - -0.1
          - 0.1
          ang_vel_y:
          - -0.05
          - 0.05
          ang_vel_z:
          - -0.1
          - 0.1
        joint_pos_absolute:
          q_n:
          - 0.05
          - 1.9
          q_h:
          - -0.3
          - -0.05
          q_s:
          - -0.1
          - 0.1
        joint_pos_noise:
          q_n:
          - -0.1
          - 0.1
          q_h:
          - -0.1
          - 0.1
          q_s:
          - -0.1
          - 0.1
        joint_vel_noise:
          q_n:
          - -0.1
          - 0.1
          q_h:
          - -0.1
          - 0.1
          q_s:
          - -0.1
          - 0.1
    push:
      func: push_robot
      mode: interval
      interval_s:
      - 2.0
      - 4.0
      params:
        lin_vel_x:
        - -0.1
        - 0.1
        lin_vel_y:
        - -0.1
        - 0.1
        lin_vel_z:
        - -0.1
        - 0.1
  curriculum:
    motor_effort:
      func: termination_after
      params:
        term: motor_effort
        after_iteration: 1000
    joint_power:
      func: termination_after
      params:
        term: joint_power
        after_iteration: 2525
    wheel_impact:
      func: termination_after
      params:
        term: wheel_impact
        after_iteration: 2525
    action_rate_w:
      func: reward_weight_after_success
      params:
        term: action_rate_w
        weight: -1.0e-05
        command: phase
    action_rate_h:
      func: reward_weight_after_success
      params:
        term: action_rate_h
        weight: -0.0001
        command: phase
    action_rate_n:
      func: reward_weight_after_success
      params:
        term: action_rate_n
        weight: -0.0001
        command: phase
    joint_torques:
      func: reward_weight_after_success
      params:
        term: joint_torques
        weight: -1.0e-05
        command: phase
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 15000
  save_interval: 25
  experiment_name: flip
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
    entropy_coef: 0.0025
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 0.001
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
run:
  logdir: /tmp/flipB_full
  run_name: null
  checkpoint: null
