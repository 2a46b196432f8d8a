"""The guideline command of guided tracking (Tables S1, S6, S9; ``docs/guided_tasks.md``) and its observations.

Each episode: the robot drives (the twist command of the task), the stunt trigger ``c_stunt`` fires after a random
time, the guideline is anchored at the bike's pose then (:class:`~umv_lab.mdp.guideline.Anchor`), and the bike's
root tracks it: ``progress`` is the arc length of the nearest guideline point in a window ahead of the previous
progress, taken only while the bike moves along the guideline's direction there (it never decreases), ``p_goal``
the guideline point ``lookahead`` [m] ahead of it. The guideline is
complete when the progress reaches its end; ``c_stunt`` is 1 from the trigger until then.
"""

from __future__ import annotations

import math
from typing import Any

import torch

from umv_lab.managers.registry import register
from umv_lab.managers.term import LastEpisodeStat
from umv_lab.mdp.guideline import Anchor, Guideline, hop_guideline, three_point_turn_guideline
from umv_lab.mdp.sampling import uniform
from umv_lab.utils.math import quat_angle_between, yaw_from_quat


class GuidelineCommand:
    """Trigger, anchor, progress and ``p_goal`` of one guideline for every env; ``command (N, 1)`` is ``c_stunt``.

    ``trigger_s``: U[lo, hi] seconds after a reset at which the trigger fires. ``window`` [m]: how far ahead of
    the progress the nearest point is searched. ``min_speed`` [m/s]: the pace below which the progress falls behind
    its schedule (``lag``, read by the deviation termination). ``completion_tol`` [m]: completion this close to the
    end. The progress only advances on an update where the bike's displacement since the last update points along
    the guideline at the new progress (positive dot product with its direction of travel): a bike that crosses a
    later leg going the other way (a wide first arc of the three-point turn runs through the reverse leg) gains
    nothing (``docs/guided_tasks.md``). Metrics of each finished episode (``Metrics/<command>/...``): ``success``
    (the guideline was completed), ``progress`` (fraction of its length reached), ``triggered``.
    """

    def __init__(
        self,
        env: Any,
        guideline: Guideline,
        trigger_s: list | tuple = (1.0, 2.0),
        lookahead: float = 0.3,
        window: float = 0.6,
        min_speed: float = 0.5,
        completion_tol: float = 0.05,
    ) -> None:
        self.env = env
        n, dev = env.num_envs, env.device
        self.guideline = guideline
        self.trigger_range = (float(trigger_s[0]), float(trigger_s[1]))
        self.lookahead, self.window, self.min_speed = float(lookahead), float(window), float(min_speed)
        self.completion_tol = float(completion_tol)
        self.anchor = Anchor(n, dev)
        self.command = torch.zeros(n, 1, device=dev)  # c_stunt
        self.active = torch.zeros(n, dtype=torch.bool, device=dev)  # triggered, not complete
        self.done = torch.zeros(n, dtype=torch.bool, device=dev)  # completed in this episode
        self.triggered = torch.zeros(n, dtype=torch.bool, device=dev)
        self.timer = torch.zeros(n, device=dev)  # s until the trigger
        self.elapsed = torch.zeros(n, device=dev)  # s since the trigger
        self.progress = torch.zeros(n, device=dev)  # m along the guideline
        self.p_goal = torch.zeros(n, 3, device=dev)  # world
        self.goal_distance = torch.zeros(n, device=dev)  # |x - p_goal| at the last update
        self.key_error = torch.zeros(n, device=dev)  # orientation error [rad] at the last update
        self._last_local = torch.zeros(n, 3, device=dev)  # the bike in the anchor frame at the last update
        self._steps = torch.zeros(n, dtype=torch.long, device=dev)
        self._stats = LastEpisodeStat(["success", "progress", "triggered"], n, dev)
        self.reset(torch.ones(n, dtype=torch.bool, device=dev))

    # ------------------------------------------------------------------------------------------- frames
    def _pose(self) -> tuple[torch.Tensor, torch.Tensor]:
        robot = self.env.robot
        return robot.root_pos, yaw_from_quat(robot.root_quat)

    def local_position(self) -> torch.Tensor:
        """The bike's root in the anchor frame ``(N, 3)`` (all zeros before the trigger: the anchor follows)."""
        return self.anchor.to_local(self.env.robot.root_pos)

    def nearest(self) -> tuple[torch.Tensor, torch.Tensor]:
        """Arc length and distance ``(N,)`` of the guideline point nearest to the bike now, in the window."""
        lo = self.progress
        return self.guideline.nearest(self.local_position(), lo, lo + self.window)

    def target_orientation(self) -> torch.Tensor:
        """World key orientation ``(N, 4)`` at the current progress."""
        return self.anchor.quat_to_world(self.guideline.orientation(self.progress))

    def orientation_error(self) -> torch.Tensor:
        """Angle [rad] ``(N,)`` between the bike's orientation and the key orientation at the progress."""
        return quat_angle_between(self.env.robot.root_quat, self.target_orientation())

    def lag(self) -> torch.Tensor:
        """How far [m] ``(N,)`` the progress lags a pace of ``min_speed`` since the trigger (0 when ahead)."""
        return (self.min_speed * self.elapsed - self.progress).clamp(min=0.0)

    def distance_to_goal(self) -> torch.Tensor:
        """``|x_bike - p_goal|`` ``(N,)`` now, against the ``p_goal`` of the last update."""
        return torch.linalg.vector_norm(self.env.robot.root_pos - self.p_goal, dim=1)

    # ------------------------------------------------------------------------------------------- updates
    def _refresh_goal(self) -> None:
        s = (self.progress + self.lookahead).clamp(max=self.guideline.length)
        self.p_goal.copy_(self.anchor.to_world(self.guideline.point(s)))
        self.goal_distance.copy_(self.distance_to_goal())
        self.key_error.copy_(self.orientation_error())

    def update(self, dt: float) -> None:
        pos, yaw = self._pose()
        self.timer -= dt
        waiting = ~self.triggered
        fire = waiting & (self.timer <= 0.0)
        self.anchor.set(waiting, pos, yaw)  # before the trigger the anchor follows the robot
        self.triggered |= fire
        self.active |= fire
        self.elapsed += dt * (self.active & ~fire).float()
        s, _ = self.nearest()
        local = self.local_position()  # the anchor does not change again in this update
        along = ((local - self._last_local) * self.guideline.direction(s)).sum(1) > 0.0
        advance = self.active & along
        self.progress.copy_(torch.where(advance, torch.maximum(self.progress, s), self.progress))
        complete = self.active & (self.progress >= self.guideline.length - self.completion_tol)
        self.done |= complete
        self.active &= ~complete
        self.command.copy_(self.active.float().unsqueeze(1))
        self._refresh_goal()
        self._last_local.copy_(local)
        self._steps += 1

    def reset(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        finished = env_mask & (self._steps > 0)
        frac = torch.where(self.done, torch.ones_like(self.progress), self.progress / self.guideline.length)
        self._stats.record(finished, {"success": self.done, "progress": frac, "triggered": self.triggered})
        n, dev = self.env.num_envs, self.env.device
        self.timer.copy_(torch.where(env_mask, uniform(n, self.trigger_range, dev), self.timer))
        for flag in (self.active, self.done, self.triggered):
            flag.masked_fill_(env_mask, False)
        for value in (self.progress, self.elapsed):
            value.masked_fill_(env_mask, 0.0)
        self._steps.masked_fill_(env_mask, 0)
        pos, yaw = self._pose()
        self.anchor.set(env_mask, pos, yaw)
        self.command.masked_fill_(env_mask.unsqueeze(1), 0.0)
        self._refresh_goal()
        self._last_local.copy_(self.local_position())
        return self._stats.means()

    def fire(self, env_mask: torch.Tensor) -> None:
        """Make the trigger fire at the next update for the masked envs (evaluation, deployment)."""
        self.timer.masked_fill_(env_mask, 0.0)

    def metric(self, name: str) -> torch.Tensor:
        """Per-env ``name`` (success, progress, triggered) of each env's latest finished episode ``(N,)``."""
        return self._stats.values[name]

    def describe(self) -> dict[str, Any]:
        g = self.guideline
        return {
            "layout": ["c_stunt"],
            "length": g.length,
            "knots": g.knots.tolist(),
            "trigger_s": list(self.trigger_range),
            "lookahead": self.lookahead,
        }


@register("command", "hop_guideline")
class HopGuideline(GuidelineCommand):
    """The bunny-hop guideline (:func:`~umv_lab.mdp.guideline.hop_guideline`: ``apex`` [m] above the bike's root
    at the trigger, over ``length`` [m], default ballistic at ``speed``) as a :class:`GuidelineCommand`."""

    def __init__(
        self,
        env: Any,
        apex: float = 0.4,
        length: float | None = None,
        speed: float = 2.0,
        lead_in: float = 0.6,
        lead_out: float = 1.5,
        takeoff_pitch: float = -0.1,
        trigger_s: list | tuple = (1.0, 2.0),
        lookahead: float = 0.3,
        window: float = 0.6,
        min_speed: float = 1.0,
        completion_tol: float = 0.05,
    ) -> None:
        self.apex = float(apex)
        g = hop_guideline(apex, length, speed, lead_in, lead_out, takeoff_pitch, device=env.device)
        super().__init__(env, g, trigger_s, lookahead, window, min_speed, completion_tol)

    def describe(self) -> dict[str, Any]:
        return {**super().describe(), "apex": self.apex}


@register("command", "three_point_turn_guideline")
class ThreePointTurnGuideline(GuidelineCommand):
    """The three-point-turn guideline (:func:`~umv_lab.mdp.guideline.three_point_turn_guideline`) as a
    :class:`GuidelineCommand`."""

    def __init__(
        self,
        env: Any,
        radius: float = 1.2,
        reverse_radius: float = 1.2,
        reverse_angle: float = math.pi / 4,
        lead_out: float = 0.5,
        trigger_s: list | tuple = (0.5, 1.5),
        lookahead: float = 0.3,
        window: float = 0.6,
        min_speed: float = 0.2,
        completion_tol: float = 0.05,
    ) -> None:
        g = three_point_turn_guideline(radius, reverse_radius, reverse_angle, lead_out, device=env.device)
        super().__init__(env, g, trigger_s, lookahead, window, min_speed, completion_tol)


# ---------------------------------------------------------------------------------------- observations
@register("observation")
def guideline_position(env: Any, command: str = "guide") -> torch.Tensor:
    """Table S1(B) "bike global position" ``x_bike (N, 2)``: the bike's root in the guideline's anchor frame
    (xy; zero before the trigger, when the anchor follows the robot)."""
    return env.command_manager.term(command).local_position()[:, :2]
