"""rsl-rl's logger, with finished-episode returns collected on the device instead of every step.

rsl-rl's ``Logger.process_env_step`` moves the returns of the episodes that just ended to the host
at every environment step (a ``nonzero`` and a ``.cpu()``: two synchronisations per step). This
subclass keeps per-step snapshots on the device and hands them to the base class's buffers once, when
the iteration is logged; the logged values are the same.

``on_iteration(it, scalars, logger)``, when set, is called after each logged iteration with the scalars
written for it (tag -> float) and the logger itself (``wall_time``: wall-clock seconds since learning started,
``tot_timesteps``: env-steps so far): the hook of ``umv bench train`` (time to a skill).

**Wall clock.** rsl-rl's ``Perf/total_fps`` and ``tot_time`` time the collection and the update with the host's
clock, but on a GPU their kernels run asynchronously and finish at the next synchronisation, which is this
logger's one transfer per iteration, outside both timers. With nine runs sharing one H200 (2026-12-25) the
reported rates were 1.3-4.3x the env-steps per wall-clock second. ``Perf/wall_fps`` (env-steps of the iteration
over the wall-clock seconds since the previous one was logged) and ``wall_time`` count everything.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import torch
from rsl_rl.utils.logger import Logger

IterationHook = Callable[[int, dict[str, float], "DeferredEpisodeLogger"], None]


class DeferredEpisodeLogger(Logger):
    """Same statistics as rsl-rl's Logger; one device-to-host transfer per iteration."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._pending: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]] = []
        self.on_iteration: IterationHook | None = None
        self._written: dict[str, Any] = {}
        self._clock: float | None = None  # perf_counter when learning started, then at each log
        self.wall_time = 0.0

    def init_logging_writer(self) -> None:
        """rsl-rl's writer, with ``add_scalar`` tapped: the values of the iteration are kept for ``on_iteration``.
        Called when learning starts: the wall clock starts here."""
        super().init_logging_writer()
        self._clock = time.perf_counter()
        if self.writer is None:
            return
        add_scalar = self.writer.add_scalar

        def tapped(tag: str, value: Any, *args: Any, **kwargs: Any) -> Any:
            self._written[tag] = value
            return add_scalar(tag, value, *args, **kwargs)

        self.writer.add_scalar = tapped  # type: ignore[method-assign]

    def process_env_step(self, rewards, dones, extras, intrinsic_rewards=None) -> None:
        if self.writer is None:
            return
        if intrinsic_rewards is not None:  # RND bookkeeping: leave it to rsl-rl
            super().process_env_step(rewards, dones, extras, intrinsic_rewards)
            return
        if "episode" in extras:
            self.ep_extras.append(extras["episode"])
        elif "log" in extras:
            self.ep_extras.append(extras["log"])
        self.cur_reward_sum += rewards
        self.cur_episode_length += 1
        done = dones > 0
        self._pending.append((done, self.cur_reward_sum.clone(), self.cur_episode_length.clone()))
        self.cur_reward_sum.masked_fill_(done, 0.0)
        self.cur_episode_length.masked_fill_(done, 0.0)

    def _flush(self) -> None:
        if not self._pending:
            return
        done = torch.stack([p[0] for p in self._pending])
        returns = torch.stack([p[1] for p in self._pending])[done]
        lengths = torch.stack([p[2] for p in self._pending])[done]
        self.rewbuffer.extend(returns.cpu().tolist())
        self.lenbuffer.extend(lengths.cpu().tolist())
        self._pending.clear()

    def log(self, it: int, *args, **kwargs) -> None:
        self._flush()
        self._written = {}
        steps_before = self.tot_timesteps
        super().log(it, *args, **kwargs)
        if self._clock is not None:
            now = time.perf_counter()
            seconds, self._clock = now - self._clock, now
            self.wall_time += seconds
            if self.writer is not None and seconds > 0:
                self.writer.add_scalar("Perf/wall_fps", (self.tot_timesteps - steps_before) / seconds, it)
        if self.on_iteration is not None:
            self.on_iteration(it, {k: float(v) for k, v in self._written.items()}, self)
