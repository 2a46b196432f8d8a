# Multi-table jump pi_mj: pi_j's setting (tasks/jump.yaml, every row identical) except the terrain: "the ring
# is replaced by two rings with a gap width that varies with terrain difficulty" (Training Details). The two
# rings also get independent heights, so the robot meets table-to-table steps (the 42 + 75 + 75 cm course).
# Only what differs from tasks/jump.yaml is written here; the rest is inherited through `base`.
base: jump
name: multi_jump
description: Reach a 2-D goal across two rings of tables whose gap grows with the level (multi-table jumps).

env:
  events:
    ring_world:
      params:
        height_scale: [0.5, 1.0]  # each ring at U[0.5, 1] x the level's height (not in the paper)
        gap: [0.0, 1.0]         # gap length within U[0, 1] ...
        gap_by_level: true      # ... growing with the level (pi_mj)

agent:
  experiment_name: multi_jump
