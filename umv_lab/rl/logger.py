"""rsl-rl's logger, with finished-episode returns collected on the device instead of every step.

rsl-rl's ``Logger.process_env_step`` moves the returns of the episodes that just ended to the host
at every environment step (a ``nonzero`` and a ``.cpu()``: two synchronisations per step). This
subclass keeps per-step snapshots on the device and hands them to the base class's buffers once, when
the iteration is logged; the logged values are the same.
"""

from __future__ import annotations

import torch
from rsl_rl.utils.logger import Logger


class DeferredEpisodeLogger(Logger):
    """Same statistics as rsl-rl's Logger; one device-to-host transfer per iteration."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._pending: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]] = []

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

    def log(self, *args, **kwargs) -> None:
        self._flush()
        super().log(*args, **kwargs)
