"""The one option grammar of every ``umv`` command.

Each argument is one of:

- ``name=value``: an option the command declares (:class:`Option`: a type, a default, aliases); a name
  without a dot that the command does not declare is an error naming the closest option;
- ``a.b=value``, ``+a.b=value``, ``~a.b``: a configuration override (``umv_lab.config.loader``), for the
  commands that build an environment (``Command.overrides``);
- a bare value: the command's positional option, if it has one (``umv export <run dir>``).

The same setting has the same spelling in every command: ``env.num_envs=`` sets the number of environments
everywhere (``num_envs=`` is its alias), ``sim.device=`` the device, ``task=`` a task name or YAML file.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from umv_lab.errors import ConfigError, did_you_mean

KINDS = ("str", "int", "float", "bool", "strs", "ints", "floats")
_WORDS = {"int": "an integer", "float": "a number", "bool": "true or false"}
_OVERRIDE_HINT = "configuration overrides: a.b=value, +a.b=value, ~a.b"


@dataclass(frozen=True)
class Option:
    """One option of a command.

    ``kind``: ``str``, ``int``, ``float``, ``bool`` (``true``/``false``), or a list of one of the first three
    (``strs``, ``ints``, ``floats``: ``0,0.4`` or ``[0, 0.4]``). ``positive``: numbers must be > 0.
    ``choices``: the valid texts. ``positional``: may be given as a bare argument. ``override``: the option
    is a configuration key; its text is passed on as the override ``name=value`` (the configuration checks
    its type against the task's value), in the order given.
    """

    name: str
    kind: str = "str"
    default: Any = None
    help: str = ""
    aliases: tuple[str, ...] = ()
    positive: bool = False
    choices: tuple[str, ...] = ()
    positional: bool = False
    override: bool = False

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"option {self.name}: unknown kind '{self.kind}'; valid: {', '.join(KINDS)}")

    def parse(self, command: str, typed: str, text: str) -> Any:
        """The value of ``text`` (given as ``typed=text``), or a one-line ConfigError."""
        if self.kind in ("strs", "ints", "floats"):
            items = [x.strip() for x in text.strip().removeprefix("[").removesuffix("]").split(",")]
            return [self._scalar(command, typed, x, self.kind[:-1]) for x in items if x]
        return self._scalar(command, typed, text, self.kind)

    def _scalar(self, command: str, typed: str, text: str, kind: str) -> Any:
        value: Any = text
        if kind == "bool":
            if text.strip().lower() not in ("true", "false"):
                raise ConfigError(f"{command}: {typed} must be true or false, got '{text}'")
            value = text.strip().lower() == "true"
        elif kind in ("int", "float"):
            try:
                value = int(text) if kind == "int" else float(text)
            except ValueError:
                value = None
            if value is None or (self.positive and value <= 0):
                words = ("a positive " + _WORDS[kind].split(" ", 1)[1]) if self.positive else _WORDS[kind]
                raise ConfigError(f"{command}: {typed} must be {words}, got '{text}'")
        if self.choices and value not in self.choices:
            raise ConfigError(
                f"{command}: unknown {typed} '{value}'{did_you_mean(str(value), self.choices)}; "
                f"valid: {', '.join(self.choices)}"
            )
        return value

    def usage(self) -> str:
        """``name=<kind>`` and its help, default and aliases, for a command's help."""
        alias = f" (alias: {', '.join(f'{a}=' for a in self.aliases)})" if self.aliases else ""
        default = "" if self.default in (None, "") else f" [default {_text(self.default)}]"
        choices = f" ({'|'.join(self.choices)})" if self.choices else ""
        return f"  {self.name + '=<' + self.kind + '>':<26} {self.help}{choices}{default}{alias}"


def num_envs_option(help: str, kind: str = "int", default: Any = None, **settings: Any) -> Option:
    """The number of environments, spelt ``env.num_envs=`` in every command (``num_envs=`` its alias)."""
    return Option("env.num_envs", kind, default, help, aliases=("num_envs",), **settings)


def _text(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list | tuple):
        return ",".join(map(str, value))
    return str(value)


@dataclass(frozen=True)
class Command:
    """A command's options; ``overrides``: it also takes configuration overrides; ``program``: what the usage
    line starts with (a script outside ``umv`` names itself, e.g. ``python -m umv_lab.capability.kip``)."""

    name: str
    options: tuple[Option, ...]
    overrides: bool = False
    usage: str = ""
    program: str = "umv"

    def _by_spelling(self) -> dict[str, Option]:
        spelled = {o.name: o for o in self.options}
        spelled.update({a: o for o in self.options for a in o.aliases})
        return spelled

    def parse(self, args: Sequence[str]) -> tuple[dict[str, Any], list[str]]:
        """``(options, overrides)``: every declared option (its default where not given; a later argument wins)
        and the configuration overrides, in order (``override`` options among them)."""
        spelled = self._by_spelling()
        opts = {o.name: o.default for o in self.options}
        positional = [o for o in self.options if o.positional]
        overrides: list[str] = []
        for arg in args:
            if arg.startswith(("~", "+")):
                self._override(arg, overrides)
                continue
            if "=" not in arg:
                if not positional:
                    raise ConfigError(f"{self.name}: unexpected argument '{arg}'; options are name=value")
                option = positional.pop(0)
                opts[option.name] = option.parse(self.name, option.name, arg)
                continue
            key, text = arg.split("=", 1)
            option = spelled.get(key)
            if option is None:
                if "." not in key:
                    raise ConfigError(self.unknown(key))
                self._override(arg, overrides)
            elif option.override:
                overrides.append(f"{option.name}={text}")
            else:
                opts[option.name] = option.parse(self.name, key, text)
                if option in positional:
                    positional.remove(option)
        return opts, overrides

    def _override(self, arg: str, overrides: list[str]) -> None:
        if not self.overrides:
            raise ConfigError(self.unknown(arg.lstrip("~+").split("=", 1)[0]))
        overrides.append(arg)

    def unknown(self, key: str) -> str:
        """The one-line error for an option ``key`` the command does not have."""
        names = list(self._by_spelling())
        valid = ", ".join(o.name + "".join(f" (or {a})" for a in o.aliases) for o in self.options) or "none"
        hint = f"; {_OVERRIDE_HINT}" if self.overrides else ""
        return f"{self.name}: unknown option '{key}'{did_you_mean(key, names)}; valid: {valid}{hint}"

    def parse_or_usage(self, args: Sequence[str]) -> dict[str, Any] | None:
        """The options of a script's ``args`` (no overrides), or None after printing the error and the usage to
        stderr (the script then exits with 2, as ``umv`` does for a ConfigError)."""
        try:
            opts, _ = self.parse(args)
        except ConfigError as e:
            print(f"{e}\n{self.help()}", file=sys.stderr)
            return None
        return opts

    def help(self) -> str:
        """The command's usage line and its options."""
        lines = [f"usage: {self.program} {self.usage or self.name}".rstrip(), "options:"]
        lines += [o.usage() for o in self.options]
        if self.overrides:
            lines.append(_OVERRIDE_HINT)
        return "\n".join(lines)
