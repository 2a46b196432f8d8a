task: autonomous_wheelie
formulation: waypoint
description: Reach a goal beside a table on the rear wheel alone (Yoll robot), heading
  along the table edge.
curriculum: none
sim:
  device: cuda
  physics_dt: 0.005
  decimation: 4
  robot_version: yoll
  head: box
  num_obstacles: 1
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
        - q_y
  commands:
    goal:
      func: table_goal
      params:
        success_radius: 0.3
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
            - 1.6
            - 2.4
            resolution: 0.2
            offset:
            - 0.4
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
        yoll_pos:
          func: joint_pos
          params:
            joint: q_y
        yoll_vel:
          func: joint_vel
          params:
            joint: q_y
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
            - 1.6
            - 2.4
            resolution: 0.2
            offset:
            - 0.4
            - 0.0
        base_lin_vel:
          func: base_lin_vel
        height_map_h2:
          func: height_map
          params:
            size:
            - 3.0
            - 2.4
            resolution: 0.2
            offset:
            - 0.5
            - 0.0
        wheel_contacts:
          func: wheel_contacts
        heading_error:
          func: table_heading_error
          params:
            command: goal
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
    table_alignment:
      func: table_alignment_exp
      weight: 3.0
      params:
        command: goal
        sigma: 0.5
        radius: 1.0
    rear_wheel_only:
      func: rear_wheel_only
      weight: 4.0
    pitch_band:
      func: pitch_band_exp
      weight: 2.0
      params:
        band:
        - 0.3
        - 0.8
        sigma: 0.5
    yoll_limits:
      func: joint_out_of_limits
      weight: -1.0
      params:
        joint: q_y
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
      weight: -1.0e-05
      params:
        joints:
        - q_w
    action_rate_h:
      func: action_rate_l1
      weight: -0.0001
      params:
        joints:
        - q_h
    action_rate_n:
      func: action_rate_l1
      weight: -0.0001
      params:
        joints:
        - q_n
    action_rate_y:
      func: action_rate_l1
      weight: -0.0001
      params:
        joints:
        - q_y
    joint_torques:
      func: joint_torques_l1
      weight: -0.0001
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
        - q_y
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
  terminations:
    time_out:
      func: time_out
      time_out: true
    steer_pos_limit:
      func: joint_pos_limit
      params:
        joint: q_s
        margin: 0.05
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
    ang_vel_limit:
      func: base_ang_vel_limit
      params:
        limit: 10.0
    motor_effort:
      func: motor_effort_limit
      params:
        ratio: 2.0
        reference: stall
    wheel_impact:
      func: wheel_contact_force_limit
      params:
        threshold: 3500.0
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
    table:
      func: reset_table_side
      mode: reset
      params:
        side: left
        distance:
        - 2.0
        - 5.0
        bearing:
        - -1.5708
        - 1.5708
        edge_angle:
        - 0.0
        - 1.0472
        offset:
        - 0.3
        - 0.5
        length:
        - 2.0
        - 4.0
        width:
        - 1.0
        - 3.0
        height:
        - 0.2
        - 0.4
        margin: 0.3
    reset_state:
      func: reset_wheelie_state
      mode: reset
      params:
        wheelie_ratio: 0.5
        pitch:
        - 0.45
        - 0.7
        lin_vel_x:
        - 0.5
        - 2.0
        x:
        - -0.1
        - 0.1
        y:
        - -0.1
        - 0.1
        yaw:
        - -0.3
        - 0.3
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
        - -0.4
        - 0.4
        lin_vel_y:
        - -0.1
        - 0.1
  curriculum: {}
agent:
  seed: 42
  num_steps_per_env: 24
  max_iterations: 30000
  save_interval: 100
  experiment_name: autonomous_wheelie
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
    entropy_coef: 0.006
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 0.001
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
run:
  logdir: /tmp/runs/autonomous_wheelie
  run_name: null
  checkpoint: null
