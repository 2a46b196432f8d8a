# Jump & track stand (paper: Table 1 row 16, pi_j and pi_d; Section S9 and Fig. S4(A); Fig. 6(E)).
# "The jump policy is the main running policy and a joystick button can transition to a drive policy for emergency
# user takeover which allowed the robot to stand on the table." The operator's press is scripted: pressed once, the
# first time both wheels are down on the table top. Done when (issue 23): a track stand on the table for >= 5 s.
name: jump_track_stand
row: 16
title: Jump & Track Stand
paper: Table 1 row 16; Section S9, Fig. S4(A); Fig. 6(E)
hardware: "-- (no rate; the track stand on the table of Fig. 6(E))"
robot: {version: locked, head: box}
policies:
  jump:  {file: export/jump.onnx, task: jump, symbol: pi_j}
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
world:
  boxes:
    table: {center: [3.25, 0.0], size: [2.5, 2.0], height: 0.75}   # a 75 cm table (Fig. 5(B)), 2.5 m deep
  waypoints:
    course: [[3.5, 0.0], [8.0, 0.0]]   # on the table, then 3.5 m past it
  start: {pose: [0.0, 0.0, 0.0], random: {x: [-0.2, 0.2], y: [-0.2, 0.2], yaw: [-0.2, 0.2]}, state: jump}
nodes:
  jump:  {policy: jump, commands: {goal: {waypoints: {list: course}}}}
  stand: {policy: drive, commands: {twist: {value: [0.0, 0.0]}}, description: "user takeover: pi_d holds a track stand"}
edges: []
triggers:
  takeover: {when: {on_box: table}}    # the operator presses it on seeing the robot on the table
safety: {trigger: takeover, to: stand}  # Fig. S4(A): from the jump policy to the drive policy at any time
run: {seconds: 20.0}
success: {dwell: {node: stand, seconds: 5.0, when: {on_box: table}}}
