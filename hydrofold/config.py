"""Reading TOML tables into dataclasses, with one clear message for every bad value.

A dataclass is the schema: its fields are the allowed keys, their defaults the defaults, their
annotations the types. ``from_table`` refuses unknown keys (naming the allowed ones), missing
required keys, wrong types and, through ``positive``/``choice``/``choices_list`` metadata, bad
values.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


class ConfigError(ValueError):
    """A bad input file: the message names the file, the key and what is allowed."""


def positive(default: Any = dataclasses.MISSING, **kwargs) -> Any:
    """A dataclass field that must be > 0."""
    return dataclasses.field(default=default, metadata={"positive": True}, **kwargs)


def choice(options: tuple[str, ...], default: Any = dataclasses.MISSING) -> Any:
    """A dataclass field restricted to ``options``."""
    return dataclasses.field(default=default, metadata={"choices": options})


def choices_list(options: tuple[str, ...], default: tuple[str, ...]) -> Any:
    """A dataclass list field whose items are each restricted to ``options``."""
    return dataclasses.field(default_factory=lambda: list(default),
                             metadata={"item_choices": options})


def load_toml(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        bad = err.object[err.start:err.start + 1]
        raise ConfigError(f"{path}: not UTF-8 text (byte {err.start}: {bad!r}); TOML files "
                          "are UTF-8") from None


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _convert(value: Any, tp: Any, where: str) -> Any:
    """Check/convert one value against a field annotation."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(tp) if a is not type(None)]
        if type(value) is float and float in options:  # finite, as any float
            return _convert(value, float, where)
        if type(value) in options:  # an exact match wins (keeps 2 an int in str|float|int)
            return value
        errors = []
        for option in options:
            try:
                return _convert(value, option, where)
            except ConfigError as err:
                errors.append(str(err))
        raise ConfigError(errors[0])
    if origin in (list, tuple):
        if not isinstance(value, list):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        args = typing.get_args(tp)
        if origin is tuple and len(args) > 0 and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ConfigError(f"{where}: expected {len(args)} values, got {value!r}")
            return tuple(_convert(v, a, f"{where}[{i}]")
                         for i, (v, a) in enumerate(zip(value, args)))
        item = args[0] if args else Any
        converted = [_convert(v, item, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(converted) if origin is tuple else converted
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a table, got {value!r}")
        _, item = typing.get_args(tp)
        return {k: _convert(v, item, f"{where}.{k}") for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a table, got {value!r}")
        return from_table(tp, value, where)
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
        if not math.isfinite(number):
            raise ConfigError(f"{where}: expected a finite number, got {value!r}")
        return number
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp in (str, bool):
        if not isinstance(value, tp):
            raise ConfigError(f"{where}: expected {_type_name(tp)}, got {value!r}")
        return value
    return value


def from_table(cls: type[T], table: dict[str, Any], where: str) -> T:
    """Build dataclass ``cls`` from a TOML table; ``where`` ("file.toml: [section]") prefixes
    every message."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise ConfigError(
            f"{where}: unknown key{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}; "
            f"allowed: {', '.join(fields)}"
        )
    values = {}
    for name, f in fields.items():
        key_where = f"{where}.{name}"
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{key_where}: required key is missing")
            continue
        value = _convert(table[name], hints[name], key_where)
        if f.metadata.get("positive") and not value > 0:
            raise ConfigError(f"{key_where}: must be > 0, got {value!r}")
        choices = f.metadata.get("choices")
        if choices and value not in choices:
            raise ConfigError(f"{key_where}: {value!r} is not one of {', '.join(choices)}")
        item_choices = f.metadata.get("item_choices", ())
        for i, item in enumerate(value if item_choices else ()):
            if item not in item_choices:
                raise ConfigError(f"{key_where}[{i}]: {item!r} is not one of "
                                  f"{', '.join(item_choices)}")
        values[name] = value
    try:
        return cls(**values)
    except ValueError as err:  # __post_init__ checks
        raise ConfigError(f"{where}: {err}") from None
