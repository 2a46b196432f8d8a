# Curriculum of the waypoint-following jump tasks (jump, multi_jump).
# Terrain: ring height (multi_jump: also the gap) rises after an episode that ends at or near the goal, falls
# otherwise ("Curriculum Learning"). "Near": within 1.0 m of the goal (the paper gives no radius).
terrain_levels:
  func: terrain_levels
  # Down only when the episode ended short of half the goal's distance (Rudin et al.'s rule); a flat world
  # (10 % of resets) keeps the level. docs/paper_deviations.md
  params: {command: goal, radius: 1.0, demote_fraction: 0.5, hold_flat: true}

# Table S10, column "Waypoint Following": termination terms switched on by iteration.
steer_pos_limit:                # joint position limits after 5000 iter.
  func: termination_after
  params: {term: steer_pos_limit, after_iteration: 5000}
neck_pos_limit:
  func: termination_after
  params: {term: neck_pos_limit, after_iteration: 5000}
head_pos_limit:
  func: termination_after
  params: {term: head_pos_limit, after_iteration: 5000}
ang_vel_limit:                  # orientation rate limit after 5000 iter.
  func: termination_after
  params: {term: ang_vel_limit, after_iteration: 5000}
wheel_impact:                   # high contact velocity limit after 6000 iter.
  func: termination_after
  params: {term: wheel_impact, after_iteration: 6000}

# Table S3 footnotes: reward weights switched by iteration.
action_rate_w:                  # footnote 3: -1e-7 -> -1e-5 after 5000 iter.
  func: reward_weight_after
  params: {term: action_rate_w, weight: -1.0e-5, after_iteration: 5000}
action_rate_h:                  # footnote 4: applied after 5000 iter.
  func: reward_weight_after
  params: {term: action_rate_h, weight: -1.0e-4, after_iteration: 5000}
action_rate_n:
  func: reward_weight_after
  params: {term: action_rate_n, weight: -1.0e-4, after_iteration: 5000}
joint_torques:
  func: reward_weight_after
  params: {term: joint_torques, weight: -1.0e-4, after_iteration: 5000}
