# Autonomous wheelie & lateral jump (paper: Table 1 row 22, pi_aw, pi_lj and pi_j, 0.93 on hardware; Results,
# Orchestrated Acrobatic Stunts; Fig. 3(A); Training Policies with the Yoll Joint). "An autonomous wheelie policy pi_aw
# drives the robot to a waypoint and aligns it with the table. An imitated lateral jump policy pi_lj is then triggered,
# followed by a wheelie realignment pi_aw [...] and finally a waypoint-following jump-down policy pi_j."
# Bail-out (S3, Yoll policies): "if we notice that the robot is going to fail or fall, we trigger a transition and
# switch to a policy that would stabilize the robot first, before proceeding with the stunt": here the button, and
# beyond the paper a state guard (about to fall), switch to a stabilising wheelie; the interrupted node resumes once
# the roll is back in range. The lateral jump hops onto a table on the robot's left, 0.35 m from its centre line
# (umv_lab/motion/lateral.py); the layout is a stand-in of ours.
name: autonomous_wheelie_lateral_jump
row: 22
title: Autonomous Wheelie & Lateral Jump
paper: Table 1 row 22; Results (Orchestrated Acrobatic Stunts), Fig. 3(A); Training Policies with the Yoll Joint
hardware: 0.93 (Table 1)
robot: {version: yoll, head: box}
policies:
  wheelie: {file: export/autonomous_wheelie.onnx, task: autonomous_wheelie, symbol: pi_aw}
  lateral: {file: export/lateral_jump.onnx, task: lateral_jump, symbol: pi_lj}
  jump:    {file: export/jump_yoll.onnx, task: jump_yoll, symbol: pi_j}
world:
  boxes:
    table: {center: [3.5, 1.0], size: [5.0, 1.3], height: 0.3}   # near edge 0.35 m left of the line y = 0
  waypoints:
    approach: [[1.0, 0.0]]                  # beside the near edge, heading +x
    on_table: [[3.5, 0.9]]                  # wheelie along the table top
    down:     [[7.0, 0.9], [9.0, 0.9]]      # off the far end, on the ground
  start: {pose: [-2.5, 0.0, 0.0], random: {x: [-0.2, 0.2], y: [-0.2, 0.2], yaw: [-0.2, 0.2]}, state: wheelie}
nodes:
  wheelie:   {policy: wheelie, commands: {goal: {waypoints: {list: approach, tolerance: 0.3}}}}
  lateral:   {policy: lateral, commands: {phase: {phase: {}}}}
  realign:   {policy: wheelie, commands: {goal: {waypoints: {list: on_table, tolerance: 0.3}}}}
  jump_down: {policy: jump, commands: {goal: {waypoints: {list: down}}}}
  stabilise: {policy: wheelie, commands: {goal: {waypoints: {list: on_table, tolerance: 0.3}}}}
edges:
  - from: wheelie
    to: lateral
    when: {waypoint_reached: {list: approach, tolerance: 0.3}, yaw_aligned: {target: table, tolerance: 0.2}}
  - {from: lateral, to: realign, when: {phase_done: {}, timer: 0.8}}
  - {from: realign, to: jump_down, when: {waypoint_reached: {list: on_table, tolerance: 0.3}}}
triggers:
  bail: {}
bail_out:
  trigger: bail
  when: {about_to_fall: {}}
  from: [wheelie, realign]
  to: stabilise
  resume: {timer: 1.0, not: {about_to_fall: {max_roll: 0.3, max_roll_rate: 1.5}}}
run: {seconds: 30.0}
success: {dwell: {node: jump_down, seconds: 1.0, when: {waypoint_reached: {list: down, index: last}, wheels_down: {}}}}
