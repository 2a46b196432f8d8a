# Reward-weight curriculum of Table S5: heading (yaw-rate) tracking is applied after 2000 iterations.
heading_tracking:
  func: reward_weight_after
  params: {term: track_yaw_rate, weight: 1.5, after_iteration: 2000}
