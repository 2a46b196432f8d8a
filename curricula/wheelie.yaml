# Curriculum of the steerable wheelie (pi_sw): as the drive's (Table S5), yaw-rate tracking takes its full weight
# after 2000 iterations; before, 0.5 (not 0 as drive's: turning is how a rolling wheelie balances its roll).
heading_tracking:
  func: reward_weight_after
  params: {term: track_yaw_rate, weight: 1.5, after_iteration: 2000}
