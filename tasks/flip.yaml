# Front flip pi_f: motion imitation of a flip reference with RSI and IMI (paper: Table 1 row 14; Tables S1, S2,
# S7, S8, S9, S10, S11, S12, column "Motion Imitation"). Readings of the rows and every choice: docs/imitation_tasks.md.
name: flip
formulation: imitation          # PD gains and action scales of Table S2, column "Motion Imitation"
description: Imitate a front-flip reference (phase clock, RSI), then stand still on both wheels.
defaults:
  curriculum: imitation         # curricula/imitation.yaml: Table S7 footnote 1 + Table S10 imitation column

sim:
  robot_version: locked
  head: box
  num_obstacles: 0

env:
  num_envs: 4096                # Table S11
  episode_length_s: 4.0         # not in the paper: the 2.2 s reference, then 1.8 s of post-imitation rewards (S7 B)
  compile: auto

  actions:
    joints:
      func: joint_setpoints     # Table S1(D); scales of Table S2(A), imitation column: 1, 15, 0.1, 0.1, but
      # head and neck at 1.0 rad (a deviation: at 0.1 the push takes ~20-45 action units and no CPU run found it
      # in 400 iterations; at 1.0 a CPU run flips from iteration ~220: docs/imitation_tasks.md, docs/paper_deviations.md)
      params: {joints: [q_s, q_w, q_h, q_n], scales: {q_h: 1.0, q_n: 1.0}}

  commands:
    phase:                      # Table S1(B) phase clock phi over the reference; `umv imi` replaces it each round
      func: reference_phase
      params:
        # the open-loop probe's flip, inside this task's limits (capability/flip.py): what checkpoints/flip_gpu was
        # trained on. The paper's kind of start, the keyframe flip (motion/flip.py), which no CPU run learned from:
        # reference=null generator="{name: flip, speed: 2.0, flight_s: 0.6, table_height: 0.0}" (docs/imitation_tasks.md)
        reference: assets/references/flip_open_loop.npz
        generator: null

  observations:
    actor:                      # Table S1(A) common + (B) imitation (phi), with the S1 noise column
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
        phase:            {func: generated_command, params: {command: phase}}                        # S1(B) phi
    critic:                     # asymmetric critic: the actor's terms noise-free + S1(C) v_bike
      enable_noise: false
      include: [actor]
      terms:
        base_lin_vel:     {func: base_lin_vel}
        # not in S1(C): the base's position and orientation error against the reference, so that the value sees a
        # drift towards the deviation terminations (flip 0.24 -> 0.55 of 500 with every term on, beside 0.28
        # without it, 375 CPU iterations each: docs/imitation_tasks.md "The critic sees the reference error")
        reference_error:  {func: reference_error}
        # not in S1(C): the Table S8(A) CoM offsets drawn at reset, 3 per link (the head's lateral one yaws the flip off
        # the reference's line; with it 0.60 -> 0.71 of 500 in 132 CPU iterations, the run without it 0.60:
        # docs/imitation_tasks.md "The leash is the head's CoM offset")
        com_offset:       {func: com_offset, params: {bodies: [bike, neck, head, fork, front_wheel, rear_wheel]}}

  rewards:                      # Table S7; weights multiply value * dt (Isaac Lab convention)
    # (A) imitation, while phi < 1. "exp(||p - p_ref||^2)" read with the minus sign; sigma 1 as printed (no sigma)
    ref_position:     {func: reference_position_exp, weight: 4.0, params: {sigma: 1.0}}
    ref_orientation:  {func: reference_orientation_exp, weight: 20.0, params: {sigma: 1.0}}
    ref_joint_pos:    {func: reference_joint_pos_exp, weight: 1.0, params: {joints: [q_h, q_n, q_s], sigma: 1.0}}  # q_w: a wheel angle, not tracked
    # (B) post-imitation, once phi = 1
    default_joint_pos: {func: default_joint_pos_exp, weight: 1.0, params: {joints: [q_h, q_n, q_s], alpha: 1.0}}  # "body joints"; alpha_pd 1 (not in the paper)
    jitter:           {func: joint_jitter, weight: -1.0e-4, params: {joints: [q_h, q_n, q_s]}}       # not the wheels' spin
    velocity:         {func: base_lin_vel_l2, weight: -3.0}
    # (C) regularization; footnote 1 (and q_w's "*", read as the same footnote): weight 0 until the first
    # completed reference (curricula/imitation.yaml)
    action_rate_s:    {func: action_rate_l1, weight: -1.0e-4, params: {joints: [q_s]}}
    action_rate_w:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_w]}}                    # *: -1e-5
    action_rate_h:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_h]}}                    # 1: -1e-4
    action_rate_n:    {func: action_rate_l1, weight: 0.0, params: {joints: [q_n]}}                    # 1: -1e-4
    joint_torques:    {func: joint_torques_l1, weight: 0.0}                                           # 1: -1e-5
    steer_vel:        {func: joint_vel_l1, weight: -1.0e-3, params: {joints: [q_s]}}
    head_neck_vel:    {func: joint_vel_l1, weight: -1.0e-2, params: {joints: [q_h, q_n]}}             # |q_h_dot| + |q_n_dot| (paper: mu_dot)
    contact_forces:   {func: contact_force_above, weight: -1.0e-5, params: {bodies: [front_wheel, rear_wheel], threshold: 350.0}}
    # I(q outside its range); margin -0.02: a joint resting on its soft stop sinks up to 0.01 rad past it (measured)
    head_limits:      {func: joint_out_of_limits, weight: -1.0, params: {joint: q_h, margin: -0.02}}
    neck_limits:      {func: joint_out_of_limits, weight: -1.0, params: {joint: q_n, margin: -0.02}}
    # not in S7: after the reference the (B) set pays less than nothing, and a policy learnt to end its episodes by
    # pressing the neck into its stop past the effort limit; these two make an ending cost (no evaluated episode ends
    # on motor_effort with them: docs/imitation_tasks.md "Ending the episode paid")
    motor_effort_excess: {func: motor_effort_excess, weight: -1.0, params: {ratio: 1.0, reference: stall}}
    termination:      {func: is_terminated, weight: -500.0}

  terminations:                 # Table S9, column "Motion Imitation"; Table S10 switches in curricula/imitation.yaml
    time_out:         {func: time_out, time_out: true}
    steer_pos_limit:  {func: joint_pos_limit, params: {joint: q_s, margin: 0.05}}                    # (a)
    steer_vel_limit:  {func: joint_vel_limit, params: {joint: q_s}}                                  # (a)
    wheel_vel_limit:  {func: joint_vel_limit, params: {joint: q_w}}                                  # (a) 77 rad/s
    neck_pos_limit:   {func: joint_pos_limit, params: {joint: q_n, margin: 0.05}}                    # (a)
    head_pos_limit:   {func: joint_pos_limit, params: {joint: q_h, margin: 0.05}}                    # (a)
    body_contact:     {func: body_contact, params: {bodies: [bike, head], threshold: 1.0}}           # (b) base, head & neck (no neck collider)
    motor_effort:     {func: motor_effort_limit, params: {ratio: 2.0, reference: stall}, enabled: false}  # (c) after 1000 it; 2x as jump
    joint_power:      {func: mechanical_power_limit, params: {limit: 5000.0}, enabled: false}        # (c) after 5000 it; 5 kW not in the paper
    wheel_impact:     {func: wheel_contact_force_limit, params: {threshold: 3500.0}, enabled: false}  # (d) after 5000 it; as jump
    # (d) while phi < 1, as mjlab's motion tracking: the height only (bad_ref_pos_z_only, 0.25 m) and the tilt only
    # (bad_ref_ori compares projected gravity), 1 rad. The actor sees neither its position nor its heading (S1):
    # 3-D at 0.5 m ended flips that land 0.5 m to the side (0.75 of 500 against 0.98 without it), and every
    # orientation ending of the kept flip was a heading drift after landing with < 0.4 rad of tilt
    # (docs/imitation_tasks.md "What the leash measures")
    ref_position:     {func: reference_position_deviation, params: {limit: 0.25, axes: [z]}}
    ref_orientation:  {func: reference_orientation_deviation, params: {limit: 1.0, measure: tilt}}

  events:                       # Table S8, column "Motion Imitation"
    friction:         {func: randomize_friction, mode: reset, params: {range: [0.6, 1.6]}}           # S8(A)
    added_mass:       {func: randomize_mass, mode: reset, params: {scale: [0.9, 1.1]}}               # S8(A)
    added_com:        {func: randomize_com, mode: reset, params: {offset: [-0.02, 0.02]}}            # S8(A)
    motor_strength:   {func: randomize_motor_strength, mode: reset, params: {scale: [0.85, 1.05]}}   # S8(A)
    action_delay:     {func: randomize_action_delay, mode: reset, params: {steps: [0, 1]}}           # S8(A)
    pd_gains:         {func: randomize_pd_gains, mode: reset, params: {scale: [0.85, 1.15]}}         # S8(A)
    joint_friction:   {func: randomize_joint_friction, mode: reset, params: {range: [0.0, 0.04]}}    # S8(A)
    rsi:                        # S8(F) + (B, C) "+ ref."; after the CoM randomisation
      func: reference_state_init
      mode: reset
      params:
        absolute_ratio: 0.5     # S8(F) absolute initialization ratio
        phase_range: [-0.9, 0.9]  # S8(F) as printed, read as |U[-0.9, 0.9]| = U[0, 0.9]
        base:
          x: [-0.02, 0.02]
          y: [-0.02, 0.02]
          z: [0.0, 0.02]
          roll: [-0.1, 0.1]
          pitch: [-0.05, 0.05]
          yaw: [-0.1, 0.1]
          lin_vel_x: [-0.1, 0.1]
          lin_vel_y: [-0.1, 0.1]
          lin_vel_z: [-0.1, 0.1]
          ang_vel_x: [-0.1, 0.1]
          ang_vel_y: [-0.05, 0.05]
          ang_vel_z: [-0.1, 0.1]
        joint_pos_absolute: {q_n: [0.05, 0.2], q_h: [-0.2, -0.05], q_s: [-0.1, 0.1]}   # S8(C) "from scratch"
        joint_pos_noise: {q_n: [-0.1, 0.1], q_h: [-0.1, 0.1], q_s: [-0.1, 0.1]}        # S8(C) "+ ref."
        joint_vel_noise: {q_n: [-0.1, 0.1], q_h: [-0.1, 0.1], q_s: [-0.1, 0.1]}
    push:                       # S8(D); the interval is not in the paper
      func: push_robot
      mode: interval
      interval_s: [2.0, 4.0]
      params: {lin_vel_x: [-0.1, 0.1], lin_vel_y: [-0.1, 0.1], lin_vel_z: [-0.1, 0.1]}

agent:                          # Tables S11, S12 (motion imitation)
  seed: 42
  num_steps_per_env: 24
  max_iterations: 15000
  save_interval: 100
  experiment_name: flip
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
    entropy_coef: 0.0025
    num_learning_epochs: 5
    num_mini_batches: 4
    learning_rate: 1.0e-3
    schedule: adaptive
    gamma: 0.99
    lam: 0.95
    desired_kl: 0.01
    max_grad_norm: 1.0
