"""Resuming a run whose observation groups gained terms: the checkpoint's models widened to the new inputs.

A resumed actor or critic that now sees more terms keeps every weight it learnt; each added term's input columns
start with zero weights in the first layer (so the model computes exactly what it did) and with the fresh
normaliser's statistics (mean 0, variance 1), and the optimiser's moments for them start at zero. Every saved term
must still be there with its width (terms may be added anywhere, not removed or resized): anything else is
refused with one error naming the difference.
"""

from __future__ import annotations

from typing import Any

import torch

from umv_lab.errors import ConfigError
from umv_lab.managers.observation_manager import group_term_names

MODEL_INPUTS = "model_inputs"  # key in a checkpoint's infos: model -> the terms (name, width) it reads
Layout = dict[str, list[tuple[str, int]]]  # observation group -> its terms (name, width) in order


def model_terms(groups: list[str], names: dict[str, list[str]]) -> list[str]:
    """The terms a model reads from observation ``groups`` (concatenated in order), from each group's names."""
    return [t for g in groups for t in names[g]]


def old_columns(model: str, old_terms: list[str], new_terms: list[tuple[str, int]], old_width: int) -> torch.Tensor:
    """For each input column of the saved model, its column in the new one ``(old_width,)``."""
    start, where = 0, {}
    for name, width in new_terms:
        where[name] = (start, width)
        start += width
    missing = [t for t in old_terms if t not in where]
    if missing:
        raise ConfigError(
            f"resume: the checkpoint's {model} reads term(s) {', '.join(missing)}, which this configuration no longer "
            f"has; terms may be added to a resumed run's observations, not removed"
        )
    cols = [c for t in old_terms for c in range(where[t][0], where[t][0] + where[t][1])]
    if len(cols) != old_width:
        raise ConfigError(
            f"resume: the checkpoint's {model} takes {old_width} inputs, but its terms ({', '.join(old_terms)}) are "
            f"{len(cols)} wide in this configuration; a term may not change its width"
        )
    return torch.tensor(cols, dtype=torch.long)


def widen_tensor(old: torch.Tensor, fresh: torch.Tensor, cols: torch.Tensor, zero_fill: bool) -> torch.Tensor:
    """``fresh``'s shape with ``old``'s last-axis columns at ``cols``; the rest zero or ``fresh``'s values."""
    out = torch.zeros_like(fresh) if zero_fill else fresh.detach().clone()
    out[..., cols.to(out.device)] = old.to(out.device, out.dtype)
    return out


def widen_state(
    old: dict[str, torch.Tensor], fresh: dict[str, torch.Tensor], cols: torch.Tensor
) -> tuple[dict[str, torch.Tensor], set[str]]:
    """A saved model state dict on the new inputs, and the names of the tensors widened (module doc)."""
    out, widened = {}, set()
    for key, new in fresh.items():
        saved = old[key]
        if saved.shape == new.shape:
            out[key] = saved
        elif saved.shape[:-1] == new.shape[:-1] and saved.shape[-1] == len(cols):
            out[key] = widen_tensor(saved, new, cols, zero_fill=key.endswith("weight"))
            widened.add(key)
        else:
            raise ConfigError(
                f"resume: '{key}' is {tuple(saved.shape)} in the checkpoint and {tuple(new.shape)} here; only the "
                f"input width may differ (the network's hidden sizes must match)"
            )
    return out, widened


def model_inputs(alg: Any, layout: Layout) -> dict[str, list[list[Any]]]:
    """The terms (name, width) each of ``alg``'s models reads, for a checkpoint's ``infos[MODEL_INPUTS]``."""
    return {name: [[n, w] for n, w in _reads(model, layout)] for name, model in _models(alg).items()}


def saved_terms(loaded: dict[str, Any], model: str, saved_run: dict[str, Any] | None) -> list[str] | None:
    """The terms the checkpoint's ``model`` reads: from its ``infos`` (written since they carry them), else from the
    run's saved ``observations`` and ``obs_groups`` (``umv_lab.rl.train.saved_observations``)."""
    recorded = (loaded.get("infos") or {}).get(MODEL_INPUTS)
    if recorded and model in recorded:
        return [str(n) for n, _ in recorded[model]]
    if not saved_run:
        return None
    groups = (saved_run.get("obs_groups") or {}).get(model)
    return model_terms(groups, group_term_names(saved_run["observations"])) if groups else None


def widen_checkpoint(loaded: dict[str, Any], alg: Any, saved_run: dict[str, Any] | None, new: Layout) -> list[str]:
    """Widen ``loaded`` in place to ``alg``'s models where their observation terms grew; one line per model widened.

    ``saved_run``: the saved run's ``observations`` and ``obs_groups`` (for checkpoints without ``infos``
    recording their inputs); ``new``: this run's groups' terms.
    """
    by_param: dict[int, torch.Tensor] = {}
    notes = []
    for name, model in _models(alg).items():
        key = f"{name}_state_dict"
        width = int(model.obs_dim)
        saved_width = _input_width(loaded[key])
        if saved_width is None or saved_width == width:
            continue
        old_terms = saved_terms(loaded, name, saved_run)
        if old_terms is None:
            raise ConfigError(
                f"resume: the checkpoint's {name} takes {saved_width} inputs and this configuration's {width}, and "
                f"the checkpoint does not say which terms it read"
            )
        new_terms = _reads(model, new)
        cols = old_columns(name, old_terms, new_terms, saved_width)
        loaded[key], widened = widen_state(loaded[key], model.state_dict(), cols)
        for pname, p in model.named_parameters():
            if pname in widened:
                by_param[id(p)] = cols
        added = [n for n, _ in new_terms if n not in old_terms]
        notes.append(f"{name} {saved_width} -> {width} inputs (added, starting at zero weight: {', '.join(added)})")
    if by_param:
        _widen_optimizer(loaded["optimizer_state_dict"], alg.optimizer, by_param)
    return notes


def _models(alg: Any) -> dict[str, Any]:
    return {"actor": alg._raw_actor, "critic": alg._raw_critic}


def _reads(model: Any, layout: Layout) -> list[tuple[str, int]]:
    """The terms (name, width) ``model`` reads from its observation groups in ``layout``, in input order."""
    return [t for g in model.obs_groups for t in layout[g]]


def _input_width(state: dict[str, torch.Tensor]) -> int | None:
    """The input width of a saved MLP model (its normaliser's, else its first layer's), None if not found."""
    for key in ("obs_normalizer._mean", "mlp.0.weight"):
        if key in state:
            return int(state[key].shape[-1])
    return None


def _widen_optimizer(
    saved: dict[str, Any], optimizer: torch.optim.Optimizer, by_param: dict[int, torch.Tensor]
) -> None:
    """The saved optimiser moments of the widened parameters, with zero moments for the new columns."""
    index = 0
    for group in optimizer.param_groups:
        for p in group["params"]:
            cols = by_param.get(id(p))
            state = saved["state"].get(index)
            if cols is not None and state is not None:
                for k, v in state.items():
                    if torch.is_tensor(v) and v.dim() > 0 and v.shape != p.shape:
                        state[k] = widen_tensor(v, torch.zeros_like(p), cols, zero_fill=True)
            index += 1
