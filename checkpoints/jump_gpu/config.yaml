task: jump
formulation: waypoint
description: Reach a 2-D goal outside a ring of tables (emergent table jumps), perceptive
  height map.
curriculum: rings
sim:
  device: cuda
  physics_dt: 0.005
  decimation: 4
  robot_version: locked
  head: box
  num_obstacles: 9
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
  episode_length_s: 10.0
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
    goal:
      func: waypoint_goal
      params:
        distance:
        - 0.5
        - 8.0
        heading:
        - -1.5708
        - 1.5708
        margin: 0.3
        success_radius: 0.5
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
        goal_command:
          func: generated_command
          params:
            command: goal
        bike_height:
          func: base_height
          noise:
            type: gaussian
            mean: -0.1
            std: 0.1
        height_map_h1:
          func: height_map
          params:
            size:
            - 1.5
            - 0.6
            resolution: 0.1
            offset:
            - 1.0
            - 0.0
            bias:
            - -0.05
            - 0.05
            drift:
            - -0.1
            - 0.1
    critic:
      enable_noise: false
      terms:
        base_ang_vel:
          func: base_ang_vel
        projected_gravity:
          func: projected_gravity
        steer_pos:
          func: joint_pos
          params:
            joint: q_s
        steer_vel:
          func: joint_vel
          params:
            joint: q_s
        wheel_vel:
          func: joint_vel
          params:
            joint: q_w
        head_pos:
          func: joint_pos
          params:
            joint: q_h
        head_vel:
          func: joint_vel
          params:
            joint: q_h
        neck_pos:
          func: joint_pos
          params:
            joint: q_n
        neck_vel:
          func: joint_vel
          params:
            joint: q_n
        last_action:
          func: last_action
        goal_command:
          func: generated_command
          params:
            command: goal
        bike_height:
          func: base_height
        height_map_h1:
          func: height_map
          params:
            size:
            - 1.5
            - 0.6
            resolution: 0.1
            offset:
            - 1.0
            - 0.0
        base_lin_vel:
          func: base_lin_vel
        terrain_level:
          func: terrain_level
        height_map_h2:
          func: height_map
          params:
            size:
            - 3.0
            - 1.2
            resolution: 0.2
            offset:
            - 1.0
            - 0.0
  rewards:
    goal_distance:
      func: goal_distance_exp
      weight: 6.0
      params:
        command: goal
    goal_heading:
      func: goal_velocity_cos
      weight: 1.5
      params:
        command: goal
    stay_alive:
      func: stay_alive
      weight: 10.0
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
      weight: 1.0
      params:
        joint: q_n
        sigma: 0.5
    action_rate_s:
      func: action_rate_l1
      weight: -0.0001
      params:
        joints:
        - q_s
    action_rate_w:
      func: action_rate_l1
      weight: -1.0e-07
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
    head_upper_limit:
      func: joint_limit_excess
      weight: -2.0
      params:
        joint: q_h
        side: upper
        scale: 0.05
    head_lower_limit:
      func: joint_limit_excess
      weight: -2.0
      params:
        joint: q_h
        side: lower
        scale: 0.03
    neck_upper_limit:
      func: joint_limit_excess
      weight: -2.0
      params:
        joint: q_n
        side: upper
        scale: 0.05
    neck_lower_limit:
      func: joint_limit_excess
      weight: -2.0
      params:
        joint: q_n
        side: lower
        scale: 0.03
    joint_power:
      func: joint_power_l1
      weight: 0.0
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
    head_contact:
      func: body_contact
      params:
        bodies:
        - head
        threshold: 1.0
    ang_vel_limit:
      func: base_ang_vel_limit
      params:
        limit: 10.0
      enabled: false
    motor_effort:
      func: motor_effort_limit
      params:
        ratio: 2.0
        reference: stall
    wheel_impact:
      func: wheel_contact_force_limit
      params:
        threshold: 3500.0
      enabled: false
  events:
    ring_world:
      func: reset_ring_world
      mode: reset
      params:
        rings: 2
        num_levels: 10
        init_level: 0
        max_height: 1.0
        height_jitter: 0.5
        height_scale:
        - 1.0
        - 1.0
        platform_half:
        - 1.0
        - 2.0
        platform_height:
        - 0.0
        - 0.0
        width:
        - 1.0
        - 3.0
        gap:
        - 0.0
        - 1.0
        gap_by_level: false
        flat_ratio: 0.1
    reset_state:
      func: reset_robot_state
      mode: reset
      params:
        x:
        - -0.1
        - 0.1
        y:
        - -0.1
        - 0.1
        z:
        - 0.0
        - 0.1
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
    terrain_levels:
      func: terrain_levels
      params:
        command: goal
        radius: 1.0
        demote_fraction: 0.5
        hold_flat: true
    steer_pos_limit:
      func: termination_after
      params:
        term: steer_pos_limit
        after_iteration: 5000
    neck_pos_limit:
      func: termination_after
      params:
        term: neck_pos_limit
        after_iteration: 5000
    head_pos_limit:
      func: termination_after
      params:
        term: head_pos_limit
        after_iteration: 5000
    ang_vel_limit:
      func: termination_after
      params:
        term: ang_vel_limit
        after_iteration: 5000
    wheel_impact:
      func: termination_after
      params:
        term: wheel_impact
        after_iteration: 6000
    action_rate_w:
      func: reward_weight_after
      params:
        term: action_rate_w
        weight: -1.0e-05
        after_iteration: 5000
    action_rate_h:
      func: reward_weight_after
      params:
        term: action_rate_h
        weight: -0.0001
        after_iteration: 5000
    action_rate_n:
      func: reward_weight_after
      params:
        term: action_rate_n
        weight: -0.0001
        after_iteration: 5000
    joint_torques:
      func: reward_weight_after
      params:
        term: joint_torques
        weight: -0.0001
        after_iteration: 5000
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 30000
  save_interval: 100
  experiment_name: jump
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
    - 128
    - 64
    - 32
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
    - 128
    - 64
    - 32
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: umv_lab.rl.fast_ppo:FastPPO
    cuda_graph_update: true
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    clip_param: 0.2
    entropy_coef: 0.0
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 0.001
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
run:
  logdir: logs
  run_name: null
  checkpoint: null
