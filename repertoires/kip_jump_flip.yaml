# Kip, jump & flip (paper: Table 1 row 21, pi_ku, pi_j, pi_f, pi_kd: 0.97 on hardware, more than 20 consecutive
# loops; Orchestrator and Fig. 8(B)). Idle upside down until the kip-up button; 0.8 s after the kip up, pi_j follows
# WP1-WP5 (the active waypoint moves on within 1.5 m), jumping onto and off the table on the way; at WP5 the flip is
# armed and fires once the body yaw is within 0.2 rad of parallel to the table; 0.8 s after the flip: back to WP1
# (a loop), or the kip down if its button is pending (0.8 s later: idle), or drive if the drive button is pending.
# The safety button hands over to drive from any node. The hardware layout is not published: ours is a stand-in.
name: kip_jump_flip
row: 21
title: Kip, Jump & Flip
paper: Table 1 row 21; Orchestrator, Fig. 8(A, B); Figs. 2, 4
hardware: 0.97 (Table 1), > 20 consecutive loops (Movie S2)
robot: {version: locked, head: mesh}
policies:
  kip_up:   {file: export/kip_up.onnx, task: kip_up, symbol: pi_ku}
  jump:     {file: export/jump.onnx, task: jump, symbol: pi_j}
  flip:     {file: export/flip_from_drive.onnx, task: flip, symbol: pi_f}   # from a riding pose (docs/imitation_tasks.md)
  kip_down: {file: export/kip_down.onnx, task: kip_down, symbol: pi_kd}
  drive:    {file: export/drive.onnx, task: drive, symbol: pi_d}
world:
  boxes:
    table: {center: [4.0, 0.0], size: [2.0, 2.0], height: 0.75}
  waypoints:
    loop: [[-0.5, 1.5], [4.0, 0.0], [8.0, 0.5], [9.0, 4.0], [5.0, 4.5]]   # WP1-WP5; WP2 on the table
  start: {pose: [-2.5, 0.0, 0.5], random: {x: [-0.2, 0.2], y: [-0.2, 0.2], yaw: [-0.2, 0.2]}, state: kip_up}
nodes:
  idle:     {policy: kip_up, commands: {stunt: {value: [0.0]}}}
  kip_up:   {policy: kip_up, commands: {stunt: {value: [1.0]}}}
  jump:     {policy: jump, commands: {goal: {waypoints: {list: loop}}}}
  flip:     {policy: flip, commands: {phase: {phase: {}}}}
  kip_down: {policy: kip_down, commands: {stunt: {value: [1.0]}}}
  drive:    {policy: drive, commands: {twist: {value: [0.0, 0.0]}}}
edges:
  - {from: idle, to: kip_up, when: {trigger: kip_up}}
  - {from: kip_up, to: jump, when: {timer: 0.8}, then: {restart_waypoints: [loop]}}
  - from: jump
    to: flip
    when:
      waypoint_reached: {list: loop, index: last, tolerance: 1.5}
      yaw_aligned: {target: table, tolerance: 0.2, symmetric: true}
  - {from: flip, to: kip_down, when: {phase_done: {}, timer: 0.8, trigger: kip_down}, then: {count: loops}}
  - {from: flip, to: drive, when: {phase_done: {}, timer: 0.8, trigger: drive}, then: {count: loops}}
  - {from: flip, to: jump, when: {phase_done: {}, timer: 0.8}, then: {restart_waypoints: [loop], count: loops}}
  - {from: kip_down, to: idle, when: {timer: 0.8}}
triggers:
  kip_up:   {at: [0.5]}
  kip_down: {at: [590.0]}
  drive:    {}
  safety:   {}
safety: {trigger: safety, to: drive}
run: {seconds: 600.0}
success: {counter: {name: loops, at_least: 20}}
