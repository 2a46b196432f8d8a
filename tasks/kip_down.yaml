# Kip down pi_kd: pose reaching from standing upright on the wheels to lying upside down on the head (paper: Table 1
# row 9; as kip_up). The mirror reading of Table S4 (docs/kip_tasks.md): set (B) "upright" while the trigger is
# off, set (A) "upside down" once it fires, each set with its own weights; (C) and (D) as kip_up.
base: kip_up
name: kip_down
description: From standing on both wheels, kip down to lie upside down on the head once the stunt trigger fires.

env:
  rewards:
    # the goal set (A) takes the weights of the kip up's goal set (B): with Table S4's 0.1 and 0.1 a kip down was
    # worth +0.9 over standing still for the 5 s episode (`python -m umv_lab.capability.kip task=kip_down
    # audit=true`), and the first GPU run (586 it) never left its wheels (docs/kip_tasks.md, The kip down's reward)
    upside_down_contacts: {weight: 5.0, params: {active: after}}
    upside_down_orientation: {weight: 1.0, params: {active: after}}
    upright_contacts: {params: {active: before}}
    upright_orientation: {params: {active: before}}
    upright_head_orientation: {params: {active: before}}
    upright_contact_penalty: {params: {active: before}}
    lin_vel_zero: {params: {active: before}}
    heading_zero: {params: {active: before}}

  events:
    reset_state:                # "initialized upright" (Methods): wheels on the ground, tucked (joints 0), q_s in U[-0.5, 0.5]
      params: {z: [0.0, 0.0], roll: [0.0, 0.0], pitch: [0.0, 0.0]}

agent:
  experiment_name: kip_down
