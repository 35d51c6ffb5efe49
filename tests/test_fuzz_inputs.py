"""Fuzzed scene and geometry files (hypothesis): a real scene or its geometry with one value
replaced by something wrong (a wrong type, NaN, inf, a negative, zero or huge number, an empty
or enormous list, a deep table) or one key removed. Every case loads, or fails with one
ConfigError line that names the file; nothing else escapes. FE-free and fast."""

from __future__ import annotations

import math
import os
import shutil
import tomllib
from pathlib import Path
from typing import Any

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hydrofold.config import ConfigError  # noqa: E402
from hydrofold.scene import load_scene  # noqa: E402

REPOSITORY = Path(__file__).resolve().parent.parent
SCENES = sorted((REPOSITORY / "scenes").glob("*.toml"))

#: Values that are wrong for most keys, and some that are right for many.
BAD_VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, 0, -3, 1e308, -1e308, 1e-320,
                     True, "", "x", "ü\u0000", [], [[]], {}, [1.0] * 2000,
                     {"a": {"b": {"c": {"d": {"e": 1}}}}}]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-10**30, max_value=10**30),
    st.text(max_size=20),
    st.lists(st.floats(-1e3, 1e3), max_size=5),
)


def leaves(table: Any, path: tuple = ()) -> list[tuple]:
    """Paths (tuples of keys and list indices) to every value in a TOML tree."""
    if isinstance(table, dict):
        return [p for k, v in table.items() for p in [path + (k,)] + leaves(v, path + (k,))]
    if isinstance(table, list):
        return [p for i, v in enumerate(table) for p in [path + (i,)] + leaves(v, path + (i,))]
    return []


def changed(table: dict, path: tuple, value: Any, remove: bool) -> dict:
    import copy

    table = copy.deepcopy(table)
    node = table
    for key in path[:-1]:
        node = node[key]
    if remove and isinstance(node, dict):
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return table


def dump(value: Any) -> str:
    """A TOML value (inline), written by hand: tomllib has no writer."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return '"' + "".join(c if c.isprintable() and c not in '"\\' else f"\\u{ord(c):04x}"
                             for c in value) + '"'
    if isinstance(value, list):
        return "[" + ", ".join(dump(v) for v in value) + "]"
    return "{" + ", ".join(f"{dump(str(k))} = {dump(v)}" for k, v in value.items()) + "}"


def write_toml(path: Path, table: dict) -> None:
    path.write_text("".join(f"{dump(str(k))} = {dump(v)}\n" for k, v in table.items()))


#: Cases per run: a few hundred in the test suite; HYDROFOLD_FUZZ_EXAMPLES=3000 for a longer
#: search (benchmarks/RESULTS.md, "Fuzzed input").
EXAMPLES = int(os.environ.get("HYDROFOLD_FUZZ_EXAMPLES", "300"))


@settings(max_examples=EXAMPLES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_broken_value_is_one_message_naming_the_file(tmp_path_factory, data):
    scene_path = data.draw(st.sampled_from(SCENES), label="scene")
    scene = tomllib.loads(scene_path.read_text())
    geometry_path = (scene_path.parent / scene["geometry"]).resolve()
    geometry = tomllib.loads(geometry_path.read_text())
    target = data.draw(st.sampled_from(["scene", "geometry"]), label="file")
    table = scene if target == "scene" else geometry
    path = data.draw(st.sampled_from(leaves(table)), label="key")
    value = data.draw(BAD_VALUES, label="value")
    remove = data.draw(st.booleans(), label="remove")
    table = changed(table, path, value, remove)
    if target == "scene":
        scene = table
    else:
        geometry = table
    folder = tmp_path_factory.mktemp("fuzz")
    for drawing in geometry_path.parent.glob("*.svg"):
        shutil.copy(drawing, folder)
    if "geometry" in scene:
        scene["geometry"] = "geometry.toml"
    write_toml(folder / "geometry.toml", geometry)
    write_toml(folder / "scene.toml", scene)
    try:
        load_scene(str(folder / "scene.toml"))
    except ConfigError as err:
        message = str(err)
        assert "\n" not in message, message
        assert message.startswith(str(folder)) or message.startswith("no scene named"), message
