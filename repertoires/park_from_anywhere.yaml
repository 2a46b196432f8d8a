# Park from anywhere (paper: Table 1 row 26, pi_j or pi_d; Results, "Additional Stunts"; Movie S8).
# "With a single button press, the robot autonomously plans and executes a parking maneuver into the foam pile
# from its current location by searching an occupancy grid for a collision-free path. This high-level navigation
# stack provides either waypoints to the jump policy or twist commands to the drive policy."
# This file feeds pi_d with twists (pure pursuit of the planned path); park_from_anywhere_jump.yaml feeds pi_j with
# waypoints. The paper's arena is not published: the boxes below are a stand-in of our own.
name: park_from_anywhere
row: 26
title: Park From Anywhere (drive)
paper: Table 1 row 26; Results (Additional Stunts); Movie S8
hardware: 15/15 consecutive parkings (Movie S8)
robot: {version: locked, head: box}
policies:
  drive: {file: export/drive.onnx, task: drive, symbol: pi_d}
world:
  boxes:                        # obstacles: two tables, a crate, a wall (not in the paper: our arena)
    table_a: {center: [0.0, 2.0], size: [2.0, 1.2], height: 0.75}
    table_b: {center: [-3.0, -2.5], size: [1.5, 2.0], height: 1.0}
    crate:   {center: [3.0, -2.0], size: [1.0, 1.0], height: 0.5, yaw: 0.4}
    wall:    {center: [2.5, 4.0], size: [0.3, 4.0], height: 1.0}
  regions:
    foam_pile: {center: [5.5, 5.5], size: [1.6, 1.6]}   # the parking target (drawn, not simulated: foam)
  grid: {bounds: [[-7.0, 7.0], [-7.0, 7.0]], resolution: 0.1, inflate: 0.75}
  parking: {region: foam_pile, pose: [5.5, 5.5, 0.785]}  # reached along its heading from 1 m behind
  start: {region: {x: [-6.0, 6.0], y: [-6.0, 6.0], clearance: 1.0}, state: drive}   # random poses over the free cells
nodes:
  park:   {policy: drive, commands: {twist: {pursuit: {path: true, speed: 1.2}}}}
  parked: {policy: drive, commands: {twist: {value: [0.0, 0.0]}}}   # pi_d holds a track stand in the pile
edges:
  - {from: park, to: parked, when: {in_region: foam_pile, stopped: {max_speed: 0.3}}}
run: {seconds: 40.0}
success: {dwell: {node: parked, seconds: 1.0, when: {in_region: foam_pile}}}
