# Park from anywhere with the jump policy (paper: Table 1 row 26, pi_j or pi_d: "This high-level navigation stack
# provides either waypoints to the jump policy or twist commands to the drive policy"). park_from_anywhere.yaml with
# the planned path fed to pi_j as waypoints 1.5 m apart (each taken over within the orchestrator's 1.5 m); the last
# is the parking pose, where pi_d takes over and stops. (`base:` merges mappings; `null` removes a key.)
base: park_from_anywhere
name: park_from_anywhere_jump
title: Park From Anywhere (jump)
policies:
  jump: {file: export/jump.onnx, task: jump, symbol: pi_j}
nodes:
  park: {policy: jump, commands: {twist: null, goal: {path_waypoints: {spacing: 1.5}}}}   # null: drop the base's twist
edges:
  - {from: park, to: parked, when: {in_region: foam_pile}}
