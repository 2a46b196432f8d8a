# The drive policy alone under a scripted joystick (Table 1 row 10 inside the orchestrator: not one of rows 16-26).
# The drive phases of the other repertoires and the demand profile of pi_d (Fig. 4's metrics): speeds up to 3 m/s,
# turns at +-0.8 rad/s, a stop into a track stand (pi_d "also holds a track stand"), then the safety button, which
# in this one-node graph changes nothing (the safety target is drive itself).
name: drive_joystick
title: Drive (scripted joystick)
paper: Table 1 row 10 (pi_d); Orchestrator (the drive and track-stand state)
hardware: 1.00 (Table 1 row 10)
robot: {version: locked, head: box}
policies:
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
world:
  start: {pose: [0.0, 0.0, 0.0], random: {x: [-0.2, 0.2], y: [-0.2, 0.2], yaw: [-3.14159, 3.14159]}, state: drive}
nodes:
  drive:
    policy: drive
    commands:
      twist:
        joystick:
          script: [[0.0, 1.0, 0.0], [3.0, 2.0, 0.4], [7.0, 3.0, 0.0], [10.0, 2.0, -0.8], [14.0, 1.0, 0.8], [18.0, 0.0, 0.0]]
          clock: run
edges: []
run: {seconds: 24.0}
success: {dwell: {node: drive, seconds: 24.0}}
