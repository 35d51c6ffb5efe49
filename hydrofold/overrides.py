"""Settings changed from the command line: ``KEY=VALUE`` over a scene or its geometry file.

A key is the dotted path of a value in the scene file (``loading.mu_end``, ``mesh.size``) or,
after ``geometry.``, in its geometry file (``geometry.layers.film.thickness``,
``geometry.rims.0.width``). An element of an array of tables (layers, rims, regions, holes) is
chosen by its ``name`` or by its index. Values are TOML scalars (``0.05``, ``true``,
``"film"``; a bare word is a string). The changed tables are then checked like a file: an
unknown key or a value of the wrong type is an error naming the file and the key. FE-free.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Sequence
from typing import Any

from hydrofold.config import ConfigError

GEOMETRY = "geometry."


def parse_value(text: str) -> Any:
    """A TOML scalar (number, boolean, quoted string, array); a bare word is a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_setting(text: str, multiple: bool = False) -> tuple[str, list[Any]]:
    """``KEY=VALUE`` (or ``KEY=V1,V2,...`` with ``multiple``) → (key, values)."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or not value.strip():
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE"
                          + (" or KEY=V1,V2,..." if multiple else ""))
    parts = _top_level_items(value) if multiple else [value]
    return key, [parse_value(p.strip()) for p in parts]


def _top_level_items(text: str) -> list[str]:
    """``text`` split at the commas outside brackets, braces and quotes, so one value of
    several may be a list: ``["x=0", "y=x"],["x=0"]`` is two values."""
    items, depth, quote, start = [], 0, None, 0
    for i, c in enumerate(text):
        if quote:
            quote = None if c == quote else quote
        elif c in "\"'":
            quote = c
        elif c in "[{":
            depth += 1
        elif c in "]}":
            depth -= 1
        elif c == "," and depth == 0:
            items.append(text[start:i])
            start = i + 1
    return [*items, text[start:]]


def split_overrides(overrides: Sequence[tuple[str, Any]]
                    ) -> tuple[list[tuple[str, Any]], list[tuple[str, Any]]]:
    """(scene file overrides, geometry file overrides without the ``geometry.`` prefix)."""
    scene = [(k, v) for k, v in overrides if not k.startswith(GEOMETRY)]
    geometry = [(k[len(GEOMETRY):], v) for k, v in overrides if k.startswith(GEOMETRY)]
    return scene, geometry


def apply(table: dict, overrides: Sequence[tuple[str, Any]], where: str) -> dict:
    """A copy of ``table`` with each (dotted key, value) set; ``where`` names the file."""
    table = copy.deepcopy(table)
    for key, value in overrides:
        parts = key.split(".")
        node: Any = table
        for depth, part in enumerate(parts[:-1]):
            node = _child(node, part, f"{where}: --set {key}", ".".join(parts[:depth]))
        if not isinstance(node, dict):
            raise ConfigError(f"{where}: --set {key}: {'.'.join(parts[:-1])} is not a table")
        node[parts[-1]] = value
    return table


def _child(node: Any, part: str, where: str, path: str) -> Any:
    """The table (created if absent) or array element ``part`` of ``node``."""
    here = path or "the top level"
    if isinstance(node, list):
        names = [item.get("name") for item in node if isinstance(item, dict)]
        if part.isdigit() and int(part) < len(node):
            return node[int(part)]
        if part in names:
            return node[names.index(part)]
        raise ConfigError(f"{where}: {here} has no element {part!r}; elements are "
                          f"{', '.join(str(n) for n in names if n) or ''}"
                          f"{' or ' if any(names) else ''}indices 0-{len(node) - 1}")
    if not isinstance(node, dict):
        raise ConfigError(f"{where}: {here} is a value, not a table")
    child = node.setdefault(part, {})
    if not isinstance(child, dict | list):
        raise ConfigError(f"{where}: {path + '.' if path else ''}{part} is a value, not a table")
    return child
