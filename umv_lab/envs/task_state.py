"""State of a task's terms that outlives a step (terrain levels, curriculum memories), kept in one place.

A term registers a named state object on ``env.task_state``; checkpoints, resume and replay gather and
restore all of them through :meth:`TaskState.state_dict` and :meth:`TaskState.load_state_dict`, without
knowing which terms the task has.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, TypeVar

# Checkpoints written before this module kept ``infos["env_state"] = {"terrain_level": levels}``.
_LEGACY_ENV_STATE = {"terrain_level": ("ring_world", "level")}


class StateObject(Protocol):
    """A term's state: tensors (CPU copies when saved) and plain data, restorable from what it saved."""

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...


S = TypeVar("S", bound=StateObject)


class TaskState:
    """Named state objects of the task's terms.

    An object may be created lazily (at its term's first call); state loaded before it exists is kept and
    handed to it when it is created, and saved again meanwhile.
    """

    def __init__(self) -> None:
        self._objects: dict[str, StateObject] = {}
        self._pending: dict[str, dict[str, Any]] = {}

    def get(self, name: str) -> StateObject | None:
        """The object registered as ``name``, or None."""
        return self._objects.get(name)

    def get_or_create(self, name: str, factory: Callable[[], S]) -> S:
        """The object registered as ``name``; created with ``factory()`` (and given any loaded state) if absent."""
        obj = self._objects.get(name)
        if obj is None:
            obj = factory()
            if name in self._pending:
                obj.load_state_dict(self._pending.pop(name))
            self._objects[name] = obj
        return obj  # type: ignore[return-value]

    def names(self) -> list[str]:
        """Names of the registered objects."""
        return list(self._objects)

    def state_dict(self) -> dict[str, dict[str, Any]]:
        """Every object's ``state_dict()`` by name (plus loaded state of objects not created yet)."""
        return {**self._pending, **{name: obj.state_dict() for name, obj in self._objects.items()}}

    def load_state_dict(self, state: dict[str, dict[str, Any]]) -> list[str]:
        """Restore the objects saved in ``state``; returns their names. Objects not created yet get theirs later."""
        for name, saved in state.items():
            obj = self._objects.get(name)
            if obj is None:
                self._pending[name] = saved
            else:
                obj.load_state_dict(saved)
        return list(state)


def from_legacy_env_state(env_state: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """A :meth:`TaskState.state_dict` from a checkpoint's old ``infos["env_state"]`` (``{"terrain_level": t}``)."""
    state: dict[str, dict[str, Any]] = {}
    for key, value in env_state.items():
        if key in _LEGACY_ENV_STATE:
            name, field = _LEGACY_ENV_STATE[key]
            state.setdefault(name, {})[field] = value
    return state
