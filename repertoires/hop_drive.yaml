# Hop & drive (paper: Table 1 row 19, pi_d and pi_h, 1.00 on hardware; Additional Stunts; Section S9, Fig. S4(B, C)).
# A user drives at 2 m/s (the hop was trained at 1.8-2.2 m/s: tasks/hop.yaml); the hot key (scripted every 6 s) hops;
# c_stunt drops after the guideline's length (3.55 m for the 0.4 m apex of tasks/hop.yaml) and, in a safe state,
# driving resumes.
name: hop_drive
row: 19
title: Hop & Drive
paper: Table 1 row 19; Results (Additional Stunts); Section S9, Fig. S4(B, C)
hardware: 1.00 (Table 1)
robot: {version: locked, head: box}
policies:
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
  hop:   {file: export/hop.onnx, task: hop, symbol: pi_h}
world:
  start: {pose: [0.0, 0.0, 0.0], random: {y: [-0.2, 0.2], yaw: [-0.1, 0.1]}, state: drive}
nodes:
  drive: {policy: drive, commands: {twist: {joystick: {script: [[0.0, 2.0, 0.0]], clock: run}}}}
  hop:   {policy: hop, commands: {twist: {value: [2.0, 0.0]}, guide: {trigger: {after: 0.0, distance: 3.55}}}}
edges:
  - {from: drive, to: hop, when: {trigger: hop, speed: {min: 1.6, max: 2.4}, upright: {}}}
  - {from: hop, to: drive, when: {travelled: 3.6, safe: {}}, then: {count: hops}}
triggers:
  hop: {every: 6.0, start: 4.0, jitter: 0.5}
  stop: {}
safety: {trigger: stop, to: drive}
run: {seconds: 30.0}
success: {counter: {name: hops, at_least: 3}}
