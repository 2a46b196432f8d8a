# Steerable wheelie & two-table lateral jump (paper: Table 1 row 25, pi_sw, pi_lj and pi_sw, 0.67 on hardware; Results,
# Orchestrated Acrobatic Stunts; Movie S3). Row 23 with a second table left of the first: the user presses the jump
# button beside each table; the second lateral jump starts from the first table's top; pi_sw drives down at the end.
name: steerable_wheelie_two_table_lateral_jump
row: 25
title: Ste. Wheelie & Two Table Lat. Jump
paper: Table 1 row 25; Results (Orchestrated Acrobatic Stunts), Movie S3
hardware: 0.67 (Table 1)
robot: {version: yoll, head: box}
policies:
  wheelie: {file: export/steerable_wheelie.onnx, task: steerable_wheelie, symbol: pi_sw}
  lateral: {file: export/lateral_jump.onnx, task: lateral_jump, symbol: pi_lj}
world:
  boxes:
    table_1: {center: [3.5, 1.0], size: [5.0, 1.3], height: 0.3}
    table_2: {center: [3.5, 2.3], size: [5.0, 1.3], height: 0.6}
  waypoints:
    down: [[9.0, 2.2]]
  start: {pose: [-2.5, 0.0, 0.0], random: {y: [-0.05, 0.05], yaw: [-0.05, 0.05]}, state: wheelie}
nodes:
  wheelie:   {policy: wheelie, commands: {twist: {joystick: [[0.0, 1.0, 0.0]]}}}
  lateral_1: {policy: lateral, commands: {phase: {phase: {}}}}
  table_1:   {policy: wheelie, commands: {twist: {value: [1.0, 0.0]}}}
  lateral_2: {policy: lateral, commands: {phase: {phase: {}}}}
  table_2:   {policy: wheelie, commands: {twist: {value: [1.0, 0.0]}}, description: "realign, then drive down"}
  stabilise: {policy: wheelie, commands: {twist: {value: [0.8, 0.0]}}}
edges:
  - {from: wheelie, to: lateral_1, when: {trigger: jump_1, yaw_aligned: {target: table_1, tolerance: 0.2}}}
  - {from: lateral_1, to: table_1, when: {phase_done: {}, timer: 0.8}}
  - {from: table_1, to: lateral_2, when: {trigger: jump_2, yaw_aligned: {target: table_2, tolerance: 0.2}}}
  - {from: lateral_2, to: table_2, when: {phase_done: {}, timer: 0.8}}
triggers:
  jump_1: {when: {near: {place: [1.0, 0.0], tolerance: 0.3}}}
  jump_2: {when: {near: {place: [2.5, 1.3], tolerance: 0.4}}}
  bail: {}
bail_out:
  trigger: bail
  when: {about_to_fall: {}}
  from: [wheelie, table_1, table_2]
  to: stabilise
  resume: {timer: 1.0, not: {about_to_fall: {max_roll: 0.3, max_roll_rate: 1.5}}}
run: {seconds: 40.0}
success: {dwell: {node: table_2, seconds: 1.0, when: {near: {place: down, tolerance: 1.0}}}}
