# Table jump pi_j: waypoint following in the ring world (paper: Table 1 row 1; S5; Tables S1, S2, S3, S8, S9,
# S10, S11, S12, column "Waypoint Following"). Jumping is emergent: the goal lies outside the ring of tables.
# Readings of ambiguous rows and every deviation: docs/jump_tasks.md.
name: jump
formulation: waypoint           # PD gains and action scales of Table S2, column "Waypoint Following"
description: Reach a 2-D goal outside a ring of tables (emergent table jumps), perceptive height map.
defaults:
  curriculum: rings             # curricula/rings.yaml: Table S10 + S3 footnotes + terrain levels

sim:
  robot_version: locked
  head: box
  num_obstacles: 9              # ring world: platform + 2 rings x 4 sides (umv_lab.mdp.terrain.num_boxes(2))

env:
  num_envs: 4096                # Table S11
  episode_length_s: 10.0        # not in the paper: a goal up to 8 m away at <= 2.5 m/s, plus the jumps
  compile: auto                 # torch.compile the manager sections (auto: on CUDA when Triton is installed)

  actions:
    joints:
      func: joint_setpoints     # Table S1(D): a_s, a_w, a_h, a_n; scales of Table S2(A)
      params: {joints: [q_s, q_w, q_h, q_n]}

  commands:
    goal:
      func: waypoint_goal       # S5: one goal per episode, outside the platform, <= 8 m, within +-pi/2 of the heading
      params: {distance: [0.5, 8.0], heading: [-1.5708, 1.5708], margin: 0.3, success_radius: 0.5}

  observations:
    actor:                      # Table S1(A) common + (B) waypoint following, with the S1 noise column
      enable_noise: true
      terms:
        base_ang_vel:     {func: base_ang_vel, noise: {type: uniform, low: -0.1, high: 0.1}}         # S1(A) omega
        projected_gravity: {func: projected_gravity, noise: {type: uniform, low: -0.015, high: 0.015}}  # S1(A) g
        steer_pos:        {func: joint_pos, params: {joint: q_s}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        steer_vel:        {func: joint_vel, params: {joint: q_s}, noise: {type: gaussian, mean: 0.0, std: 0.1}}
        wheel_vel:        {func: joint_vel, params: {joint: q_w}, noise: {type: gaussian, mean: 0.0, std: 0.5}}
        head_pos:         {func: joint_pos, params: {joint: q_h}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        head_vel:         {func: joint_vel, params: {joint: q_h}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
        neck_pos:         {func: joint_pos, params: {joint: q_n}, noise: {type: gaussian, mean: 0.0, std: 0.001}}
        neck_vel:         {func: joint_vel, params: {joint: q_n}, noise: {type: gaussian, mean: 0.0, std: 0.22}}
        last_action:      {func: last_action}                                                        # S1(A) a_{t-1}
        goal_command:     {func: generated_command, params: {command: goal}}                         # S1(B) x_goal
        bike_height:      {func: base_height, noise: {type: gaussian, mean: -0.1, std: 0.1}}         # S1(B) z_bike; biased N(-0.1, 0.1) kept as written
        height_map_h1:                                                                               # S1(B) H1 + S8(E) bias/drift
          func: height_map
          params: {size: [1.5, 0.6], resolution: 0.1, offset: [1.0, 0.0], bias: [-0.05, 0.05], drift: [-0.1, 0.1]}
    critic:                     # asymmetric critic: the actor's terms noise-free (H1 without bias/drift) + S1(C)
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
        last_action:      {func: last_action}
        goal_command:     {func: generated_command, params: {command: goal}}
        bike_height:      {func: base_height}
        height_map_h1:    {func: height_map, params: {size: [1.5, 0.6], resolution: 0.1, offset: [1.0, 0.0]}}
        base_lin_vel:     {func: base_lin_vel}                                                       # S1(C) v_bike
        terrain_level:    {func: terrain_level}                                                      # S1(C) terrain difficulty
        height_map_h2:    {func: height_map, params: {size: [3.0, 1.2], resolution: 0.2, offset: [1.0, 0.0]}}  # S1(C) H2

  rewards:                      # Table S3; weights multiply value * dt (Isaac Lab convention)
    # (A) task
    goal_distance:    {func: goal_distance_exp, weight: 6.0, params: {command: goal}}                 # exp(-||x_goal^bike||)
    goal_heading:     {func: goal_velocity_cos, weight: 1.5, params: {command: goal}}                 # cos(theta_goal), guarded at rest
    # (B) style
    stay_alive:       {func: stay_alive, weight: 10.0}
    flat_orientation: {func: flat_orientation_l1, weight: -1.0, params: {axis: 1}}                    # "|g_x|", read as lateral roll |g_y| (description)
    lin_vel_above:    {func: lin_vel_above_l2, weight: -3.0, params: {threshold: 2.5}}                # max(v - 2.5, 0)^2
    yaw_rate:         {func: yaw_rate_l1, weight: -0.1}                                               # |omega_z|
    head_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_h, sigma: 0.5}}      # "|q_h - 0|" read as exp(-|q_h| / sigma^2)
    neck_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_n, sigma: 0.5}}      # "|q_n - 0|" likewise
    # (C) regularization
    action_rate_s:    {func: action_rate_l1, weight: -1.0e-4, params: {joints: [q_s]}}
    action_rate_w:    {func: action_rate_l1, weight: -1.0e-7, params: {joints: [q_w]}}                # footnote 3: -1e-5 after 5000 it (curriculum)
    action_rate_h:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_h]}}                    # footnote 4: -1e-4 after 5000 it (curriculum)
    action_rate_n:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_n]}}                    # footnote 4: -1e-4 after 5000 it (curriculum)
    joint_torques:    {func: joint_torques_l1, weight: 0.0}                                           # footnote 4: -1e-4 after 5000 it (curriculum)
    steer_vel:        {func: joint_vel_l1, weight: -1.0e-3, params: {joints: [q_s]}}
    head_neck_vel:    {func: joint_vel_l1, weight: -1.0e-2, params: {joints: [q_h, q_n]}}             # |q_h_dot| + |q_n_dot| (paper: mu_dot)
    head_upper_limit: {func: joint_limit_excess, weight: -2.0, params: {joint: q_h, side: upper, scale: 0.05}}
    head_lower_limit: {func: joint_limit_excess, weight: -2.0, params: {joint: q_h, side: lower, scale: 0.03}}
    neck_upper_limit: {func: joint_limit_excess, weight: -2.0, params: {joint: q_n, side: upper, scale: 0.05}}
    neck_lower_limit: {func: joint_limit_excess, weight: -2.0, params: {joint: q_n, side: lower, scale: 0.03}}
    # Methods text: "waypoint following uses a mechanical power penalty"; Table S3 has no row nor weight: off.
    joint_power:      {func: joint_power_l1, weight: 0.0}

  terminations:                 # Table S9, column "Waypoint Following"; switches of Table S10 in curricula/rings.yaml
    time_out:         {func: time_out, time_out: true}
    steer_pos_limit:  {func: joint_pos_limit, params: {joint: q_s, margin: 0.05}, enabled: false}     # (a) on after 5000 it
    wheel_vel_limit:  {func: joint_vel_limit, params: {joint: q_w}}                                  # (a) 77 rad/s
    neck_pos_limit:   {func: joint_pos_limit, params: {joint: q_n, margin: 0.05}, enabled: false}    # (a) on after 5000 it
    head_pos_limit:   {func: joint_pos_limit, params: {joint: q_h, margin: 0.05}, enabled: false}    # (a) on after 5000 it
    # (a) fin joints position limit: the fins are not modelled (serial robot, umv_lab/robot/params.py): no term
    head_contact:     {func: body_contact, params: {bodies: [head], threshold: 1.0}}                 # (b) ground collision, head only
    ang_vel_limit:    {func: base_ang_vel_limit, params: {limit: 10.0}, enabled: false}              # (b) orientation rate, on after 5000 it; limit not in the paper
    # (c) motor effort limit: the PD command beyond 2x the joint's stall torque (current-limited, at rest). The
    # check's open-loop jumps reach 1.16x (standing) and 1.36x (1 m table), the open-loop kip up 1.72x. Against
    # the speed-dependent envelope (reference: envelope) any push at full speed breaks any ratio. docs/paper_deviations.md
    motor_effort:     {func: motor_effort_limit, params: {ratio: 2.0, reference: stall}}
    # (d) high contact velocity, read as a wheel impact-force limit, on after 6000 it. 3500 N: a passive flat
    # drop gave 2170 N from 0.5 m and 2860 N from 1.0 m (~1.6 m extrapolated), so 1 m tables stay feasible.
    wheel_impact:     {func: wheel_contact_force_limit, params: {threshold: 3500.0}, enabled: false}

  events:                       # Table S8, column "Waypoint Following"
    ring_world:                 # S8(E) obstacles; must run before the robot placement
      func: reset_ring_world
      mode: reset
      params:
        rings: 2                # platform, inner ring, gap, outer ring (S5)
        num_levels: 10          # terrain levels (not in the paper)
        init_level: 0           # "the robot begins on flat ground"
        max_height: 1.0         # table height U[0, 1.0], scaled by the level
        height_jitter: 0.5      # +- half a level step
        height_scale: [1.0, 1.0]  # both rings at the level's height
        platform_half: [1.0, 2.0]  # platform size randomised (S5); range not in the paper
        platform_height: [0.0, 0.0]  # the platform is the ground inside the inner ring
        width: [1.0, 3.0]       # table width U[1, 3]
        gap: [0.0, 1.0]         # gap length U[0, 1]
        gap_by_level: false
        flat_ratio: 0.1         # flat ratio 0.1: read as the fraction of flat resets
    reset_state:
      func: reset_robot_state
      mode: reset
      params:                   # S8(B, C), wheels on the platform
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
  experiment_name: jump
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
    class_name: umv_lab.rl.fast_ppo:FastPPO   # rsl-rl PPO, sync-free update (same maths: tests/test_fast_ppo.py)
    cuda_graph_update: true     # on CUDA, replay each mini-batch step as a CUDA graph (rl/graph_update.py; docs/benchmarks.md)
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
