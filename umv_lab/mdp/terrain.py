"""The ring world of the waypoint-following jump policies (paper S5, Fig. S3A, Table S8(E)) as obstacle boxes.

Layout of one world (all worlds share the origin; positions are world-local):

- a central square **platform** of half size ``p`` around the origin where the robot starts. Its top is at
  ``platform_height`` (default 0: the platform is the ground inside the inner ring, as the "platform" of
  Isaac Lab's terrains; its box is then buried);
- ``rings`` square **rings** of tables, each made of 4 boxes: ring ``k`` spans the square annulus between half
  sizes ``a_k`` and ``a_k + w_k`` (``a_0 = p``, ``a_{k+1} = a_k + w_k + g_k``) with its top at ``h_k``; the
  ``x`` sides span the full ring length, the ``y`` sides fit between them (no overlaps);
- a **gap** ``g_k`` of bare ground between consecutive rings.

Box ``0`` is the platform, boxes ``1 + 4k .. 4 + 4k`` ring ``k`` (+x, -x, +y, -y sides). Boxes reach 0.5 m below
the ground (static shapes do not collide with the ground plane); a box lower than 5 mm is buried instead.

Sizes are drawn per world at every reset, for the env's terrain level ``l`` of ``L`` (``f = l / (L - 1)``):
table height ``h = max_height * clip(f + U(-j, j) / (L - 1), 0, 1) * U(height_scale)`` (Table S8(E) "table
height U[0, 1]" scaled by the level, ``j`` = ``height_jitter`` in level steps), table width ``U(width)``, gap
``U(gap)`` or, with ``gap_by_level``, ``gap_lo + (gap_hi - gap_lo) * clip(f + U(-j, j) / (L - 1), 0, 1)``.
A fraction ``flat_ratio`` of the resets is flat (every box buried): read from Table S8(E) "flat ratio 0.1",
so that pi_j also drives to waypoints on flat ground.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.registry import register
from umv_lab.mdp.events import place_robot  # noqa: F401  (place_robot re-exported)
from umv_lab.mdp.sampling import uniform
from umv_lab.sim.scene import BURIED_Z

BOX_DEPTH = 0.5  # m below the ground that every raised box reaches
MIN_HEIGHT = 0.005  # m: lower boxes are buried
RING_WORLD = "ring_world"  # the name of the ring world's state in ``env.task_state``


@dataclass
class RingWorld:
    """Per-world terrain state: the level of the curriculum and the sizes of the latest layout, all ``(N,)``
    or ``(N, R)`` tensors. Lives in ``env.task_state`` as ``"ring_world"`` (created by :func:`reset_ring_world`,
    read with :func:`ring_world`); checkpoints keep its levels."""

    num_levels: int
    max_height: float
    level: torch.Tensor  # (N,) long
    flat: torch.Tensor  # (N,) bool
    platform_half: torch.Tensor  # (N,)
    platform_height: torch.Tensor  # (N,)
    ring_inner: torch.Tensor  # (N, R) inner half size of each ring
    ring_width: torch.Tensor  # (N, R)
    ring_height: torch.Tensor  # (N, R)
    gap: torch.Tensor  # (N, R-1) gap after ring k
    top_outcome: torch.Tensor  # (N,) the env's latest episode at the top level with tables: 1 reached, 0 not; NaN other

    @property
    def level_fraction(self) -> torch.Tensor:
        """``level / (L - 1)`` in ``[0, 1]`` ``(N,)``."""
        return self.level.float() / max(self.num_levels - 1, 1)

    def state_dict(self) -> dict[str, torch.Tensor]:
        """What a resumed run needs: the level of every env (a CPU tensor)."""
        return {"level": self.level.detach().cpu().clone()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        """Put saved levels back, clipped to ``[0, L - 1]``; with another number of envs (a CPU run resumed on
        a GPU) the saved levels are repeated over the envs, which keeps their distribution. A level takes
        effect at each env's next reset, when its terrain is laid out again."""
        saved = state.get("level")
        if saved is None or saved.numel() == 0:
            return
        dev = self.level.device
        levels = saved.to(dev, self.level.dtype)[torch.arange(self.level.numel(), device=dev) % saved.numel()]
        self.level.copy_(levels.clamp(0, self.num_levels - 1))


def num_boxes(rings: int) -> int:
    """Obstacle boxes a ring world of ``rings`` rings needs (``sim.num_obstacles``)."""
    return 1 + 4 * rings


def table_box(
    center_xy: torch.Tensor, half_xy: torch.Tensor, height: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """Centres and half extents ``(..., 3)`` of boxes with their top at ``height (...)`` reaching ``BOX_DEPTH``
    below the ground; buried where ``height < MIN_HEIGHT``. ``center_xy``/``half_xy`` are ``(..., 2)``."""
    raised = height >= MIN_HEIGHT
    cz = torch.where(raised, (height - BOX_DEPTH) / 2, torch.full_like(height, BURIED_Z))
    hz = torch.where(raised, (height + BOX_DEPTH) / 2, torch.full_like(height, 0.5))
    return torch.cat((center_xy, cz[..., None]), -1), torch.cat((half_xy, hz[..., None]), -1)


def ring_boxes(
    platform_half: torch.Tensor,
    platform_height: torch.Tensor,
    ring_inner: torch.Tensor,
    ring_width: torch.Tensor,
    ring_height: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Centres and half extents ``(N, 1 + 4R, 3)`` of the platform and the rings' sides (see the module doc)."""
    zero = torch.zeros_like(platform_half)
    centers, halves = [], []
    c, h = table_box(torch.stack((zero, zero), 1), torch.stack((platform_half, platform_half), 1), platform_height)
    centers.append(c)
    halves.append(h)
    for k in range(ring_inner.shape[1]):
        a, w, top = ring_inner[:, k], ring_width[:, k], ring_height[:, k]
        mid = a + w / 2
        sides = (
            ((mid, zero), (w / 2, a + w)),  # +x: full length, covers the corners
            ((-mid, zero), (w / 2, a + w)),  # -x
            ((zero, mid), (a, w / 2)),  # +y: between the x sides
            ((zero, -mid), (a, w / 2)),  # -y
        )
        for (cx, cy), (hx, hy) in sides:
            c, h = table_box(torch.stack((cx, cy), 1), torch.stack((hx, hy), 1), top)
            centers.append(c)
            halves.append(h)
    return torch.stack(centers, 1), torch.stack(halves, 1)


def _jittered(frac: torch.Tensor, jitter: float, num_levels: int, count: int) -> torch.Tensor:
    """``clip(f + U(-jitter, jitter) / (L - 1), 0, 1)`` drawn independently ``count`` times per world ``(N, count)``."""
    noise = uniform(frac.shape[0], (-jitter, jitter), frac.device, (count,)) / max(num_levels - 1, 1)
    return (frac[:, None] + noise).clamp(0.0, 1.0)


def _new_state(env: Any, num_levels: int, init_level: int, max_height: float, rings: int) -> RingWorld:
    if env.sim.obstacles.count < num_boxes(rings):
        raise ConfigError(
            f"reset_ring_world: {rings} ring(s) need sim.num_obstacles >= {num_boxes(rings)}, "
            f"got {env.sim.obstacles.count}"
        )
    n, dev = env.num_envs, env.device
    z = torch.zeros(n, device=dev)
    return RingWorld(
        num_levels=num_levels,
        max_height=max_height,
        level=torch.full((n,), min(max(init_level, 0), num_levels - 1), dtype=torch.long, device=dev),
        flat=torch.zeros(n, dtype=torch.bool, device=dev),
        platform_half=z.clone(),
        platform_height=z.clone(),
        ring_inner=torch.zeros(n, rings, device=dev),
        ring_width=torch.zeros(n, rings, device=dev),
        ring_height=torch.zeros(n, rings, device=dev),
        gap=torch.zeros(n, max(rings - 1, 0), device=dev),
        top_outcome=torch.full((n,), float("nan"), device=dev),
    )


def find_ring_world(env: Any) -> RingWorld | None:
    """The env's ring-world state, or None if the task has no ``reset_ring_world`` event."""
    return env.task_state.get(RING_WORLD)


def ring_world(env: Any) -> RingWorld:
    """The env's ring-world state; a ConfigError if the task has no ``reset_ring_world`` event."""
    state = find_ring_world(env)
    if state is None:
        raise ConfigError("this term needs the ring world: add the reset_ring_world event (mode: reset)")
    return state


@register("event")
def reset_ring_world(
    env: Any,
    env_mask: torch.Tensor,
    rings: int = 2,
    num_levels: int = 10,
    init_level: int = 0,
    max_height: float = 1.0,
    height_jitter: float = 0.5,
    height_scale: list | None = None,
    platform_half: list | None = None,
    platform_height: list | None = None,
    width: list | None = None,
    gap: list | None = None,
    gap_by_level: bool = False,
    flat_ratio: float = 0.1,
) -> None:
    """Draw and lay out the ring world of the masked envs for their terrain level (module doc; Table S8(E)).

    Ranges ``[lo, hi]`` [m]: ``platform_half`` (default [1, 2]), ``platform_height`` ([0, 0]), ``width``
    ([1, 3]), ``gap`` ([0, 1]); ``height_scale`` ([1, 1]) multiplies each ring's height independently.
    """
    if rings < 1:
        raise ConfigError(f"reset_ring_world: rings must be >= 1, got {rings}")
    state = env.task_state.get_or_create(RING_WORLD, lambda: _new_state(env, num_levels, init_level, max_height, rings))
    n, dev, L = env.num_envs, env.device, state.num_levels
    frac = state.level_fraction
    flat = torch.rand(n, device=dev) < flat_ratio
    p = uniform(n, platform_half or (1.0, 2.0), dev)
    p_h = uniform(n, platform_height or (0.0, 0.0), dev)
    w = uniform(n, width or (1.0, 3.0), dev, (rings,))
    h = max_height * _jittered(frac, height_jitter, L, rings) * uniform(n, height_scale or (1.0, 1.0), dev, (rings,))
    g_lo, g_hi = gap or (0.0, 1.0)
    if gap_by_level:
        g = g_lo + (g_hi - g_lo) * _jittered(frac, height_jitter, L, rings - 1)
    else:
        g = uniform(n, (g_lo, g_hi), dev, (rings - 1,))
    h = torch.where(flat[:, None], torch.zeros_like(h), h)
    p_h = torch.where(flat, torch.zeros_like(p_h), p_h)
    inner = torch.cat((p[:, None], p[:, None] + torch.cumsum(w[:, :-1] + g, 1)), 1) if rings > 1 else p[:, None]
    center, half = env.sim.obstacles.buried()
    c, hx = ring_boxes(p, p_h, inner, w, h)
    k = c.shape[1]
    center[:, :k], half[:, :k] = c, hx
    env.sim.obstacles.set_boxes(env_mask, center, half)
    m1, m2 = env_mask, env_mask[:, None]
    state.flat.copy_(torch.where(m1, flat, state.flat))
    state.platform_half.copy_(torch.where(m1, p, state.platform_half))
    state.platform_height.copy_(torch.where(m1, p_h, state.platform_height))
    state.ring_inner.copy_(torch.where(m2, inner, state.ring_inner))
    state.ring_width.copy_(torch.where(m2, w, state.ring_width))
    state.ring_height.copy_(torch.where(m2, h, state.ring_height))
    state.gap.copy_(torch.where(m2, g, state.gap))


@register("observation")
def terrain_level(env: Any) -> torch.Tensor:
    """Terrain difficulty level of the curriculum as ``level / (L - 1)`` in ``[0, 1]`` ``(N, 1)`` (critic, S1(C))."""
    return ring_world(env).level_fraction.unsqueeze(1)
