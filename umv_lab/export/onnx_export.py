"""Write a policy as one ONNX file (normaliser baked in, two outputs) and run or verify such a file.

The graph ``obs (batch, obs_dim) -> actions (batch, A), joint_setpoints (batch, A)`` takes the RAW actor
observation: the actor's empirical normaliser ``(obs - mean) / (std + eps)`` is applied once, inside.
``actions`` is the deterministic policy output (the Gaussian mean); ``joint_setpoints = actions * scales +
offsets`` are the actuator targets in action order (positions for q_s/q_h/q_n, velocity for q_w).
"""

from __future__ import annotations

import json
import logging
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from umv_lab.export.onnx_policy import INPUT_NAME, OUTPUT_NAMES, OnnxPolicy

OPSET = 18


class DeployedPolicy(nn.Module):
    """rsl-rl's exportable actor (normaliser + MLP + deterministic output) followed by the action scaling."""

    def __init__(self, actor: Any, scales: torch.Tensor, offsets: torch.Tensor) -> None:
        super().__init__()
        self.policy = actor.as_onnx(verbose=False).cpu().eval()
        self.register_buffer("scales", scales.detach().float().cpu().reshape(1, -1).clone())
        self.register_buffer("offsets", offsets.detach().float().cpu().reshape(1, -1).clone())

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        actions = self.policy(obs)
        return actions, actions * self.scales + self.offsets


def normaliser_stats(actor: Any, obs_dim: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``(mean, std)`` of the actor's observation normaliser (zeros/ones when it has none), on the CPU."""
    norm = actor.obs_normalizer
    if hasattr(norm, "mean") and hasattr(norm, "std"):
        return norm.mean.detach().float().cpu(), norm.std.detach().float().cpu()
    return torch.zeros(obs_dim), torch.ones(obs_dim)


def export_onnx(
    actor: Any,
    scales: torch.Tensor,
    offsets: torch.Tensor,
    obs_dim: int,
    path: str | Path,
    metadata: dict[str, Any] | None = None,
) -> Path:
    """Write ``actor`` to ONE self-contained ONNX file at ``path`` (dynamic batch, opset 18).

    ``metadata`` values are stored JSON-encoded in the model's ``metadata_props``. The file is checked
    with ``onnx.checker.check_model``.
    """
    import onnx

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    module = DeployedPolicy(actor, scales, offsets).eval()
    dummy = torch.zeros(2, obs_dim)
    quiet = logging.getLogger("torch.onnx")
    level = quiet.level
    quiet.setLevel(logging.ERROR)
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            program = torch.onnx.export(
                module,
                (dummy,),
                dynamo=True,
                external_data=False,
                opset_version=OPSET,
                input_names=[INPUT_NAME],
                output_names=list(OUTPUT_NAMES),
                dynamic_shapes={"obs": {0: torch.export.Dim("batch")}},
                verbose=False,
            )
    finally:
        quiet.setLevel(level)
    model = program.model_proto
    del model.metadata_props[:]
    for key, value in (metadata or {}).items():
        entry = model.metadata_props.add()
        entry.key, entry.value = key, json.dumps(value)
    model.producer_name = "umv_lab"
    onnx.checker.check_model(model, full_check=True)
    onnx.save_model(model, str(path), save_as_external_data=False)
    return path


@torch.no_grad()
def torch_actions(actor: Any, obs: torch.Tensor, group_dims: dict[str, int]) -> torch.Tensor:
    """The torch actor's deterministic action for flat raw observations split into its groups."""
    from tensordict import TensorDict

    device = next(actor.parameters()).device
    parts = torch.split(obs.to(device), list(group_dims.values()), dim=1)
    td = TensorDict(dict(zip(group_dims, parts)), batch_size=[obs.shape[0]])
    return actor(td).cpu()


@dataclass
class ParityResult:
    """onnxruntime against torch over ``num_samples`` observations.

    Every action must agree within ``tol * max(1, |torch value|)``: an absolute ``tol`` near zero, a relative one
    for large values; joint j's setpoint (``scale_j * action + offset_j``) within that times ``max(1, |scale_j|)``.
    Two float32 implementations (onnxruntime's and torch's matrix kernels) round differently, and their difference
    grows with the value: a wheel setpoint of ~100 rad/s has a float32 spacing of 7.6e-6, and the flip's
    [512, 256, 128] actor gave actions of up to ~21 that differ by 1.05e-5 (2026-12-25); a wrong normaliser or
    weight is off by orders of magnitude more.
    """

    num_samples: int
    max_abs_diff: dict[str, float]  # per output
    max_scaled_diff: dict[str, float]  # per output: max |diff| / its tolerance's factor of ``tol``
    setpoint_diff: dict[str, float]  # per joint, absolute
    setpoint_scaled_diff: dict[str, float]  # per joint, scaled as above
    max_value: dict[str, float]  # per output: the largest |torch value|
    tol: float

    @property
    def ok(self) -> bool:
        return all(d <= self.tol for d in self.max_scaled_diff.values())

    def line(self) -> str:
        used = {k: d / self.tol for k, d in self.max_scaled_diff.items()}
        per_joint = ", ".join(f"{j} {d / self.tol:.2f}" for j, d in self.setpoint_scaled_diff.items())
        return (
            f"parity onnxruntime vs torch on {self.num_samples} raw observations (tol {self.tol:g}): "
            f"actions max |diff| {self.max_abs_diff['actions']:.2e} (|actions| up to {self.max_value['actions']:.3g}), "
            f"{used['actions']:.2f} of tol x max(1, |action|); joint_setpoints max |diff| "
            f"{self.max_abs_diff['joint_setpoints']:.2e}, {used['joint_setpoints']:.2f} of that x max(1, |scale|) "
            f"(per joint {per_joint}) {'OK' if self.ok else 'FAILED'}"
        )


def check_parity(
    path: str | Path,
    actor: Any,
    group_dims: dict[str, int],
    scales: torch.Tensor,
    offsets: torch.Tensor,
    num_samples: int = 10_000,
    tol: float = 1e-5,
    seed: int = 0,
    joint_names: list[str] | None = None,
) -> ParityResult:
    """Compare the ONNX file with the torch actor on raw observations drawn ~ N(normaliser mean, std)."""
    obs_dim = sum(group_dims.values())
    mean, std = normaliser_stats(actor, obs_dim)
    gen = torch.Generator().manual_seed(seed)
    obs = mean + std * torch.randn(num_samples, obs_dim, generator=gen)
    ref_actions = torch_actions(actor, obs, group_dims)
    ref = {"actions": ref_actions.numpy(), "joint_setpoints": (ref_actions * scales.cpu() + offsets.cpu()).numpy()}
    got = dict(zip(ref, OnnxPolicy(path).run(obs.numpy())))
    diff = {k: np.abs(got[k] - ref[k]) for k in ref}
    action_tol = np.maximum(1.0, np.abs(ref["actions"]))
    scaled = {  # a setpoint is scale * action + offset: the action's tolerance, carried through the scale
        "actions": diff["actions"] / action_tol,
        "joint_setpoints": diff["joint_setpoints"] / (action_tol * np.maximum(1.0, np.abs(scales.cpu().numpy()))),
    }
    names = joint_names or [f"joint_{j}" for j in range(ref["joint_setpoints"].shape[1])]
    return ParityResult(
        num_samples=num_samples,
        max_abs_diff={k: float(d.max()) for k, d in diff.items()},
        max_scaled_diff={k: float(d.max()) for k, d in scaled.items()},
        setpoint_diff={n: float(d) for n, d in zip(names, diff["joint_setpoints"].max(axis=0))},
        setpoint_scaled_diff={n: float(d) for n, d in zip(names, scaled["joint_setpoints"].max(axis=0))},
        max_value={k: float(np.abs(v).max()) for k, v in ref.items()},
        tol=tol,
    )
