"""Guidelines of guided tracking (paper: Methods "Training Details", after LineRides): a chain of cubic Hermite
segments through knots with tangents, an arc-length table, and key orientations indexed by position along the
curve. Evaluated for all environments at once (batched tensors, no per-env loops); a guideline lives in its
anchor frame (x forward along the robot's heading when the stunt trigger fired, y left, z up, origin at the bike's
root then) and :class:`Anchor` maps it to the world.

The two guidelines of the paper's Table 1 (D): :func:`hop_guideline` and :func:`three_point_turn_guideline`.
No terms here: the command and its terms are in ``guideline_command.py``, ``guideline_rewards.py``,
``guideline_terminations.py``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch

from umv_lab.utils.math import quat_from_euler_xyz, quat_mul

GRAVITY = 9.81  # m/s^2


def hermite(p0: torch.Tensor, m0: torch.Tensor, p1: torch.Tensor, m1: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
    """Cubic Hermite point ``(..., 3)`` at ``u (...)`` in [0, 1] of the segment ``p0 -> p1`` with end tangents
    ``m0, m1`` (``d p / d u``)."""
    u = u.unsqueeze(-1)
    u2, u3 = u * u, u * u * u
    return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1


def hermite_derivative(
    p0: torch.Tensor, m0: torch.Tensor, p1: torch.Tensor, m1: torch.Tensor, u: torch.Tensor
) -> torch.Tensor:
    """``d p / d u`` of :func:`hermite`."""
    u = u.unsqueeze(-1)
    u2 = u * u
    return (6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 + (3 * u2 - 2 * u) * m1


def _interp(x: torch.Tensor, xp: torch.Tensor, fp: torch.Tensor) -> torch.Tensor:
    """Piecewise-linear ``fp (P, ...)`` over increasing ``xp (P,)`` at ``x (N,)`` (clamped at the ends)."""
    x = torch.maximum(torch.minimum(x, xp[-1]), xp[0])
    hi = torch.searchsorted(xp, x.contiguous()).clamp(1, xp.shape[0] - 1)
    lo = hi - 1
    w = ((x - xp[lo]) / (xp[hi] - xp[lo]).clamp(min=1e-9)).clamp(0.0, 1.0)
    w = w.view(-1, *([1] * (fp.dim() - 1)))
    return fp[lo] + w * (fp[hi] - fp[lo])


class Guideline:
    """A guideline in its anchor frame: ``S = K - 1`` Hermite segments through ``knots (K, 3)``.

    Segment ``i`` leaves knot ``i`` with ``tangents_out[i]`` and arrives at knot ``i + 1`` with ``tangents_in[i + 1]``
    (equal for a C1 curve; a cusp, where the robot reverses, has opposite ones). ``keyframes (F, 4)`` are
    ``(g, roll, pitch, yaw)``: a key orientation of the bike (anchor frame, rad, yaw unwrapped) at curve parameter
    ``g`` (knot index, fractional within a segment); between keyframes the Euler angles are interpolated linearly
    in arc length. The arc-length table samples each segment at ``samples`` points (``s_table``, ``g_table``,
    ``points``), so arc length -> point is a table look-up plus one Hermite evaluation.
    """

    def __init__(
        self,
        knots: Sequence[Sequence[float]] | torch.Tensor,
        tangents_out: Sequence[Sequence[float]] | torch.Tensor,
        tangents_in: Sequence[Sequence[float]] | torch.Tensor | None = None,
        keyframes: Sequence[Sequence[float]] | torch.Tensor | None = None,
        samples: int = 64,
        device: torch.device | str = "cpu",
    ) -> None:
        dev = torch.device(device)
        k = torch.as_tensor(knots, dtype=torch.float32, device=dev)
        t_out = torch.as_tensor(tangents_out, dtype=torch.float32, device=dev)
        t_in = t_out if tangents_in is None else torch.as_tensor(tangents_in, dtype=torch.float32, device=dev)
        if k.dim() != 2 or k.shape[1] != 3 or k.shape[0] < 2 or t_out.shape != k.shape or t_in.shape != k.shape:
            raise ValueError(f"knots and tangents must be (K >= 2, 3), got {tuple(k.shape)}, {tuple(t_out.shape)}")
        self.device = dev
        self.knots = k
        self.p0, self.m0, self.p1, self.m1 = k[:-1], t_out[:-1], k[1:], t_in[1:]
        self.num_segments = k.shape[0] - 1
        # arc-length table over the curve parameter g in [0, S]
        u = torch.linspace(0.0, 1.0, samples + 1, device=dev)[:-1]
        g = (torch.arange(self.num_segments, device=dev)[:, None] + u[None]).reshape(-1)
        self.g_table = torch.cat((g, torch.tensor([float(self.num_segments)], device=dev)))
        self.points = self.point_at_g(self.g_table)
        steps = torch.linalg.vector_norm(self.points[1:] - self.points[:-1], dim=1)
        self.s_table = torch.cat((torch.zeros(1, device=dev), torch.cumsum(steps, 0)))
        self.length = float(self.s_table[-1])
        kf = torch.as_tensor(
            keyframes if keyframes is not None else [[0.0, 0.0, 0.0, 0.0]], dtype=torch.float32, device=dev
        )
        if kf.dim() != 2 or kf.shape[1] != 4:
            raise ValueError(f"keyframes must be (F, 4) rows of (g, roll, pitch, yaw), got {tuple(kf.shape)}")
        kf = kf[torch.argsort(kf[:, 0])]
        self.keyframe_s = self.s_of_g(kf[:, 0].clamp(0.0, float(self.num_segments)))
        self.keyframe_euler = kf[:, 1:]
        if kf.shape[0] == 1:  # one keyframe: the same orientation everywhere
            self.keyframe_s = torch.cat((self.keyframe_s, self.keyframe_s + 1.0))
            self.keyframe_euler = self.keyframe_euler.repeat(2, 1)

    # ------------------------------------------------------------------------------------- evaluation
    def _segment(self, g: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        seg = g.floor().long().clamp(0, self.num_segments - 1)
        return seg, (g - seg).clamp(0.0, 1.0)

    def point_at_g(self, g: torch.Tensor) -> torch.Tensor:
        """Points ``(N, 3)`` at curve parameters ``g (N,)`` in [0, S]."""
        seg, u = self._segment(g)
        return hermite(self.p0[seg], self.m0[seg], self.p1[seg], self.m1[seg], u)

    def tangent_at_g(self, g: torch.Tensor) -> torch.Tensor:
        """``d p / d g`` ``(N, 3)`` at curve parameters ``g (N,)``."""
        seg, u = self._segment(g)
        return hermite_derivative(self.p0[seg], self.m0[seg], self.p1[seg], self.m1[seg], u)

    def s_of_g(self, g: torch.Tensor) -> torch.Tensor:
        """Arc length ``(N,)`` from the start at curve parameter ``g (N,)`` (table interpolation)."""
        return _interp(g, self.g_table, self.s_table)

    def g_of_s(self, s: torch.Tensor) -> torch.Tensor:
        """Curve parameter ``(N,)`` at arc length ``s (N,)`` (clamped to ``[0, length]``)."""
        return _interp(s, self.s_table, self.g_table)

    def point(self, s: torch.Tensor) -> torch.Tensor:
        """Points ``(N, 3)`` at arc lengths ``s (N,)``."""
        return self.point_at_g(self.g_of_s(s))

    def direction(self, s: torch.Tensor) -> torch.Tensor:
        """Unit tangent ``(N, 3)`` at arc lengths ``s (N,)`` (the direction of travel along the curve)."""
        t = self.tangent_at_g(self.g_of_s(s))
        return t / torch.linalg.vector_norm(t, dim=1, keepdim=True).clamp(min=1e-9)

    def euler(self, s: torch.Tensor) -> torch.Tensor:
        """Key orientation ``(N, 3)`` (roll, pitch, yaw; anchor frame) at arc lengths ``s (N,)``."""
        return _interp(s, self.keyframe_s, self.keyframe_euler)

    def orientation(self, s: torch.Tensor) -> torch.Tensor:
        """Key orientation as quaternions ``(N, 4)`` xyzw (anchor frame) at arc lengths ``s (N,)``."""
        e = self.euler(s)
        return quat_from_euler_xyz(e[:, 0], e[:, 1], e[:, 2])

    def nearest(self, x: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Arc length ``(N,)`` of the table point nearest to ``x (N, 3)`` (anchor frame) among those with
        ``lo <= s <= hi``, and its distance ``(N,)``. The window keeps progress from jumping across a cusp or
        a crossing of the curve; an empty window falls back to the point at ``lo``."""
        d = torch.linalg.vector_norm(x[:, None, :] - self.points[None], dim=2)  # (N, P)
        s = self.s_table[None]
        inside = (s >= lo[:, None]) & (s <= hi[:, None])
        d_in = torch.where(inside, d, torch.full_like(d, math.inf))
        best, idx = d_in.min(1)
        fallback = torch.linalg.vector_norm(x - self.point(lo), dim=1)
        empty = torch.isinf(best)
        return torch.where(empty, lo, self.s_table[idx]), torch.where(empty, fallback, best)


class Anchor:
    """Per-env anchor frames: origin ``pos (N, 3)`` and heading ``yaw (N,)`` (world)."""

    def __init__(self, num_envs: int, device: torch.device | str) -> None:
        self.pos = torch.zeros(num_envs, 3, device=device)
        self.yaw = torch.zeros(num_envs, device=device)

    def set(self, env_mask: torch.Tensor, pos: torch.Tensor, yaw: torch.Tensor) -> None:
        """Anchor the masked envs at world ``pos (N, 3)`` and heading ``yaw (N,)``."""
        self.pos.copy_(torch.where(env_mask[:, None], pos, self.pos))
        self.yaw.copy_(torch.where(env_mask, yaw, self.yaw))

    def to_world(self, local: torch.Tensor) -> torch.Tensor:
        """Anchor-frame points ``(N, 3)`` in the world."""
        c, s = torch.cos(self.yaw), torch.sin(self.yaw)
        x, y = local[:, 0], local[:, 1]
        return self.pos + torch.stack((c * x - s * y, s * x + c * y, local[:, 2]), 1)

    def to_local(self, world: torch.Tensor) -> torch.Tensor:
        """World points ``(N, 3)`` in the anchor frame."""
        d = world - self.pos
        c, s = torch.cos(self.yaw), torch.sin(self.yaw)
        return torch.stack((c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1], d[:, 2]), 1)

    def quat_to_world(self, q_local: torch.Tensor) -> torch.Tensor:
        """Anchor-frame orientations ``(N, 4)`` xyzw in the world (the anchor's yaw applied first)."""
        half = 0.5 * self.yaw
        z = torch.zeros_like(half)
        q_yaw = torch.stack((z, z, torch.sin(half), torch.cos(half)), 1)
        return quat_mul(q_yaw, q_local)


# ------------------------------------------------------------------------------------------ the guidelines
def ballistic_length(apex: float, speed: float) -> float:
    """Horizontal distance [m] of a ballistic hop of height ``apex`` [m] at forward ``speed`` [m/s]."""
    return speed * 2.0 * math.sqrt(2.0 * apex / GRAVITY)


def hop_guideline(
    apex: float = 0.4,
    length: float | None = None,
    speed: float = 2.0,
    lead_in: float = 0.6,
    lead_out: float = 1.5,
    takeoff_pitch: float = -0.1,
    device: torch.device | str = "cpu",
) -> Guideline:
    """A bunny hop: a straight ``lead_in``, a parabola of height ``apex`` over ``length`` (default: the ballistic
    length at ``speed``, :func:`ballistic_length`), a straight ``lead_out``. Each half of the parabola is one
    Hermite segment (a cubic reproduces a quadratic exactly), so the tangents jump at take-off and landing.
    Key orientations: level, ``takeoff_pitch`` (nose-up negative) at take-off, level from the apex on."""
    if apex <= 0.0:
        raise ValueError(f"hop apex must be positive, got {apex}")
    L = ballistic_length(apex, speed) if length is None else float(length)
    h = L / 2
    knots = [[0, 0, 0], [lead_in, 0, 0], [lead_in + h, 0, apex], [lead_in + L, 0, 0], [lead_in + L + lead_out, 0, 0]]
    t_out = [[lead_in, 0, 0], [h, 0, 2 * apex], [h, 0, 0], [lead_out, 0, 0], [lead_out, 0, 0]]
    t_in = [[lead_in, 0, 0], [lead_in, 0, 0], [h, 0, 0], [h, 0, -2 * apex], [lead_out, 0, 0]]
    keyframes = [[0, 0, 0, 0], [1, 0, takeoff_pitch, 0], [2, 0, 0, 0], [4, 0, 0, 0]]
    return Guideline(knots, t_out, t_in, keyframes, device=device)


def _arc_tangent(radius: float, angle: float) -> float:
    """Hermite tangent length that approximates a circular arc of ``radius`` over ``angle`` [rad]."""
    return 4.0 * math.tan(angle / 4.0) * radius


def three_point_turn_guideline(
    radius: float = 1.2,
    reverse_radius: float = 1.2,
    reverse_angle: float = math.pi / 4,
    lead_out: float = 0.5,
    device: torch.device | str = "cpu",
) -> Guideline:
    """A three-point turn (heading 0 -> pi): forward left over a quarter circle of ``radius``, a cusp, reverse
    while the heading keeps turning left by ``reverse_angle`` over an arc of ``reverse_radius``, a cusp, forward left
    over the remaining ``pi / 2 - reverse_angle`` to heading pi, then a straight ``lead_out``. Key orientations:
    the heading at each knot (level roll and pitch)."""
    a2, a3 = reverse_angle, math.pi / 2 - reverse_angle
    if not 0.0 < a2 < math.pi / 2:
        raise ValueError(f"reverse_angle must lie in (0, pi/2), got {reverse_angle}")
    p0 = (0.0, 0.0)
    p1 = (radius, radius)  # heading pi/2
    # reverse: motion direction 3pi/2 -> 3pi/2 + a2, turning left about a centre to the right of the heading
    c2 = (p1[0] + reverse_radius, p1[1])
    p2 = (c2[0] + reverse_radius * math.cos(math.pi + a2), c2[1] + reverse_radius * math.sin(math.pi + a2))
    heading2 = math.pi / 2 + a2
    # forward again from heading2 to pi, turning left
    c3 = (p2[0] + radius * math.cos(heading2 + math.pi / 2), p2[1] + radius * math.sin(heading2 + math.pi / 2))
    p3 = (
        c3[0] + radius * math.cos(heading2 - math.pi / 2 + a3),
        c3[1] + radius * math.sin(heading2 - math.pi / 2 + a3),
    )
    p4 = (p3[0] - lead_out, p3[1])
    k1, k2, k3 = _arc_tangent(radius, math.pi / 2), _arc_tangent(reverse_radius, a2), _arc_tangent(radius, a3)

    def v(angle: float, k: float) -> list[float]:
        return [k * math.cos(angle), k * math.sin(angle), 0.0]

    back2 = heading2 + math.pi  # motion direction at the end of the reverse leg
    knots = [[*p, 0.0] for p in (p0, p1, p2, p3, p4)]
    t_out = [v(0.0, k1), v(3 * math.pi / 2, k2), v(heading2, k3), v(math.pi, lead_out), v(math.pi, lead_out)]
    t_in = [v(0.0, k1), v(math.pi / 2, k1), v(back2, k2), v(math.pi, k3), v(math.pi, lead_out)]
    keyframes = [[0, 0, 0, 0], [1, 0, 0, math.pi / 2], [2, 0, 0, heading2], [3, 0, 0, math.pi], [4, 0, 0, math.pi]]
    return Guideline(knots, t_out, t_in, keyframes, device=device)
