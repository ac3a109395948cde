"""Loading and validating scene files. Every error names the file, the key and what was expected."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import tomllib

from scenes.model import (
    INTERPOLATIONS,
    RGB,
    STAGES,
    TOLERANCE_MODELS,
    Line2D,
    Point2D,
    Scene,
    Tolerance,
    Triangle2D,
)

LIBRARY = Path(__file__).resolve().parent
MAX_SIDE = 16384
# Pixel coordinates of 2D primitives: far outside any image is allowed (clipping), but not past what int32 holds.
MAX_COORDINATE = 2**31 - 1


class SceneError(ValueError):
    """A scene file that cannot be used; the message names file and key."""


class _Fields:
    """Reads one table of a scene file, remembering where it is for error messages."""

    def __init__(self, source: str, where: str, table: Any) -> None:
        self.source = source
        self.where = where
        if not isinstance(table, dict):
            self.fail(where, f"expected a table, got {_kind(table)}")
        self.table: dict[str, Any] = table

    def fail(self, key: str, message: str) -> None:
        raise SceneError(f"{self.source}: {key}: {message}")

    def key(self, name: str) -> str:
        return f"{self.where}.{name}" if self.where else name

    def check_keys(self, allowed: tuple[str, ...]) -> None:
        for name in self.table:
            if name not in allowed:
                self.fail(self.key(name), f"unknown key; expected one of {', '.join(allowed)}")

    def get(self, name: str, default: Any = None, *, required: bool = False) -> Any:
        if name not in self.table:
            if required:
                self.fail(self.key(name), "missing required key")
            return default
        return self.table[name]

    def string(self, name: str, default: str = "", *, required: bool = False, choices: tuple[str, ...] = ()) -> str:
        value = self.get(name, default, required=required)
        if not isinstance(value, str):
            self.fail(self.key(name), f"expected a string, got {_kind(value)}")
        if choices and value not in choices:
            self.fail(self.key(name), f"expected one of {', '.join(choices)}, got {value!r}")
        return str(value)

    def integer(self, name: str, default: int, lo: int, hi: int) -> int:
        value = self.get(name, default)
        return _integer(self, self.key(name), value, lo, hi)


def _kind(value: Any) -> str:
    return {
        dict: "a table",
        list: "an array",
        str: "a string",
        bool: "a boolean",
        float: "a float",
        int: "an integer",
    }.get(type(value), type(value).__name__)


def _integer(fields: _Fields, key: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and not math.isfinite(value):
            fields.fail(key, f"expected an integer in {lo}..{hi}, got {value}")
        fields.fail(key, f"expected an integer in {lo}..{hi}, got {_kind(value)} {value!r}")
    if not lo <= value <= hi:
        fields.fail(key, f"expected an integer in {lo}..{hi}, got {value}")
    return int(value)


def _int_list(fields: _Fields, key: str, value: Any, count: int, lo: int, hi: int, what: str) -> list[int]:
    if not isinstance(value, list) or len(value) != count:
        got = f"{len(value)} values" if isinstance(value, list) else _kind(value)
        fields.fail(key, f"expected {what}, got {got}")
    return [_integer(fields, f"{key}[{i}]", v, lo, hi) for i, v in enumerate(value)]


def _color(fields: _Fields, key: str, value: Any) -> RGB:
    r, g, b = _int_list(fields, key, value, 3, 0, 255, "a colour [r, g, b] with channels in 0..255")
    return (r, g, b)


def _point(fields: _Fields, key: str, value: Any) -> Point2D:
    x, y = _int_list(fields, key, value, 2, -MAX_COORDINATE, MAX_COORDINATE, "a pixel position [x, y] of integers")
    return (x, y)


def _colors(fields: _Fields, count: int) -> tuple[tuple[RGB, ...], bool]:
    """`color = [r, g, b]` (one for all vertices, flat) or `colors = [[r, g, b], ...]` (one per vertex)."""
    has_one, has_many = "color" in fields.table, "colors" in fields.table
    if has_one == has_many:
        fields.fail(fields.where, "expected exactly one of 'color' (one colour) or 'colors' (one per vertex)")
    if has_one:
        c = _color(fields, fields.key("color"), fields.table["color"])
        return (c,) * count, True
    value = fields.table["colors"]
    if not isinstance(value, list) or len(value) != count:
        got = f"{len(value)}" if isinstance(value, list) else _kind(value)
        fields.fail(fields.key("colors"), f"expected {count} colours, got {got}")
    return tuple(_color(fields, f"{fields.key('colors')}[{i}]", c) for i, c in enumerate(value)), False


def _array_of_tables(fields: _Fields, name: str) -> Iterator[_Fields]:
    value = fields.get(name, [])
    if not isinstance(value, list):
        fields.fail(name, f"expected an array of tables ([[{name}]]), got {_kind(value)}")
    for i, table in enumerate(value):
        yield _Fields(fields.source, f"{name}[{i}]", table)


def parse_scene(data: dict[str, Any], source: str, path: Path | None = None) -> Scene:
    """Validate a parsed TOML document; `source` names it in errors."""
    top = _Fields(source, "", data)
    top.check_keys(("scene", "lines", "triangles", "tolerance"))
    if "scene" not in data:
        top.fail("scene", "missing required table [scene]")
    head = _Fields(source, "scene", data["scene"])
    head.check_keys(("name", "stage", "description", "size", "background", "interpolation"))
    name = head.string("name", required=True)
    stage = head.string("stage", required=True, choices=STAGES)
    width, height = _int_list(
        head,
        "scene.size",
        head.get("size", required=True),
        2,
        1,
        MAX_SIDE,
        f"[width, height] in 1..{MAX_SIDE}",
    )
    background = _color(head, "scene.background", head.get("background", [255, 255, 255]))
    interpolation = head.string("interpolation", "barycentric", choices=INTERPOLATIONS)

    lines = []
    for f in _array_of_tables(top, "lines"):
        f.check_keys(("from", "to", "color", "colors"))
        start = _point(f, f.key("from"), f.get("from", required=True))
        end = _point(f, f.key("to"), f.get("to", required=True))
        colors, _ = _colors(f, 2)
        lines.append(Line2D(start, end, (colors[0], colors[1])))

    triangles = []
    for f in _array_of_tables(top, "triangles"):
        f.check_keys(("vertices", "color", "colors"))
        value = f.get("vertices", required=True)
        if not isinstance(value, list) or len(value) != 3:
            got = f"{len(value)}" if isinstance(value, list) else _kind(value)
            f.fail(f.key("vertices"), f"expected 3 vertices [x, y], got {got}")
        v = tuple(_point(f, f"{f.key('vertices')}[{i}]", p) for i, p in enumerate(value))
        colors, flat = _colors(f, 3)
        triangles.append(Triangle2D((v[0], v[1], v[2]), (colors[0], colors[1], colors[2]), flat))
    if not lines and not triangles:
        top.fail("scene", "the scene draws nothing: add [[lines]] or [[triangles]]")

    tolerance = None
    if "tolerance" in data:
        t = _Fields(source, "tolerance", data["tolerance"])
        t.check_keys(("model", "lsb", "reason"))
        model = t.string("model", required=True, choices=TOLERANCE_MODELS)
        lsb = t.integer("lsb", 0, 0, 255)
        reason = t.string("reason", required=True)
        if not reason.strip():
            t.fail("tolerance.reason", "an overridden tolerance needs a reason")
        tolerance = Tolerance(model, lsb, reason)

    return Scene(
        name=name,
        stage=stage,
        size=(width, height),
        background=background,
        description=head.string("description"),
        interpolation=interpolation,
        lines=tuple(lines),
        triangles=tuple(triangles),
        tolerance=tolerance,
        path=path,
    )


def load_scene(path: str | Path) -> Scene:
    """Load and validate one scene file."""
    path = Path(path)
    source = _display(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SceneError(f"{source}: no such scene file") from None
    except UnicodeDecodeError as error:
        raise SceneError(f"{source}: not UTF-8 text ({error.reason} at byte {error.start})") from None
    except tomllib.TOMLDecodeError as error:
        raise SceneError(f"{source}: invalid TOML: {error}") from None
    except OSError as error:
        raise SceneError(f"{source}: cannot read ({error.strerror})") from None
    return parse_scene(data, source, path)


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(LIBRARY.parent))
    except ValueError:
        return str(path)


def library_paths(stages: tuple[str, ...] | list[str] = ()) -> list[Path]:
    """The built-in scene files, stage by stage in pipeline order, optionally only some stages."""
    for stage in stages:
        if stage not in STAGES:
            raise SceneError(f"unknown stage {stage!r}; expected one of {', '.join(STAGES)}")
    chosen = [s for s in STAGES if not stages or s in stages]
    return [p for s in chosen for p in sorted((LIBRARY / s).glob("*.toml"))]


def load_library(stages: tuple[str, ...] | list[str] = ()) -> list[Scene]:
    return [load_scene(p) for p in library_paths(stages)]
