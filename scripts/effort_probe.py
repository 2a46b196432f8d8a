"""Motor-effort readings along the check's best open-loop jumps (docs/robot_check/profiles.pt): the largest
|tau_cmd| per joint against the envelope at the present speed and against the joint's stall torque.
Run: python scripts/effort_probe.py (2-core CPU: ~20 s)."""

from __future__ import annotations

import torch

from umv_lab.capability.jumps import SCENARIOS, JumpRig, widen


class EffortRecorder:
    """Wraps ``sim.step``: after each policy step keeps the largest command ratio of each joint."""

    def __init__(self, rig: JumpRig) -> None:
        self.act, self.step = rig.sim.actuator, rig.sim.step
        self.reset()
        rig.sim.step = self

    def reset(self) -> None:
        n = len(self.act.joint_names)
        self.envelope, self.stall = torch.zeros(n), torch.zeros(n)

    def __call__(self) -> None:
        self.step()
        command = self.act.tau_cmd.abs()[0]
        self.envelope = torch.maximum(self.envelope, command / self.act.tau_limit[0].clamp(min=1e-6))
        self.stall = torch.maximum(self.stall, command / self.act.stall_torque)


def main() -> None:
    profiles = torch.load("docs/robot_check/profiles.pt", weights_only=True)
    rig = JumpRig(1, "cpu", log=False)
    recorder = EffortRecorder(rig)
    act = rig.sim.actuator
    print("joints", act.joint_names, "stall torque [Nm]", [round(float(t), 1) for t in act.stall_torque])
    for name in ("standing", "table"):
        recorder.reset()
        scenario = SCENARIOS[name]
        rig.rollout(widen(profiles[name], scenario)[None], scenario)
        envelope = [round(float(x), 2) for x in recorder.envelope]
        stall = [round(float(x), 2) for x in recorder.stall]
        print(f"{name}: max |tau_cmd| / envelope {envelope}, / stall torque {stall}")


if __name__ == "__main__":
    main()
