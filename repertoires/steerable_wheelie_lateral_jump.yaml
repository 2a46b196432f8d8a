# Steerable wheelie & lateral jump (paper: Table 1 row 23, pi_sw, pi_lj and pi_sw, 0.92 on hardware; Results,
# Orchestrated Acrobatic Stunts; Fig. 3(B)). "A user manually steers a blind single-wheel wheelie policy pi_sw to align
# the robot, triggers an imitated lateral jump pi_lj, realigns with pi_sw [...] and drives down using the same
# steerable wheelie policy." The user is scripted: a straight joystick along the table, the jump button pressed once
# the robot is beside the table and parallel to it. Bail-out as in row 22, to a slow steerable wheelie.
name: steerable_wheelie_lateral_jump
row: 23
title: Steerable Wheelie & Lateral Jump
paper: Table 1 row 23; Results (Orchestrated Acrobatic Stunts), Fig. 3(B); Training Policies with the Yoll Joint
hardware: 0.92 (Table 1)
robot: {version: yoll, head: box}
policies:
  wheelie: {file: export/steerable_wheelie.onnx, task: steerable_wheelie, symbol: pi_sw}
  lateral: {file: export/lateral_jump.onnx, task: lateral_jump, symbol: pi_lj}
world:
  boxes:
    table: {center: [3.5, 1.0], size: [5.0, 1.3], height: 0.3}   # near edge 0.35 m left of the line y = 0
  waypoints:
    down: [[9.0, 0.9]]                      # on the ground past the table's far end
  start: {pose: [-2.5, 0.0, 0.0], random: {y: [-0.05, 0.05], yaw: [-0.05, 0.05]}, state: wheelie}
nodes:
  wheelie:   {policy: wheelie, commands: {twist: {joystick: {script: [[0.0, 1.0, 0.0]], clock: node}}}}
  lateral:   {policy: lateral, commands: {phase: {phase: {}}}}
  on_table:  {policy: wheelie, commands: {twist: {value: [1.0, 0.0]}}, description: "realign, then drive down"}
  stabilise: {policy: wheelie, commands: {twist: {value: [0.8, 0.0]}}}
edges:
  - {from: wheelie, to: lateral, when: {trigger: jump, yaw_aligned: {target: table, tolerance: 0.2}}}
  - {from: lateral, to: on_table, when: {phase_done: {}, timer: 0.8}}
triggers:
  jump: {when: {near: {place: [1.0, 0.0], tolerance: 0.3}}}   # the user presses it beside the table
  bail: {}
bail_out:
  trigger: bail
  when: {about_to_fall: {}}
  from: [wheelie, on_table]
  to: stabilise
  resume: {timer: 1.0, not: {about_to_fall: {max_roll: 0.3, max_roll_rate: 1.5}}}
run: {seconds: 30.0}
success: {dwell: {node: on_table, seconds: 1.0, when: {near: {place: down, tolerance: 1.0}}}}
