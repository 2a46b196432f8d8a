# The flip policy alone from its own start (Table 1 row 14 inside the orchestrator: not one of rows 16-26): rolling
# at 2 m/s in Table S8(C)'s crouch, the flip at once, then drive once its reference has ended in a safe state (both wheels
# down, upright, small angular velocity). A sim-to-sim check of pi_f on plain MuJoCo beside the training simulator
# (backend=newton); the full turn is read from a recording (docs/imitation_tasks.md, On the GPU).
name: flip_alone
title: Flip (alone, from its own start)
paper: Table 1 row 14 (pi_f); Table S8(C) "from scratch" joint ranges
hardware: 1.00 (Table 1 row 14)
robot: {version: locked, head: box}
policies:
  flip:  {file: export/flip.onnx, task: flip, symbol: pi_f}
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
world:
  start:
    pose: [0.0, 0.0, 0.0]
    random: {y: [-0.02, 0.02], yaw: [-0.1, 0.1]}
    state: flip
    speed: 2.0
    joint_pos: {q_n: [0.05, 0.2], q_h: [-0.2, -0.05], q_s: [-0.1, 0.1]}
nodes:
  flip:  {policy: flip, commands: {phase: {phase: {}}}}
  drive: {policy: drive, commands: {twist: {joystick: {script: [[0.0, 1.0, 0.0]], clock: run}}}}
edges:
  - {from: flip, to: drive, when: {phase_done: {}, safe: {}}, then: {count: flips}}   # the reference ended (2.7 s)
triggers:
  stop: {}                              # the user's safety button (not pressed in these runs)
safety: {trigger: stop, to: drive}
run: {seconds: 5.0}
success: {counter: {name: flips, at_least: 1}}
