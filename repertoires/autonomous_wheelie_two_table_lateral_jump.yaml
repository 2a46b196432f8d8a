# Autonomous wheelie & two-table lateral jump (paper: Table 1 row 24, pi_aw, pi_lj and pi_j, 0.67 on hardware; Results,
# Orchestrated Acrobatic Stunts: "first wheelies towards a table, jumps sideways on top of one table, balances on one
# wheel, jumps sideways on top of another table, and then wheelies down"; Movie S3). Row 22 with a second table left
# of the first; the second lateral jump starts from the first table's top.
name: autonomous_wheelie_two_table_lateral_jump
row: 24
title: Aut. Wheelie & Two Table Lat. Jump
paper: Table 1 row 24; Results (Orchestrated Acrobatic Stunts), Movie S3
hardware: 0.67 (Table 1)
robot: {version: yoll, head: box}
policies:
  wheelie: {file: export/autonomous_wheelie.onnx, task: autonomous_wheelie, symbol: pi_aw}
  lateral: {file: export/lateral_jump.onnx, task: lateral_jump, symbol: pi_lj}
  jump:    {file: export/jump_yoll.onnx, task: jump_yoll, symbol: pi_j}
world:
  boxes:
    table_1: {center: [3.5, 1.0], size: [5.0, 1.3], height: 0.3}   # near edge 0.35 m left of y = 0
    table_2: {center: [3.5, 2.3], size: [5.0, 1.3], height: 0.6}   # near edge 0.35 m left of y = 1.3 (on table_1)
  waypoints:
    approach: [[1.0, 0.0]]
    align_1:  [[2.5, 1.3]]                  # on table_1, 0.35 m from table_2's near edge
    on_top:   [[4.5, 2.2]]
    down:     [[7.0, 2.2], [9.0, 2.2]]
  start: {pose: [-2.5, 0.0, 0.0], random: {x: [-0.2, 0.2], y: [-0.2, 0.2], yaw: [-0.2, 0.2]}, state: wheelie}
nodes:
  wheelie:   {policy: wheelie, commands: {goal: {waypoints: {list: approach, tolerance: 0.3}}}}
  lateral_1: {policy: lateral, commands: {phase: {phase: {}}}}
  realign_1: {policy: wheelie, commands: {goal: {waypoints: {list: align_1, tolerance: 0.3}}}}
  lateral_2: {policy: lateral, commands: {phase: {phase: {}}}}
  realign_2: {policy: wheelie, commands: {goal: {waypoints: {list: on_top, tolerance: 0.3}}}}
  jump_down: {policy: jump, commands: {goal: {waypoints: {list: down}}}}
  stabilise: {policy: wheelie, commands: {goal: {waypoints: {list: on_top, tolerance: 0.3}}}}
edges:
  - from: wheelie
    to: lateral_1
    when: {waypoint_reached: {list: approach, tolerance: 0.3}, yaw_aligned: {target: table_1, tolerance: 0.2}}
  - {from: lateral_1, to: realign_1, when: {phase_done: {}, timer: 0.8}}
  - from: realign_1
    to: lateral_2
    when: {waypoint_reached: {list: align_1, tolerance: 0.3}, yaw_aligned: {target: table_2, tolerance: 0.2}}
  - {from: lateral_2, to: realign_2, when: {phase_done: {}, timer: 0.8}}
  - {from: realign_2, to: jump_down, when: {waypoint_reached: {list: on_top, tolerance: 0.3}}}
triggers:
  bail: {}
bail_out:
  trigger: bail
  when: {about_to_fall: {}}
  from: [wheelie, realign_1, realign_2]
  to: stabilise
  resume: {timer: 1.0, not: {about_to_fall: {max_roll: 0.3, max_roll_rate: 1.5}}}
run: {seconds: 40.0}
success: {dwell: {node: jump_down, seconds: 1.0, when: {waypoint_reached: {list: down, index: last}, wheels_down: {}}}}
