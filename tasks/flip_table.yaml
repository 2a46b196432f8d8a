# Flip onto a table (paper: Fig. S2 F-H, Section S4 "flip-on-table"): the flip task with a table whose near edge
# lies 25 cm behind the rear axle's landing point; the reference lands on its top. The table height is the
# reference's (for the Fig. S2(F) training sweep, one `umv motion onto_table ... height=<h>` file per height); the
# `reference_table` event lays out the table the reference's scene names. docs/imitation_tasks.md
base: flip
name: flip_table
description: Imitate a front flip that lands on a table (40 cm by default), then stand still on it.

sim:
  num_obstacles: 1              # the table

env:
  commands:
    phase:
      params:
        # the probe's flat flip raised onto a 40 cm table from take-off (1.1 s) to landing (1.7 s):
        # `umv motion onto_table assets/references/flip_open_loop.npz height=0.4 take_off=1.1 landing=1.7 out=...`
        # (motion/retarget.py); the keyframe generator's table flip: reference=null
        # generator="{name: flip, speed: 2.0, flight_s: 0.6, table_height: 0.4}"
        reference: assets/references/flip_open_loop_table40.npz
        generator: null
  events:
    table:                      # the reference's table (RSI reads no terrain, so the order does not matter)
      func: reference_table
      mode: reset
      params: {box: 0}

agent:
  experiment_name: flip_table
