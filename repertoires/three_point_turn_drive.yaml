# Three-point turn & drive (paper: Table 1 row 18, pi_d and pi_tpt, 1.00 on hardware; Additional Stunts; Fig. S4(B, C)).
# A user drives slowly (the turn was trained from a slow approach, 0-0.6 m/s: tasks/three_point_turn.yaml); the hot key
# (scripted every 15 s) starts the turn; its guideline is complete after ~its length driven, then, in a safe state,
# driving resumes. 4.27 m: the trained guideline's length (the exported metadata's commands[guide].length).
name: three_point_turn_drive
row: 18
title: Three-point Turns & Drive
paper: Table 1 row 18; Results (Additional Stunts); Section S9, Fig. S4(B, C)
hardware: 1.00 (Table 1)
robot: {version: locked, head: box}
policies:
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
  turn:  {file: export/three_point_turn.onnx, task: three_point_turn, symbol: pi_tpt}
world:
  start: {pose: [0.0, 0.0, 0.0], random: {y: [-0.2, 0.2], yaw: [-0.1, 0.1]}, state: drive}
nodes:
  drive: {policy: drive, commands: {twist: {joystick: {script: [[0.0, 0.5, 0.0]], clock: run}}}}
  turn:  {policy: turn, commands: {twist: {value: [0.3, 0.0]}, guide: {trigger: {after: 0.0, distance: 4.27}}}}
edges:
  - {from: drive, to: turn, when: {trigger: turn, speed: {max: 0.8}, upright: {}}}
  - {from: turn, to: drive, when: {travelled: 4.3, safe: {}}, then: {count: turns}}
triggers:
  turn: {every: 15.0, start: 4.0, jitter: 0.5}
  stop: {}
safety: {trigger: stop, to: drive}
run: {seconds: 50.0}
success: {counter: {name: turns, at_least: 2}}
