"""Loading and validating scene files. Every error names the file, the key and what was expected."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import stat
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import tomllib

from scenes.model import (
    CAMERA_TYPES,
    INTERPOLATIONS,
    INTERPOLATORS,
    MESH_UV_MAPPINGS,
    PROCEDURAL_MESHES,
    PROJECTIONS,
    RGB,
    SKIMAGE_TEXTURES,
    STAGES,
    STAGES_2D,
    TEXTURE_FILTERS,
    TEXTURE_WRAPS,
    TOLERANCE_MODELS,
    CameraSpec,
    Lighting,
    Line2D,
    Line3D,
    MeshInstance,
    Point2D,
    Programmable,
    Scene,
    TextureSpec,
    Tolerance,
    Triangle2D,
    Triangle3D,
    Vec3,
)

LIBRARY = Path(__file__).resolve().parent
MAX_SIDE = 16384
# Pixel coordinates of 2D primitives: far outside any image is allowed (clipping), but not past what int32 holds.
MAX_COORDINATE = 2**31 - 1
# World coordinates of 3D primitives: finite, and small enough that squaring them stays finite in float32 on the GL
# side (float32 overflows near 3.4e38).
MAX_WORLD = 1e18
# The budget of one scene, so that a hostile file is refused with its key instead of exhausting memory: the image
# (a frame holds colour, depth and ids, 11 bytes a pixel, on each side), the triangles of procedural meshes (a
# sphere of [u, v] segments has 2u(v - 1), a torus 2uv: two spheres of 1024 x 1024 fit, eight do not) and the
# mesh instances (each a file or procedural mesh held in memory). Explicit primitives are bounded by the file.
MAX_PIXELS = 4096 * 4096
MAX_PROCEDURAL_TRIANGLES = 1 << 22
MAX_MESHES = 64
# Arrays and inline tables nested deeper than this are refused before tomllib recurses (no scene needs more than 3).
MAX_TOML_DEPTH = 32
MAX_SCENE_BYTES = 16 << 20  # a scene file (the library's largest is 3 kB)
MAX_MESH_BYTES = 1 << 30  # an OFF file (CGAL's largest is 11 MB; 64 M triangles' worth is about 2 GB)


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


def _shown(value: Any) -> str:
    """A value as an error message shows it: long integers by their digit count, anything else cut at 60."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _integer(fields: _Fields, key: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and not math.isfinite(value):
            fields.fail(key, f"expected an integer in {lo}..{hi}, got {value}")
        fields.fail(key, f"expected an integer in {lo}..{hi}, got {_kind(value)} {_shown(value)}")
    if not lo <= value <= hi:
        fields.fail(key, f"expected an integer in {lo}..{hi}, got {_shown(value)}")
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


def _real(fields: _Fields, key: str, value: Any, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fields.fail(key, f"expected a number in {lo:g}..{hi:g}, got {_kind(value)} {_shown(value)}")
    # An integer is compared exactly: float() of a 400-digit integer would overflow.
    if (isinstance(value, float) and not math.isfinite(value)) or not lo <= value <= hi:
        fields.fail(key, f"expected a finite number in {lo:g}..{hi:g}, got {_shown(value)}")
    return float(value)


def _vec3(fields: _Fields, key: str, value: Any, what: str = "a point [x, y, z]") -> Vec3:
    if not isinstance(value, list) or len(value) != 3:
        got = f"{len(value)} values" if isinstance(value, list) else _kind(value)
        fields.fail(key, f"expected {what}, got {got}")
    x, y, z = (_real(fields, f"{key}[{i}]", v, -MAX_WORLD, MAX_WORLD) for i, v in enumerate(value))
    return (x, y, z)


def _vec3_list(fields: _Fields, name: str, count: int, what: str) -> tuple[Vec3, ...]:
    value = fields.get(name, required=True)
    if not isinstance(value, list) or len(value) != count:
        got = f"{len(value)}" if isinstance(value, list) else _kind(value)
        fields.fail(fields.key(name), f"expected {count} {what}, got {got}")
    return tuple(_vec3(fields, f"{fields.key(name)}[{i}]", p) for i, p in enumerate(value))


def _number(fields: _Fields, name: str, default: float, lo: float, hi: float) -> float:
    return _real(fields, fields.key(name), fields.get(name, default), lo, hi)


def _boolean(fields: _Fields, name: str, default: bool) -> bool:
    value = fields.get(name, default)
    if not isinstance(value, bool):
        fields.fail(fields.key(name), f"expected true or false, got {_kind(value)} {value!r}")
    return bool(value)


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


def _segments(top: _Fields, point: Callable[[_Fields, str, Any], Any]) -> Iterator[tuple[Any, Any, tuple[RGB, RGB]]]:
    """Each [[lines]] table as (from, to, (colour at from, colour at to)), points read by `point`."""
    for f in _array_of_tables(top, "lines"):
        f.check_keys(("from", "to", "color", "colors"))
        start = point(f, f.key("from"), f.get("from", required=True))
        end = point(f, f.key("to"), f.get("to", required=True))
        colors, _ = _colors(f, 2)
        yield start, end, (colors[0], colors[1])


def _array_of_tables(fields: _Fields, name: str) -> Iterator[_Fields]:
    value = fields.get(name, [])
    if not isinstance(value, list):
        fields.fail(name, f"expected an array of tables ([[{name}]]), got {_kind(value)}")
    for i, table in enumerate(value):
        yield _Fields(fields.source, f"{name}[{i}]", table)


def parse_scene(data: dict[str, Any], source: str, path: Path | None = None) -> Scene:
    """Validate a parsed TOML document; `source` names it in errors."""
    top = _Fields(source, "", data)
    if "scene" not in data:
        top.fail("scene", "missing required table [scene]")
    head = _Fields(source, "scene", data["scene"])
    stage = head.string("stage", required=True, choices=STAGES)
    # A programmable scene whose primitives have pixel coordinates [x, y] draws the lab's 2D primitives, as the
    # lab's part 6 does; otherwise it is a 3D scene.
    two_d = stage == "programmable" and _pixel_primitives(data)
    is_3d = stage not in STAGES_2D and not two_d
    if is_3d:
        top.check_keys(
            (
                "scene",
                "camera",
                "light",
                "shading",
                "lines",
                "triangles",
                "meshes",
                "tolerance",
                "programmable",
                "texture",
            )
        )
        head.check_keys(("name", "stage", "description", "size", "background", "interpolation", "cull_back_faces"))
    else:
        top.check_keys(
            ("scene", "lines", "triangles", "tolerance", "programmable")
            if two_d
            else ("scene", "lines", "triangles", "tolerance")
        )
        head.check_keys(("name", "stage", "description", "size", "background", "interpolation"))
    name = head.string("name", required=True)
    width, height = _int_list(
        head,
        "scene.size",
        head.get("size", required=True),
        2,
        1,
        MAX_SIDE,
        f"[width, height] in 1..{MAX_SIDE}",
    )
    if width * height > MAX_PIXELS:
        head.fail("scene.size", f"{width}x{height} is {width * height} pixels, over the budget of {MAX_PIXELS} a scene")
    background = _color(head, "scene.background", head.get("background", [255, 255, 255]))
    interpolation = head.string("interpolation", "barycentric", choices=INTERPOLATIONS)
    tolerance = _tolerance(source, data)
    programmable = _programmable(source, data, interpolation, two_d)
    if is_3d:
        scene = _parse_3d(top, head, path, name, stage, (width, height), background, interpolation, tolerance)
        texture = _texture(source, data, path)
        if texture is not None and not any(t.uvs for t in scene.triangles_3d) and not any(m.uv for m in scene.meshes):
            top.fail("texture", "a texture needs texture coordinates: give triangles 'uvs' or meshes 'uv'")
        return dataclasses.replace(scene, programmable=programmable, texture=texture)
    if interpolation == "perspective":
        head.fail("scene.interpolation", "'perspective' needs a camera: a 2D scene has nothing to correct for")

    lines = [Line2D(*ends) for ends in _segments(top, _point)]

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
        programmable=programmable,
        two_d=two_d,
    )


def _pixel_primitives(data: dict[str, Any]) -> bool:
    for key, point in (("triangles", "vertices"), ("lines", "from")):
        entries = data.get(key)
        if isinstance(entries, list) and entries and isinstance(entries[0], dict):
            value = entries[0].get(point)
            first = value[0] if key == "triangles" and isinstance(value, list) and value else value
            return isinstance(first, list) and len(first) == 2
    return False


def _programmable(source: str, data: dict[str, Any], interpolation: str, two_d: bool) -> Programmable | None:
    if "programmable" not in data:
        return None
    f = _Fields(source, "programmable", data["programmable"])
    f.check_keys(("interpolator", "bands", "silhouette"))
    interpolator = f.string("interpolator", required=True, choices=INTERPOLATORS)
    if interpolator == "step" and interpolation != "incremental":
        f.fail(
            "programmable.interpolator",
            "'step' is defined by the lab's successive interpolations: set scene.interpolation = 'incremental'",
        )
    if two_d and interpolator in ("cartoon", "posterize"):
        f.fail(
            "programmable.interpolator",
            f"'{interpolator}' quantises a fragment's colour: give the scene a [camera] (GL draws it in 3D)",
        )
    return Programmable(
        interpolator=interpolator,
        bands=f.integer("bands", 4, 2, 256),
        silhouette=_number(f, "silhouette", 0.0, 0.0, 1.0),
    )


def _texture(source: str, data: dict[str, Any], scene_path: Path | None) -> TextureSpec | None:
    if "texture" not in data:
        return None
    f = _Fields(source, "texture", data["texture"])
    f.check_keys(("image", "filter", "wrap"))
    image = f.string("image", required=True)
    filter_ = f.string("filter", "nearest", choices=TEXTURE_FILTERS)
    wrap = f.string("wrap", "repeat", choices=TEXTURE_WRAPS)
    if image.startswith("skimage:"):
        name = image.removeprefix("skimage:")
        if name not in SKIMAGE_TEXTURES:
            f.fail(
                "texture.image", f"unknown scikit-image image {name!r}; expected one of {', '.join(SKIMAGE_TEXTURES)}"
            )
        return TextureSpec(source=image, skimage=name, filter=filter_, wrap=wrap)
    base = scene_path.parent if scene_path is not None else Path.cwd()
    path = _input_file(f, "texture.image", base, image, "texture", MAX_MESH_BYTES, " (or 'skimage:NAME')")
    if path.suffix.lower() not in (".png", ".ppm"):
        f.fail("texture.image", f"expected a PNG or PPM file, got {path.name}")
    spec = TextureSpec(source=f"file:{image}", path=path, filter=filter_, wrap=wrap)
    from scenes.textures import TextureError, texture_pixels

    try:
        texture_pixels(spec)
    except TextureError as error:
        f.fail("texture.image", str(error))
    return spec


def _tolerance(source: str, data: dict[str, Any]) -> Tolerance | None:
    if "tolerance" not in data:
        return None
    t = _Fields(source, "tolerance", data["tolerance"])
    t.check_keys(("model", "lsb", "depth", "reason"))
    model = t.string("model", required=True, choices=TOLERANCE_MODELS)
    lsb = t.integer("lsb", 0, 0, 255)
    depth = None if "depth" not in t.table else _real(t, "tolerance.depth", t.table["depth"], 0.0, 1.0)
    reason = t.string("reason", required=True)
    if not reason.strip():
        t.fail("tolerance.reason", "an overridden tolerance needs a reason")
    return Tolerance(model, lsb, reason, depth)


def _camera(top: _Fields) -> CameraSpec:
    if "camera" not in top.table:
        return CameraSpec()
    f = _Fields(top.source, "camera", top.table["camera"])
    kind = f.string("type", "lab", choices=CAMERA_TYPES)
    common = ("type", "projection", "fov_y", "height", "near", "far")
    f.check_keys(common + (("eye", "target", "up") if kind == "look_at" else ()))
    near = _number(f, "near", 0.1, 1e-9, 1e12)
    far = _number(f, "far", 100.0, 1e-9, 1e15)
    if far <= near:
        f.fail("camera.far", f"expected far > near ({near:g}), got {far:g}")
    spec = CameraSpec(
        type=kind,
        projection=f.string("projection", "perspective", choices=PROJECTIONS),
        fov_y=_number(f, "fov_y", 60.0, 1e-3, 179.0),
        height=_number(f, "height", 2.0, 1e-9, 1e12),
        near=near,
        far=far,
    )
    if kind == "look_at":
        eye = _vec3(f, "camera.eye", f.get("eye", required=True))
        target = _vec3(f, "camera.target", f.get("target", required=True))
        up = _vec3(f, "camera.up", f.get("up", [0.0, 1.0, 0.0]), "a direction [x, y, z]")
        forward = [t - e for t, e in zip(target, eye, strict=True)]
        if not any(forward):
            f.fail("camera.target", "the target is the eye: the camera looks nowhere")
        cross = (
            forward[1] * up[2] - forward[2] * up[1],
            forward[2] * up[0] - forward[0] * up[2],
            forward[0] * up[1] - forward[1] * up[0],
        )
        if math.hypot(*cross) <= 1e-12 * math.hypot(*forward) * max(math.hypot(*up), 1e-300):
            f.fail("camera.up", "up is parallel to the view direction (or zero)")
        spec = dataclasses.replace(spec, eye=eye, target=target, up=up)
    return spec


def _lighting(top: _Fields) -> Lighting | None:
    has_shading, has_light = "shading" in top.table, "light" in top.table
    if not has_shading and not has_light:
        return None
    if has_shading != has_light:
        top.fail("shading" if has_light else "light", "[shading] and [light] go together: give both or neither")
    sha = _Fields(top.source, "shading", top.table["shading"])
    sha.check_keys(("ambient", "diffuse", "specular", "exponent"))
    light = _Fields(top.source, "light", top.table["light"])
    light.check_keys(("position", "color"))
    return Lighting(
        ambient=_number(sha, "ambient", 0.2, 0.0, 1e6),
        diffuse=_number(sha, "diffuse", 0.8, 0.0, 1e6),
        specular=_number(sha, "specular", 0.0, 0.0, 1e6),
        exponent=_number(sha, "exponent", 1.0, 0.0, 1e7),
        light_position=_vec3(light, "light.position", light.get("position", required=True)),
        light_color=_color(light, "light.color", light.get("color", [255, 255, 255])),
    )


def _mesh(f: _Fields, scene_path: Path | None) -> MeshInstance:
    f.check_keys(
        (
            "file",
            "cgal",
            "procedural",
            "segments",
            "radii",
            "color",
            "patches",
            "auto_scale",
            "rotate",
            "translate",
            "uv",
        )
    )
    sources = [k for k in ("file", "cgal", "procedural") if k in f.table]
    if len(sources) != 1:
        f.fail(f.where, "expected exactly one of 'file' (an OFF path), 'cgal' (a CGAL mesh name) or 'procedural'")
    path: Path | None = None
    procedural: str | None = None
    if sources[0] == "file":
        given = f.string("file")
        base = scene_path.parent if scene_path is not None else Path.cwd()
        path = _input_file(f, f.key("file"), base, given, "mesh", MAX_MESH_BYTES)
        source = f"file:{given}"
    elif sources[0] == "cgal":
        from scenes.meshes import cgal_mesh_path

        name = f.string("cgal")
        try:
            path = cgal_mesh_path(name)
        except (LookupError, OSError) as error:
            f.fail(f.key("cgal"), str(error))
        source = f"cgal:{name}"
    else:
        procedural = f.string("procedural", choices=PROCEDURAL_MESHES)
        source = f"procedural:{procedural}"
    seg = _int_list(f, f.key("segments"), f.get("segments", [16, 12]), 2, 3, 1024, "[u, v] segment counts in 3..1024")
    radii = f.get("radii", [1.0, 0.35])
    if not isinstance(radii, list) or len(radii) != 2:
        f.fail(f.key("radii"), "expected [major, minor] torus radii")
    major, minor = (_real(f, f"{f.key('radii')}[{i}]", r, 1e-9, 1e9) for i, r in enumerate(radii))
    scale = f.get("auto_scale")
    return MeshInstance(
        source=source,
        path=path,
        procedural=procedural,
        segments=(seg[0], seg[1]),
        radii=(major, minor),
        color=_color(f, f.key("color"), f.get("color", [255, 0, 0])),
        patches=_boolean(f, "patches", False),
        uv=f.string("uv", choices=MESH_UV_MAPPINGS) if "uv" in f.table else None,
        auto_scale=None if scale is None else _real(f, f.key("auto_scale"), scale, 1e-9, 1e9),
        rotate=_vec3(f, f.key("rotate"), f.get("rotate", [0, 0, 0]), "angles [x, y, z] in degrees"),
        translate=_vec3(f, f.key("translate"), f.get("translate", [0, 0, 0]), "an offset [x, y, z]"),
    )


def _procedural_triangles(instance: MeshInstance) -> int:
    u, v = instance.segments
    return {"sphere": 2 * u * (v - 1), "torus": 2 * u * v}.get(instance.procedural or "", 12)


def _check_mesh_budget(top: _Fields, meshes: list[MeshInstance]) -> None:
    if len(meshes) > MAX_MESHES:
        top.fail("meshes", f"{len(meshes)} mesh instances, over the budget of {MAX_MESHES} a scene")
    total = 0
    for i, instance in enumerate(meshes):
        if instance.procedural is None:
            continue
        total += _procedural_triangles(instance)
        if total > MAX_PROCEDURAL_TRIANGLES:
            top.fail(
                f"meshes[{i}].segments",
                f"the procedural meshes reach {total} triangles here, over the budget of {MAX_PROCEDURAL_TRIANGLES} a"
                " scene (a sphere of [u, v] segments has 2u(v - 1) triangles, a torus 2uv)",
            )


def _uv_list(f: _Fields) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    value = f.get("uvs")
    key = f.key("uvs")
    if not isinstance(value, list) or len(value) != 3:
        f.fail(
            key, f"expected 3 texture coordinates [u, v], got {len(value) if isinstance(value, list) else _kind(value)}"
        )
    out = []
    for i, uv in enumerate(value):
        if not isinstance(uv, list) or len(uv) != 2:
            f.fail(f"{key}[{i}]", f"expected [u, v], got {_kind(uv)}")
        out.append(tuple(_real(f, f"{key}[{i}][{j}]", c, -1e6, 1e6) for j, c in enumerate(uv)))
    return ((out[0][0], out[0][1]), (out[1][0], out[1][1]), (out[2][0], out[2][1]))


def _parse_3d(
    top: _Fields,
    head: _Fields,
    path: Path | None,
    name: str,
    stage: str,
    size: tuple[int, int],
    background: RGB,
    interpolation: str,
    tolerance: Tolerance | None,
) -> Scene:
    lines = [Line3D(*ends) for ends in _segments(top, _vec3)]
    triangles = []
    for f in _array_of_tables(top, "triangles"):
        f.check_keys(("vertices", "color", "colors", "normals", "uvs"))
        v = _vec3_list(f, "vertices", 3, "vertices [x, y, z]")
        normals = _vec3_list(f, "normals", 3, "normals [x, y, z]") if "normals" in f.table else None
        uvs = _uv_list(f) if "uvs" in f.table else None
        colors, flat = _colors(f, 3)
        triangles.append(
            Triangle3D(
                (v[0], v[1], v[2]),
                (colors[0], colors[1], colors[2]),
                flat,
                None if normals is None else (normals[0], normals[1], normals[2]),
                uvs,
            )
        )
    meshes = [_mesh(f, path) for f in _array_of_tables(top, "meshes")]
    _check_mesh_budget(top, meshes)
    if not lines and not triangles and not meshes:
        top.fail("scene", "the scene draws nothing: add [[triangles]], [[meshes]] or [[lines]]")
    return Scene(
        name=name,
        stage=stage,
        size=size,
        background=background,
        description=head.string("description"),
        interpolation=interpolation,
        lines_3d=tuple(lines),
        triangles_3d=tuple(triangles),
        meshes=tuple(meshes),
        camera=_camera(top),
        lighting=_lighting(top),
        cull_back_faces=_boolean(head, "cull_back_faces", False),
        tolerance=tolerance,
        path=path,
    )


def _input_file(f: Any, key: str, base: Path, given: str, what: str, limit: int, hint: str = "") -> Path:
    """The regular file a scene names, resolved against the scene's folder, within `limit` bytes."""
    try:
        path = (base / given).resolve()
        status = path.stat()
    except FileNotFoundError:
        f.fail(key, f"no such {what} file: {base / given}{hint}")
    except (OSError, ValueError) as error:  # a NUL byte, a name too long, a loop of links
        f.fail(key, f"cannot open the {what} file {given[:200]!r}: {getattr(error, 'strerror', None) or error}")
    if not stat.S_ISREG(status.st_mode):
        f.fail(key, f"the {what} file {path} is not a regular file (a folder, a device or a pipe)")
    if status.st_size > limit:
        f.fail(key, f"the {what} file {path} has {status.st_size} bytes, more than the {limit}-byte budget")
    return path


def load_scene(path: str | Path) -> Scene:
    """Load and validate one scene file: a regular file of at most MAX_SCENE_BYTES."""
    path = Path(path)
    source = _display(path)
    try:
        status = path.stat()
        regular = stat.S_ISREG(status.st_mode)
        text = path.read_text(encoding="utf-8") if regular and status.st_size <= MAX_SCENE_BYTES else ""
    except FileNotFoundError:
        raise SceneError(f"{source}: no such scene file") from None
    except UnicodeDecodeError as error:
        raise SceneError(f"{source}: not UTF-8 text ({error.reason} at byte {error.start})") from None
    except OSError as error:
        raise SceneError(f"{source}: cannot read ({error.strerror})") from None
    except ValueError as error:  # a NUL byte in the path
        raise SceneError(f"{source}: cannot read ({error})") from None
    if not regular:
        raise SceneError(f"{source}: not a regular file (a folder, a device or a pipe)")
    if status.st_size > MAX_SCENE_BYTES:
        raise SceneError(f"{source}: {status.st_size} bytes, more than a scene's {MAX_SCENE_BYTES}-byte budget")
    return parse_scene_text(text, source, path)


def parse_scene_text(text: str, source: str, path: Path | None = None) -> Scene:
    """Parse and validate a scene's TOML text; every refusal is a SceneError naming `source` (and the key or line).

    A UTF-8 byte order mark at the start is skipped (editors on Windows write one). Arrays and inline tables
    nested deeper than MAX_TOML_DEPTH and integers longer than Python converts (4300 digits) are refused with
    their line before tomllib sees them.
    """
    text = text.removeprefix("\ufeff")
    _check_toml_shape(text, source)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise SceneError(f"{source}: invalid TOML: {error}") from None
    except (ValueError, RecursionError) as error:  # what the checks above did not foresee
        raise SceneError(f"{source}: invalid TOML: {type(error).__name__}: {str(error)[:200]}") from None
    return parse_scene(data, source, path)


# Decimal integers past Python's 4300-digit conversion limit, and hex/octal/binary ones of thousands of digits
# (converted without limit, but then too long to show in a message).
_TOML_LONG_INTEGER = re.compile(r"[0-9_]{4000,}|0[xob][0-9A-Fa-f_]{1000,}")
_TOML_KEY = re.compile(r"\s*([A-Za-z0-9_.\"' -]+?)\s*=")


def _check_toml_shape(text: str, source: str) -> None:
    """Refuses nesting past MAX_TOML_DEPTH and integers of thousands of digits, naming the line and its key.

    The scan counts brackets and braces outside strings and comments, as TOML nests them; it is only a guard, so
    it may count a bracket in an odd multi-line string: tomllib still decides what is valid.
    """
    long_number = _TOML_LONG_INTEGER.search(text)
    if long_number is not None:
        _fail_at(text, source, long_number.start(), "a number of thousands of digits")
    depth = 0
    quote = ""
    i = 0
    while i < len(text):
        c = text[i]
        if quote:
            if c == "\\" and quote == '"':
                i += 1
            elif c == quote:
                quote = ""
        elif c in "\"'":
            quote = c
        elif c == "#":
            end = text.find("\n", i)
            i = len(text) if end < 0 else end
            continue
        elif c in "[{":
            depth += 1
            if depth > MAX_TOML_DEPTH:
                _fail_at(text, source, i, f"arrays or inline tables nested deeper than {MAX_TOML_DEPTH}")
        elif c in "]}":
            depth = max(depth - 1, 0)
        i += 1


def _fail_at(text: str, source: str, offset: int, what: str) -> None:
    line = text.count("\n", 0, offset) + 1
    start = text.rfind("\n", 0, offset) + 1
    key = _TOML_KEY.match(text, start)
    where = f" (key {key.group(1).strip()!r})" if key else ""
    raise SceneError(f"{source}:{line}: {what}{where}")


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


def scene_ids(paths: Sequence[Path], stages: Sequence[str]) -> list[str]:
    """Identifiers unique by path, for images, HTML ids and JUnit names: `stage/stem` for a library scene (its path
    relative to the library), and for another file `stage/` + its path relative to the deepest folder holding all
    the other files given (so `a/x.toml` and `b/x.toml` are `triangles/a/x` and `triangles/b/x`, one file alone
    `triangles/x`). A name still taken (the library's and another file's) gets `~2`, `~3`, ...
    """
    resolved = [p.resolve() for p in paths]
    outside = [p for p in resolved if not p.is_relative_to(LIBRARY)]
    base = Path(os.path.commonpath([p.parent for p in outside])) if outside else None
    taken: set[str] = set()
    ids = []
    for path, stage in zip(resolved, stages, strict=True):
        if path.is_relative_to(LIBRARY):
            relative = path.relative_to(LIBRARY)
            name = relative.with_suffix("").as_posix() if relative.parts[0] == stage else f"{stage}/{path.stem}"
        else:
            assert base is not None
            name = f"{stage}/{path.relative_to(base).with_suffix('').as_posix()}"
        unique, n = name, 1
        while unique in taken:
            n += 1
            unique = f"{name}~{n}"
        taken.add(unique)
        ids.append(unique)
    return ids


def load_library(stages: tuple[str, ...] | list[str] = ()) -> list[Scene]:
    return [load_scene(p) for p in library_paths(stages)]
