"""rsl-rl's logger, with finished-episode returns collected on the device instead of every step.

rsl-rl's ``Logger.process_env_step`` moves the returns of the episodes that just ended to the host
at every environment step (a ``nonzero`` and a ``.cpu()``: two synchronisations per step). This
subclass keeps per-step snapshots on the device and hands them to the base class's buffers once, when
the iteration is logged; the logged values are the same.

``on_iteration(it, scalars, logger)``, when set, is called after each logged iteration with the scalars
written for it (tag -> float) and the logger itself (``tot_time``: seconds of collection and update so far,
``tot_timesteps``: env-steps so far): the hook of ``umv bench train`` (time to a skill).
"""

from __future__ import annotations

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

    def init_logging_writer(self) -> None:
        """rsl-rl's writer, with ``add_scalar`` tapped: the values of the iteration are kept for ``on_iteration``."""
        super().init_logging_writer()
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
        super().log(it, *args, **kwargs)
        if self.on_iteration is not None:
            self.on_iteration(it, {k: float(v) for k, v in self._written.items()}, self)
