task: kip_down
formulation: pose
description: From standing on both wheels, kip down to lie upside down on the head
  once the stunt trigger fires.
curriculum: kip
sim:
  device: cpu
  physics_dt: 0.005
  decimation: 4
  robot_version: locked
  head: mesh
  num_obstacles: 0
  use_graph: true
  nconmax: 96
  njmax: 320
  solver_iterations: 20
  ls_iterations: 10
  ground_friction: 1.0
  recompute_inertial_constants: false
  tyre_shape: mesh
  tyre_capsules: 32
  tyre_sections: 0
  tyre_profile_points: 0
env:
  num_envs: 512
  episode_length_s: 5.0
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
    stunt:
      func: stunt_trigger
      params:
        trigger_s:
        - 0.2
        - 2.0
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
        stunt_command:
          func: generated_command
          params:
            command: stunt
    critic:
      enable_noise: false
      include:
      - actor
      terms:
        base_lin_vel:
          func: base_lin_vel
  rewards:
    upside_down_contacts:
      func: upside_down_contacts
      weight: 5.0
      params:
        head_threshold: 5.0
        wheel_threshold: 5.0
        active: after
    upside_down_orientation:
      func: base_gravity_z
      weight: 1.0
      params:
        sign: 1.0
        active: after
    upright_contacts:
      func: upright_contacts
      weight: 5.0
      params:
        head_threshold: 5.0
        wheel_threshold: 5.0
        active: before
    upright_orientation:
      func: base_gravity_z
      weight: 1.0
      params:
        sign: -1.0
        active: before
    upright_head_orientation:
      func: head_gravity_z
      weight: 0.25
      params:
        sign: -1.0
        active: before
    upright_contact_penalty:
      func: head_contact_above
      weight: -3.0
      params:
        threshold: 100.0
        active: before
    lin_vel_zero:
      func: lin_vel_x_zero_exp
      weight: 2.0
      params:
        active: before
    heading_zero:
      func: yaw_rate_zero_exp
      weight: 2.0
      params:
        active: before
    head_near_zero:
      func: joint_near_zero_exp
      weight: 1.0
      params:
        joint: q_h
        sigma: 0.5
    neck_near_zero:
      func: joint_near_zero_exp
      weight: 1.0
      params:
        joint: q_n
        sigma: 0.5
    action_rate_s:
      func: action_rate_l1
      weight: -1.0e-12
      params:
        joints:
        - q_s
    action_rate_w:
      func: action_rate_l1
      weight: -1.0e-12
      params:
        joints:
        - q_w
    action_rate_h:
      func: action_rate_l1
      weight: -1.0e-12
      params:
        joints:
        - q_h
    action_rate_n:
      func: action_rate_l1
      weight: -1.0e-12
      params:
        joints:
        - q_n
    joint_torques:
      func: joint_torques_l1
      weight: -1.0e-12
    joint_vel:
      func: joint_vel_l1
      weight: -1.0e-12
      params:
        joints:
        - q_s
        - q_w
        - q_h
        - q_n
    head_upper_limit:
      func: joint_limit_excess
      weight: -1.0
      params:
        joint: q_h
        side: upper
        scale: 0.05
    head_lower_limit:
      func: joint_limit_excess
      weight: -1.0
      params:
        joint: q_h
        side: lower
        scale: 0.03
    neck_upper_limit:
      func: joint_limit_excess
      weight: -1.0
      params:
        joint: q_n
        side: upper
        scale: 0.05
    neck_lower_limit:
      func: joint_limit_excess
      weight: -1.0
      params:
        joint: q_n
        side: lower
        scale: 0.03
  terminations:
    time_out:
      func: time_out
      time_out: true
    steer_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_s
        margin: 0.05
      enabled: false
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
      enabled: false
    head_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_h
        margin: 0.05
      enabled: false
    base_contact:
      func: body_contact
      params:
        bodies:
        - bike
        threshold: 1.0
    ang_vel_limit:
      func: base_ang_vel_limit
      params:
        limit: 20.0
    roll_limit:
      func: base_roll_limit
      params:
        limit: 1.0
    motor_effort:
      func: motor_effort_limit
      params:
        ratio: 2.0
        reference: stall
      enabled: false
    motor_velocity:
      func: motor_velocity_limit
      params:
        ratio: 1.0
      enabled: false
    head_neck_torque:
      func: joint_torque_limit
      params:
        joints:
        - q_h
        - q_n
        ratio: 1.25
      enabled: false
    wheel_impact:
      func: wheel_contact_force_limit
      params:
        threshold: 3500.0
  events:
    reset_state:
      func: reset_robot_state
      mode: reset
      params:
        z:
        - 0.0
        - 0.0
        roll:
        - 0.0
        - 0.0
        pitch:
        - 0.0
        - 0.0
        joint_pos:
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
    push:
      func: push_robot
      mode: interval
      interval_s:
      - 2.0
      - 5.0
      params:
        lin_vel_x:
        - -0.7
        - 0.7
        lin_vel_y:
        - -0.1
        - 0.1
        lin_vel_z:
        - -0.1
        - 0.1
    kip_rsi:
      func: recorded_state_init
      mode: reset
      training_only: true
      params:
        path: assets/references/kip_down_open_loop_states.npz
        fraction: 0.5
  curriculum:
    steer_pos_limit:
      func: termination_after
      params:
        term: steer_pos_limit
        after_iteration: 1000
    neck_pos_limit:
      func: termination_after
      params:
        term: neck_pos_limit
        after_iteration: 1000
    head_pos_limit:
      func: termination_after
      params:
        term: head_pos_limit
        after_iteration: 1000
    motor_velocity:
      func: termination_param_ramp
      params:
        term: motor_velocity
        param: ratio
        start: 1.5
        end: 1.0
        from_iteration: 4000
        to_iteration: 5000
        step: 0.01
    motor_effort:
      func: termination_param_ramp
      params:
        term: motor_effort
        param: ratio
        start: 4.0
        end: 2.0
        from_iteration: 5500
        to_iteration: 6500
        step: 0.01
    head_neck_torque:
      func: termination_param_ramp
      params:
        term: head_neck_torque
        param: ratio
        start: 2.0
        end: 1.25
        from_iteration: 6500
        to_iteration: 7500
        step: 0.01
    action_rate_s:
      func: reward_weight_after
      params:
        term: action_rate_s
        weight: -0.0001
        after_iteration: 2000
    action_rate_w:
      func: reward_weight_after
      params:
        term: action_rate_w
        weight: -1.0e-08
        after_iteration: 2000
    action_rate_h:
      func: reward_weight_after
      params:
        term: action_rate_h
        weight: -0.0001
        after_iteration: 2000
    action_rate_n:
      func: reward_weight_after
      params:
        term: action_rate_n
        weight: -0.0001
        after_iteration: 2000
    joint_torques:
      func: reward_weight_after
      params:
        term: joint_torques
        weight: -0.0001
        after_iteration: 2000
    joint_vel:
      func: reward_weight_after
      params:
        term: joint_vel
        weight: -0.0001
        after_iteration: 2000
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 15000
  save_interval: 25
  experiment_name: kip_down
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
  logdir: /tmp/runs/kip_down
  run_name: null
  checkpoint: null
