# Flip onto a table (paper: Fig. S2 F-H, Section S4 "flip-on-table"): the flip task with a table whose near edge
# lies 25 cm behind the rear axle's landing point; the reference lands on its top. The table height is the
# generator's (env.commands.phase.params.generator.table_height=0.5 for the Fig. S2(F) training sweep); the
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
        generator: {name: flip, speed: 2.0, flight_s: 0.6, table_height: 0.4}
  events:
    table:                      # the reference's table (RSI reads no terrain, so the order does not matter)
      func: reference_table
      mode: reset
      params: {box: 0}

agent:
  experiment_name: flip_table
