# Kip & drive (paper: Table 1 row 20, pi_ku, pi_d and pi_kd, 1.00 on hardware; Results, "Kip and Drive"; Section S9,
# Fig. S4(D)). The robot starts upside down, crouched (the kip-up task's reset state). A button kips it up, 0.8 s
# later it drives (a scripted joystick: 1 m/s, then a track stand), another button kips it down, 0.8 s later it is
# idle upside down again; this repeats. Idle is pi_ku with its stunt command off (trained: hold the start pose).
name: kip_drive
row: 20
title: Kip & Drive
paper: Table 1 row 20; Results (Kip and Drive); Orchestrator (0.8 s); Section S9, Fig. S4(D)
hardware: 1.00 (Table 1)
robot: {version: locked, head: mesh}       # the kips' triangle-mesh head (Fig. S3(B)); pi_d was trained with the box head
policies:
  kip_up:   {file: export/kip_up.onnx, task: kip_up, symbol: pi_ku}
  drive:    {file: export/drive.onnx, task: drive, symbol: pi_d}
  kip_down: {file: export/kip_down.onnx, task: kip_down, symbol: pi_kd}
world:
  start: {pose: [0.0, 0.0, 0.0], random: {yaw: [-0.2, 0.2]}, state: kip_up}
nodes:
  idle:     {policy: kip_up, commands: {stunt: {value: [0.0]}}}
  kip_up:   {policy: kip_up, commands: {stunt: {value: [1.0]}}}
  drive:    {policy: drive, commands: {twist: {joystick: [[0.0, 1.0, 0.0], [5.0, 0.0, 0.0]]}}}
  kip_down: {policy: kip_down, commands: {stunt: {value: [1.0]}}}
edges:
  - {from: idle, to: kip_up, when: {trigger: kip_up}}
  - {from: kip_up, to: drive, when: {timer: 0.8}}
  - {from: drive, to: kip_down, when: {trigger: kip_down, stopped: {}}}
  - {from: kip_down, to: idle, when: {timer: 0.8}, then: {count: cycles}}
triggers:
  kip_up:   {every: 20.0, start: 0.5}
  kip_down: {every: 20.0, start: 10.0}
  stop: {}
safety: {trigger: stop, to: drive, from: [kip_up, kip_down]}
run: {seconds: 45.0}
success: {counter: {name: cycles, at_least: 2}}
