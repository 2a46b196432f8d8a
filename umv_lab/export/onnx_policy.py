"""An exported policy in onnxruntime: numpy in, numpy out, and its metadata; torch-free at import, so that
the deploy runtime and the orchestrator load policies without torch."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from umv_lab.errors import ConfigError, first_line

if TYPE_CHECKING:
    import onnxruntime
    import torch

INPUT_NAME = "obs"
OUTPUT_NAMES = ("actions", "joint_setpoints")


def open_session(path: str | Path, single_thread: bool = False) -> onnxruntime.InferenceSession:
    """An onnxruntime CPU session of ``path``; a missing or unloadable file is a one-line :class:`ConfigError`."""
    import onnxruntime as ort

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"policy '{path}' does not exist (give an .onnx file written by umv export)")
    opts = ort.SessionOptions()
    opts.log_severity_level = 3
    if single_thread:
        opts.intra_op_num_threads = opts.inter_op_num_threads = 1
    try:
        return ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # onnxruntime's own error types
        raise ConfigError(
            f"policy '{path}' is not an ONNX model that onnxruntime can load: {first_line(e)[:200]}"
        ) from None


def session_metadata(session: onnxruntime.InferenceSession, path: str | Path) -> dict[str, Any]:
    """The JSON-decoded ``metadata_props`` of a session's model."""
    raw = session.get_modelmeta().custom_metadata_map
    try:
        return {k: json.loads(v) for k, v in raw.items()}
    except json.JSONDecodeError as e:
        raise ConfigError(f"{path}: metadata value is not JSON ({e})") from None


def read_metadata(path: str | Path) -> dict[str, Any]:
    """The JSON-decoded metadata of an ONNX file."""
    return session_metadata(open_session(path), path)


class OnnxPolicy:
    """An exported policy on the CPU; ``metadata`` holds its decoded contract, ``input_dim`` its input width
    (None where the width is symbolic). ``single_thread``: one intra- and inter-op thread."""

    def __init__(self, path: str | Path, single_thread: bool = False) -> None:
        self.path = Path(path)
        self.session = open_session(self.path, single_thread)
        self.metadata = session_metadata(self.session, self.path)
        width = self.session.get_inputs()[0].shape[1]
        self.input_dim: int | None = width if isinstance(width, int) else None

    def run(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(actions, joint_setpoints)`` for raw observations ``(batch, obs_dim)``."""
        actions, setpoints = self.session.run(list(OUTPUT_NAMES), {INPUT_NAME: np.asarray(obs, dtype=np.float32)})
        return actions, setpoints

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """Raw actions ``(batch, A)`` in float64 for raw observations ``(batch, obs_dim)``."""
        (actions,) = self.session.run(["actions"], {INPUT_NAME: np.asarray(obs, dtype=np.float32)})
        return actions.astype(np.float64)

    def __call__(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """Action tensor for an environment's observation groups (concatenated in the metadata's group order)."""
        import torch

        groups = self.metadata.get("obs_groups", ["actor"])
        x = torch.cat([obs[g] for g in groups], dim=1)
        actions, _ = self.run(x.detach().cpu().numpy())
        return torch.from_numpy(actions).to(x.device)
