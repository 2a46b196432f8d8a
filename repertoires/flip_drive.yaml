# Flip & drive (paper: Table 1 row 17, pi_d and pi_f, 1.00 on hardware; Additional Stunts; Section S9, Fig. S4(B, C);
# Orchestrator: "To transition from a flip to driving, the robot must first be in a safe state, ensuring the flip
# succeeded rather than switching while airborne, even if the orchestrator is commanded to drive").
# A user drives straight at 2 m/s; the flip button (scripted every 8 s) interrupts driving; once the flip's reference
# has ended and in a safe state the orchestrator hands back to drive, or flips again if the button is pending.
name: flip_drive
row: 17
title: Flip & Drive
paper: Table 1 row 17; Results (Additional Stunts); Orchestrator; Section S9, Fig. S4(B, C)
hardware: 1.00 (Table 1)
robot: {version: locked, head: box}
policies:
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
  flip:  {file: export/flip_from_drive.onnx, task: flip, symbol: pi_f}   # from the drive's riding pose too (docs/imitation_tasks.md)
world:
  start: {pose: [0.0, 0.0, 0.0], random: {y: [-0.2, 0.2], yaw: [-0.1, 0.1]}, state: drive}
nodes:
  drive: {policy: drive, commands: {twist: {joystick: {script: [[0.0, 2.0, 0.0]], clock: run}}}}
  flip:  {policy: flip, commands: {phase: {phase: {}}}}
edges:
  - {from: drive, to: flip, when: {trigger: flip, speed: {min: 1.5, max: 2.5}, upright: {}}}
  # out of the flip once its reference has ended (landing at 1.7 s, phase 1 at 2.7 s) in a safe state: the paper's
  # "0.8 s after a flip" counted from node entry would hand back before this reference's take-off (1.1 s)
  - {from: flip, to: flip, when: {phase_done: {}, safe: {}, trigger: flip}, then: {count: flips}}   # successive flips
  - {from: flip, to: drive, when: {phase_done: {}, safe: {}}, then: {count: flips}}
triggers:
  flip: {every: 8.0, start: 4.0, jitter: 0.5}
  stop: {}                              # the user's safety button (not pressed in these runs)
safety: {trigger: stop, to: drive}
run: {seconds: 40.0}
success: {counter: {name: flips, at_least: 3}}
