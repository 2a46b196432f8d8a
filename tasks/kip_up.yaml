# Kip up pi_ku: pose reaching from lying upside down on the head to standing upright on the wheels (paper: Table 1
# row 8; S5; Tables S1, S2, S4, S8, S9, S10, S11, S12, column "Pose Reaching"; Fig. S3(B): the triangle-mesh head).
# Readings of ambiguous rows, thresholds and the success definition: docs/kip_tasks.md.
name: kip_up
formulation: pose               # PD gains and action scales of Table S2, column "Pose Reaching" (head/neck scale 1.5)
description: From lying upside down on the head, kip up to stand on both wheels once the stunt trigger fires.
defaults:
  curriculum: kip               # curricula/kip.yaml: Table S10 pose column + Table S4 footnote 1

sim:
  robot_version: locked
  head: mesh                    # Fig. S3(B2): triangle-mesh (roll-cage) head, no neck collider
  num_obstacles: 0
  nconmax: 96                   # contacts per world: the cage head's 9 convex parts overflow the default 32
  njmax: 320                    # constraint rows per world for those contacts

env:
  num_envs: 4096                # Table S11
  episode_length_s: 5.0         # not in the paper: the trigger at <= 2 s, then >= 3 s to kip up and stand
  compile: auto

  actions:
    joints:
      func: joint_setpoints     # Table S1(D); scales of Table S2(A), pose column: 1, 15, 1.5, 1.5
      params: {joints: [q_s, q_w, q_h, q_n]}

  commands:
    stunt:                      # Table S1(B) c_stunt: 0, then 1 from a trigger time drawn per episode (not in the paper)
      func: stunt_trigger
      params: {trigger_s: [0.2, 2.0]}

  observations:
    actor:                      # Table S1(A) common + (B) pose reaching (c_stunt), with the S1 noise column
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
        stunt_command:    {func: generated_command, params: {command: stunt}}                        # S1(B) c_stunt
    critic:                     # asymmetric critic: the actor's terms noise-free + S1(C) v_bike
      enable_noise: false
      include: [actor]
      terms:
        base_lin_vel:     {func: base_lin_vel}

  rewards:                      # Table S4; weights multiply value * dt (Isaac Lab convention)
    # (A) upside down, while the trigger is off. Contact thresholds eps1, eps2 [N] (not in the paper).
    upside_down_contacts: {func: upside_down_contacts, weight: 0.1, params: {head_threshold: 5.0, wheel_threshold: 5.0, active: before}}
    upside_down_orientation: {func: base_gravity_z, weight: 0.1, params: {sign: 1.0, active: before}}   # "|g_z|" read as +g_z
    # (B) upright, once the trigger is on. eps3, eps4 [N]; eps5 [N]: "high" head contact, ~0.4 of the weight
    upright_contacts: {func: upright_contacts, weight: 5.0, params: {head_threshold: 5.0, wheel_threshold: 5.0, active: after}}
    upright_orientation: {func: base_gravity_z, weight: 1.0, params: {sign: -1.0, active: after}}       # "-|g_z|" read as -g_z
    upright_head_orientation: {func: head_gravity_z, weight: 0.25, params: {sign: -1.0, active: after}} # "-|g_head,z|" as -g_head,z
    upright_contact_penalty: {func: head_contact_above, weight: -3.0, params: {threshold: 100.0, active: after}}
    lin_vel_zero:     {func: lin_vel_x_zero_exp, weight: 2.0, params: {active: after}}                 # exp(-|v_x|)
    heading_zero:     {func: yaw_rate_zero_exp, weight: 2.0, params: {active: after}}                  # exp(-|omega_z|)
    # (C) style, always
    head_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_h, sigma: 0.5}}      # "|q_h - 0|" read as exp(-|q_h| / sigma^2)
    neck_near_zero:   {func: joint_near_zero_exp, weight: 1.0, params: {joint: q_n, sigma: 0.5}}
    # (D) regularisation; footnote 1: the first six start at -1e-12 and take the table's weight after 2000 it
    action_rate_s:    {func: action_rate_l1, weight: -1.0e-12, params: {joints: [q_s]}}               # -1e-4
    action_rate_w:    {func: action_rate_l1, weight: -1.0e-12, params: {joints: [q_w]}}               # -1e-8
    action_rate_h:    {func: action_rate_l1, weight: -1.0e-12, params: {joints: [q_h]}}               # -1e-4
    action_rate_n:    {func: action_rate_l1, weight: -1.0e-12, params: {joints: [q_n]}}               # -1e-4
    joint_torques:    {func: joint_torques_l1, weight: -1.0e-12}                                      # -1e-4
    joint_vel:        {func: joint_vel_l1, weight: -1.0e-12, params: {joints: [q_s, q_w, q_h, q_n]}}  # -1e-4, actuated joints
    head_upper_limit: {func: joint_limit_excess, weight: -1.0, params: {joint: q_h, side: upper, scale: 0.05}}
    head_lower_limit: {func: joint_limit_excess, weight: -1.0, params: {joint: q_h, side: lower, scale: 0.03}}
    neck_upper_limit: {func: joint_limit_excess, weight: -1.0, params: {joint: q_n, side: upper, scale: 0.05}}
    neck_lower_limit: {func: joint_limit_excess, weight: -1.0, params: {joint: q_n, side: lower, scale: 0.03}}
    # q_r, q_l (fin) limit rows: the fins are not modelled (serial robot, umv_lab/robot/params.py): no term

  terminations:                 # Table S9, column "Pose Reaching"; Table S10 schedules in curricula/kip.yaml
    time_out:         {func: time_out, time_out: true}
    steer_pos_limit:  {func: joint_pos_limit, params: {joint: q_s, margin: 0.05}, enabled: false}     # (a) after 1000 it
    steer_vel_limit:  {func: joint_vel_limit, params: {joint: q_s}}                                  # (a)
    wheel_vel_limit:  {func: joint_vel_limit, params: {joint: q_w}}                                  # (a) 77 rad/s
    neck_pos_limit:   {func: joint_pos_limit, params: {joint: q_n, margin: 0.05}, enabled: false}    # (a) after 1000 it
    head_pos_limit:   {func: joint_pos_limit, params: {joint: q_h, margin: 0.05}, enabled: false}    # (a) after 1000 it
    # (a) fin joints position limit: not modelled, no term
    base_contact:     {func: body_contact, params: {bodies: [bike], threshold: 1.0}}                 # (b) base & neck (no neck collider)
    ang_vel_limit:    {func: base_ang_vel_limit, params: {limit: 20.0}}                              # (b) limit not in the paper
    roll_limit:       {func: base_roll_limit, params: {limit: 1.0}}                                  # (b) inverted roll, |g_y| > sin 1 rad
    motor_effort:     {func: motor_effort_limit, params: {ratio: 2.0, reference: stall}, enabled: false}               # (c) ramp 5500-6500 it
    motor_velocity:   {func: motor_velocity_limit, params: {ratio: 1.0}, enabled: false}             # (c) ramp 4000-5000 it
    head_neck_torque: {func: joint_torque_limit, params: {joints: [q_h, q_n], ratio: 1.25}, enabled: false}  # (c) ramp 6500-7500 it
    wheel_impact:     {func: wheel_contact_force_limit, params: {threshold: 3500.0}}                 # (d) high contact velocity, as jump

  events:                       # Table S8, column "Pose Reaching"
    reset_state:                # S8(B, C): fixed inverted, tucked pose (all joints 0) resting on the head; q_s in U[-0.5, 0.5]
      func: reset_robot_state
      mode: reset
      params:
        # Our root is the rear axle, the paper's base evidently the head's IMU frame: its z 0.15 is the head centre
        # over the ground (ours: 0.145 m). z is the root's offset above its wheels-down height 0.15: root z 0.66,
        # the cage's lowest point 1 cm above the ground. Pitch 0, not -pi/6: in our frame -pi/6 (and +pi/6) roll
        # onto head + front wheel, pitch 0 rests on the head alone (docs/kip_tasks.md, measured).
        z: [0.51, 0.51]
        roll: [3.14159265, 3.14159265]
        pitch: [0.0, 0.0]
        joint_pos: {q_s: [-0.5, 0.5]}
    friction:         {func: randomize_friction, mode: reset, params: {range: [0.6, 1.6]}}           # S8(A)
    added_mass:       {func: randomize_mass, mode: reset, params: {scale: [0.9, 1.1]}}               # S8(A); no CoM row
    motor_strength:   {func: randomize_motor_strength, mode: reset, params: {scale: [0.85, 1.05]}}   # S8(A)
    action_delay:     {func: randomize_action_delay, mode: reset, params: {steps: [0, 1]}}           # S8(A)
    pd_gains:         {func: randomize_pd_gains, mode: reset, params: {scale: [0.85, 1.15]}}         # S8(A)
    joint_friction:   {func: randomize_joint_friction, mode: reset, params: {range: [0.0, 0.04]}}    # S8(A)
    push:                       # S8(D); the interval is not in the paper (a push in most 5 s episodes)
      func: push_robot
      mode: interval
      interval_s: [2.0, 5.0]
      params: {lin_vel_x: [-0.7, 0.7], lin_vel_y: [-0.1, 0.1], lin_vel_z: [-0.1, 0.1]}

agent:                          # Tables S11, S12 (pose reaching)
  seed: 42
  num_steps_per_env: 24
  max_iterations: 30000
  save_interval: 100
  experiment_name: kip_up
  obs_groups: {actor: [actor], critic: [critic]}
  actor:
    class_name: MLPModel
    hidden_dims: [256, 128, 64, 32, 16]
    activation: elu
    obs_normalization: true
    distribution_cfg: {class_name: GaussianDistribution, init_std: 1.0, std_type: scalar}
  critic:
    class_name: MLPModel
    hidden_dims: [256, 128, 64, 32, 16]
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
    learning_rate: 1.0e-3
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
