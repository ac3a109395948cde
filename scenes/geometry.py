"""A 3D scene resolved into the arrays both renderers draw: the same world-space vertices on every side.

The harness resolves it alone (trimesh or its own OFF parser, its own normals and auto-scale, all in float64),
never through the renderer under test: the GL references and the judge draw on it, so it must not lean on the
code it judges. The lab's definitions (cpu_renderer/core/mesh.cpp) are re-implemented here, not called.
"""

from __future__ import annotations

import functools
import io
import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from scenes import meshes
from scenes.loader import MAX_WORLD  # the limit on scene coordinates, also the limit on a mesh file's
from scenes.model import MeshInstance, Scene, Vec3


@dataclass(frozen=True)
class SceneGeometry:
    """Indexed triangles (scene triangles first, then each mesh's faces) and segments, in world coordinates."""

    positions: npt.NDArray[np.float64]  # [V, 3]
    normals: npt.NDArray[np.float64]  # [V, 3], unit (zero where undefined)
    colors: npt.NDArray[np.uint8]  # [V, 3]
    faces: npt.NDArray[np.int32]  # [F, 3]
    line_positions: npt.NDArray[np.float64]  # [L, 2, 3]
    line_colors: npt.NDArray[np.uint8]  # [L, 2, 3]
    uvs: npt.NDArray[np.float64] | None = None  # [V, 2] texture coordinates, when the scene has any

    @property
    def triangle_count(self) -> int:
        return len(self.faces)

    @property
    def primitive_count(self) -> int:
        return len(self.faces) + len(self.line_positions)


def rotation(degrees: Vec3) -> npt.NDArray[np.float64]:
    """Rotation about x, then y, then z (angles in degrees)."""
    ax, ay, az = (math.radians(d) for d in degrees)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return np.asarray(rz @ ry @ rx, dtype=np.float64)


def _unit(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.asarray(np.where(n > 0, v / np.where(n > 0, n, 1), 0.0), dtype=np.float64)


def mesh_uvs(vertices: npt.NDArray[np.float64], mapping: str) -> npt.NDArray[np.float64]:
    """Texture coordinates of a mesh's (untransformed) vertices. spherical: longitude and latitude about the
    bounding box's centre, u = 1/2 facing the lab's camera (-z) and the seam behind; planar: x and y across the
    bounding box, v = 1 at the top (the lab's y points down)."""
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    if mapping == "planar":
        span = np.where(high - low > 0, high - low, 1.0)
        u = (vertices[:, 0] - low[0]) / span[0]
        v = 1.0 - (vertices[:, 1] - low[1]) / span[1]
    else:
        d = vertices - (low + high) / 2
        r = np.linalg.norm(d, axis=1)
        u = 0.5 + np.arctan2(d[:, 0], -d[:, 2]) / (2 * math.pi)
        v = 0.5 - np.arcsin(np.clip(-d[:, 1] / np.where(r > 0, r, 1.0), -1.0, 1.0)) / math.pi
        v = 1.0 - v
    return np.ascontiguousarray(np.stack([u, v], axis=1), np.float64)


class OffError(ValueError):
    """An OFF file the lab's parser rejects: the message names the file and line, as the C++ parser does."""


# The header keywords of the lab's OFF dialect: (a colour after each vertex, a normal after each vertex).
_OFF_KEYWORDS = {"OFF": (False, False), "COFF": (True, False), "NOFF": (False, True), "CNOFF": (True, True)}
# The C++ parser's token separators (str.split would also split on \x1c-\x1f, \x85 and \xa0), its integers and its
# decimal numbers (float() would also take '1_0' and ' 1'; strtod hex and 'nan(...)'): the same grammar on both sides.
_OFF_SPACE = re.compile(r"[ \t\r\f\v]+")
_OFF_INTEGER = re.compile(r"[+-]?[0-9]+")
_OFF_DECIMAL = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_OFF_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)
_UTF8_BOM = "\xef\xbb\xbf"  # as Latin-1 text; Geomview's readers accept it, so both parsers skip it
# Geomview's colour of an uncoloured face in a file where other faces have one (R = G = B = 0.666).
OFF_DEFAULT_FACE_COLOR = (170, 170, 170)


def _off_lines(text: str) -> Iterator[tuple[int, list[str]]]:
    """The numbered (from 1) lines of an OFF text that hold a token, '#' comments removed."""
    text = text.removeprefix(_UTF8_BOM)
    for number, line in enumerate(text.split("\n"), start=1):
        tokens = [t for t in _OFF_SPACE.split(line.split("#", 1)[0]) if t]
        if tokens:
            yield number, tokens


def _off_header(text: str, name: str) -> tuple[str, int, int, int]:
    """The keyword, vertex count, face count and the number of lines the header takes (one or two)."""
    lines = _off_lines(text)
    first = next(lines, None)
    if first is None:
        raise OffError(f"{name}: empty file, expected an OFF header")
    number, tokens = first
    keyword = tokens[0]
    if keyword not in _OFF_KEYWORDS:
        raise OffError(f"{name}:{number}: bad header: expected 'OFF' (or COFF, NOFF, CNOFF), got {keyword[:16]!r}")
    counts, header_lines = tokens[1:], 1
    if not counts:  # the counts follow on the header line or on the next line
        second = next(lines, None)
        if second is None:
            raise OffError(f"{name}:{number}: file ends after the header: expected the vertex, face and edge counts")
        number, counts = second
        header_lines = 2
    if not 2 <= len(counts) <= 3:
        raise OffError(f"{name}:{number}: expected 'vertices faces [edges]' counts, got {len(counts)} values")
    values = []
    for what, token in zip(("vertex", "face"), counts, strict=False):
        value = _off_int_value(token)
        value = -1 if value is None else value
        if not 0 <= value <= np.iinfo(np.int32).max:
            raise OffError(f"{name}:{number}: {what} count: expected an integer in 0..2147483647, got {token!r}")
        values.append(value)
    return keyword, values[0], values[1], header_lines


def _parse_off(text: str, name: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """The lab's own reading of an OFF text (cpu_renderer/core/mesh.cpp, re-implemented here): every face a fan
    from its first corner, (0, 1, 2), (0, 2, 3), ..., in file order; colours and normals checked as the lab checks
    them (coordinates and normals finite and within the scene loader's MAX_WORLD, colours 0..255 or 0..1), then
    left out of the arrays."""
    keyword, vertex_count, face_count, header_lines = _off_header(text, name)
    has_color, has_normal = _OFF_KEYWORDS[keyword]
    expected = 3 + (3 if has_normal else 0)
    limit = MAX_WORLD
    lines = _off_lines(text)
    number = 0
    for _ in range(header_lines):
        number = next(lines)[0]
    # Grown line by line: a count of 2**31 in a short file must not allocate before the file ends.
    vertices: list[tuple[float, float, float]] = []
    for v in range(vertex_count):
        row = next(lines, None)
        if row is None:
            raise OffError(f"{name}:{number}: file ends after {v} of {vertex_count} vertices")
        number, tokens = row
        if len(tokens) < expected or (not has_color and len(tokens) != expected):
            what = " coordinates and a colour" if has_color else " coordinates"
            raise OffError(f"{name}:{number}: vertex {v}: expected {expected}{what}, got {len(tokens)} values")
        x, y, z = (_off_coordinate(tokens[k], axis, name, number, limit) for k, axis in enumerate("xyz"))
        vertices.append((x, y, z))
        if has_normal:
            for k, axis in enumerate(("nx", "ny", "nz")):
                _off_coordinate(tokens[3 + k], axis, name, number, limit)
        if has_color:
            _off_color(tokens[expected:], name, number)
    faces: list[tuple[int, int, int]] = []
    for f in range(face_count):
        row = next(lines, None)
        if row is None:
            raise OffError(f"{name}:{number}: file ends after {f} of {face_count} faces")
        number, tokens = row
        corners = _off_integer(tokens[0], "face vertex count", name, number)
        if corners < 3:
            raise OffError(f"{name}:{number}: face {f}: a face needs at least 3 vertices, got {corners}")
        if len(tokens) - 1 < corners:
            raise OffError(f"{name}:{number}: face {f}: expected {corners} vertex indices, got {len(tokens) - 1}")
        index = [_off_integer(t, "vertex index", name, number) for t in tokens[1 : corners + 1]]
        for i in index:
            if not 0 <= i < vertex_count:
                raise OffError(f"{name}:{number}: face {f}: vertex index {i} out of range 0..{vertex_count - 1}")
        if len(tokens) > corners + 1:  # a face colour; faces without one get OFF_DEFAULT_FACE_COLOR
            _off_color(tokens[corners + 1 :], name, number)
        faces += [(index[0], index[k], index[k + 1]) for k in range(1, corners - 1)]
    extra = next(lines, None)
    if extra is not None:
        raise OffError(
            f"{name}:{extra[0]}: unexpected data after the last of {face_count} faces (are the header's counts right?)"
        )
    return np.array(vertices, np.float64).reshape(-1, 3), np.array(faces, np.int32).reshape(-1, 3)


def _off_real(token: str, what: str, name: str, number: int) -> float:
    if not _OFF_DECIMAL.fullmatch(token):
        if _OFF_NON_FINITE.fullmatch(token):
            raise OffError(f"{name}:{number}: {what} is not finite: {token!r}")
        raise OffError(f"{name}:{number}: {what}: expected a number, got {token!r}")
    value = float(token)
    if not math.isfinite(value):
        raise OffError(f"{name}:{number}: {what} is not finite: {token!r}")
    return value


def _off_coordinate(token: str, what: str, name: str, number: int, limit: float) -> float:
    value = _off_real(token, what, name, number)
    if abs(value) > limit:
        raise OffError(
            f"{name}:{number}: {what} {token!r} is out of range: coordinates must be within +-1e18"
            " (as scene coordinates)"
        )
    return value


def _off_color(tokens: list[str], name: str, number: int) -> None:
    """The lab's check of a colour: 3 or 4 numbers (alpha read, then ignored), integers 0..255 or reals 0..1."""
    if len(tokens) not in (3, 4):
        raise OffError(f"{name}:{number}: expected a colour of 3 or 4 values, got {len(tokens)}")
    channels = [_off_real(t, "colour channel", name, number) for t in tokens[:3]]
    if len(tokens) == 4:
        _off_real(tokens[3], "colour alpha", name, number)
    scale = 1.0 if not any(c in t for t in tokens[:3] for c in ".eE") else 255.0
    if any(not 0.0 <= c * scale <= 255.0 for c in channels):
        raise OffError(f"{name}:{number}: colour channel outside 0..255 (or 0..1)")


def _off_int_value(token: str) -> int | None:
    """A decimal integer token's value (leading zeros allowed), 2**100 for one of more than 30 digits (never int()
    of thousands of digits); None for any other token."""
    if not _OFF_INTEGER.fullmatch(token):
        return None
    if len(token.lstrip("+-").lstrip("0")) > 30:
        return -(2**100) if token.startswith("-") else 2**100
    return int(token)


def _off_integer(token: str, what: str, name: str, number: int) -> int:
    value = _off_int_value(token)
    if value is None or not -(2**63) <= value < 2**63:  # as strtoll: a decimal integer within int64
        raise OffError(f"{name}:{number}: {what}: expected an integer, got {token!r}")
    return value


# The body's lines, for one regular expression over the whole body: the lab's separators but those ruled out
# before (\f, \v, a bare \r); _OFF_DECIMAL's numbers written so that a string matches one way only, and every
# line an atomic group, so that a body that does not match fails in linear time (no backtracking into a line).
_S = r"[ \t\r]"
_D = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_BLANK = rf"(?>{_S}*+\n)*+"
_VERTEX_LINE = rf"(?>{_BLANK}{_S}*+{_D}{_S}++{_D}{_S}++{_D}{_S}*+\n)"
_TRIANGLE_LINE = rf"(?>{_BLANK}{_S}*+3{_S}++{_D}{_S}++{_D}{_S}++{_D}{_S}*+\n)"


@functools.lru_cache(maxsize=16)
def _off_body(vertex_count: int, face_count: int) -> re.Pattern[str]:
    return re.compile(rf"{_VERTEX_LINE}{{{vertex_count}}}{_TRIANGLE_LINE}{{{face_count}}}{_BLANK}{_S}*+")


def _after_lines(text: str, count: int) -> int:
    """The offset just past the first `count` lines of `text` that hold a token."""
    position = 0
    while count > 0 and position <= len(text):
        end = text.find("\n", position)
        end = len(text) if end < 0 else end
        if text[position:end].strip(" \t\r\f\v"):
            count -= 1
        position = end + 1
    return min(position, len(text))


def _trimesh_off(text: str, name: str) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]] | None:
    """trimesh's reading of an OFF text, or None where it would not be the lab's.

    trimesh (5.2) reads the lab's dialect but for a few things, so it is asked only when none applies:
    - a '#' comment after the first line: its comment stripping repeats the text before the first comment, and
      the vertices come out shifted without an error;
    - a face of more than three corners: it splits a quad as (0, 1, 2), (2, 3, 0) where the lab fans from the
      first corner, and in a file of mixed polygons it moves the triangles first;
    - colours (COFF, CNOFF, a face's colour) or normals (NOFF): it does not check them as the lab does;
    - a byte order mark, a token outside the lab's number grammar, a separator other than the lab's;
    - anything malformed (bad counts, indices, trailing data, non-finite or out-of-range coordinates): it raises
      its own messages, or keeps what the lab rejects, where the lab's parser names the file and line.
    """
    if "#" in text or text.startswith(_UTF8_BOM):
        return None
    keyword, vertex_count, face_count, header_lines = _off_header(text, name)
    if keyword != "OFF":
        return None
    if "\f" in text or "\v" in text or "\r" in text.replace("\r\n", ""):
        return None  # trimesh's splitlines() ends a line there, the lab's parser only at '\n'
    # Exactly vertex_count lines of three numbers, then face_count triangles "3 i j k", blank lines anywhere: one
    # regular expression over the body (a line too many or too few, a polygon, a colour, a token outside the lab's
    # grammar: the lab's parser reads it and says where).
    body = text[_after_lines(text, header_lines) :]
    if not body.endswith("\n"):
        body += "\n"
    if not _off_body(vertex_count, face_count).fullmatch(body):
        return None
    try:
        import trimesh.exchange.off  # here: importing trimesh costs a second, and few scenes read OFF files

        loaded = trimesh.exchange.off.load_off(io.StringIO(text))
    except (ValueError, IndexError, TypeError, OverflowError):  # an index past int64, for one
        return None
    vertices = np.asarray(loaded["vertices"], np.float64).reshape(-1, 3)
    faces = np.asarray(loaded["faces"], np.int64).reshape(-1, 3)
    if len(vertices) != vertex_count or len(faces) != face_count:
        return None
    if not np.isfinite(vertices).all() or np.abs(vertices).max(initial=0.0) > MAX_WORLD:
        return None  # the lab rejects these coordinates with their line; trimesh keeps them
    return np.ascontiguousarray(vertices), faces.astype(np.int32)


def read_off(path: Path) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """Vertices float64 [V, 3] and triangles int32 [F, 3] of an ASCII OFF file, as the lab's load_off reads it.

    trimesh reads it where its reading is the lab's (see _trimesh_off); the harness's own parser otherwise, and
    for every error, so that a bad file is reported with its line as the C++ parser reports it.
    """
    # Latin-1 maps every byte to one character: a stray byte is reported as a bad token, never a decode error.
    text = path.read_bytes().decode("latin-1")
    name = str(path)
    return _trimesh_off(text, name) or _parse_off(text, name)


def vertex_normal_sums(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int32]) -> npt.NDArray[np.float64]:
    """Per vertex, the sum of the (unnormalised, so area-weighted) cross products (v1 - v0) x (v2 - v0) of its
    faces: the lab's compute_normal before it normalises."""
    corners = vertices[faces]  # [F, 3, 3]
    face_normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    sums = np.zeros_like(vertices)
    # Face by face, corner by corner: the C++ loop's order of addition, so the sums round as its sums do.
    np.add.at(sums, faces.reshape(-1), np.repeat(face_normal, 3, axis=0))
    return sums


def vertex_normals(vertices: npt.NDArray[np.float64], faces: npt.NDArray[np.int32]) -> npt.NDArray[np.float64]:
    """The lab's compute_normal: per vertex, the sum of the (unnormalised, so area-weighted) cross products
    (v1 - v0) x (v2 - v0) of its faces, normalised; zero where that sum is zero."""
    sums = vertex_normal_sums(vertices, faces)
    length = np.sqrt(sums[:, 0] * sums[:, 0] + sums[:, 1] * sums[:, 1] + sums[:, 2] * sums[:, 2])
    safe = np.where(length > 0, length, 1.0)
    return np.asarray(np.where((length > 0)[:, None], sums / safe[:, None], 0.0), np.float64)


def auto_scale(vertices: npt.NDArray[np.float64], size: float) -> npt.NDArray[np.float64]:
    """The lab's auto_scale: centred on its bounding box's centre, its largest side scaled to `size` (a single
    point is only centred)."""
    if not (size > 0 and math.isfinite(size)):
        raise ValueError(f"auto_scale: size must be a positive finite number, got {size}")
    if len(vertices) == 0:
        return vertices
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    centre = (low + high) * 0.5
    extent = float((high - low).max())
    scale = size / extent if extent > 0 else 1.0
    return np.asarray((vertices - centre) * scale, np.float64)


# How a mesh instance becomes vertices (auto-scaled when the instance asks), faces and vertex normals, before the
# scene's placement: the lab's load_off, auto_scale and compute_normal. The harness's own (`harness_mesh`) feeds
# the references and the oracle; the CPU renderer's adapter passes the renderer's own `Mesh`, so that a bug in
# the renderer's mesh stage shows as a difference instead of being shared by both sides.
MeshResolver = Callable[[MeshInstance], tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]]


def procedural_mesh(instance: MeshInstance) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """The vertices and faces of a procedural mesh instance (sphere, torus or cube), unscaled."""
    if instance.procedural == "sphere":
        vertices, faces, _ = meshes.sphere(instance.segments)
    elif instance.procedural == "torus":
        vertices, faces, _ = meshes.torus(instance.segments, instance.radii)
    else:
        vertices, faces, _ = meshes.cube()
    return np.asarray(vertices, np.float64), np.asarray(faces, np.int32)


def harness_mesh(
    instance: MeshInstance,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    """The harness's own reading of a mesh instance: read_off (or the procedural mesh), auto_scale, normals."""
    if instance.path is not None:
        vertices, faces = read_off(instance.path)
    else:
        vertices, faces = procedural_mesh(instance)
    if instance.auto_scale is not None:
        vertices = auto_scale(vertices, instance.auto_scale)
    return vertices, faces, vertex_normals(vertices, faces)


def _patches(instance: MeshInstance, face_count: int) -> npt.NDArray[np.int32]:
    """The patch of each face: a file's faces are each their own; a procedural mesh says."""
    if instance.path is not None:
        return np.arange(face_count, dtype=np.int32)
    if instance.procedural == "sphere":
        return np.asarray(meshes.sphere(instance.segments)[2], np.int32)
    if instance.procedural == "torus":
        return np.asarray(meshes.torus(instance.segments, instance.radii)[2], np.int32)
    return np.asarray(meshes.cube()[2], np.int32)


def _mesh_arrays(
    instance: MeshInstance, resolve: MeshResolver
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.uint8],
    npt.NDArray[np.int32],
    npt.NDArray[np.float64] | None,
]:
    """Vertices, normals, colours and faces of one placed mesh (the lab's load_off, compute_normal,
    fill_color and auto_scale, then the scene's rotation and translation)."""
    vertices, faces, normals = resolve(instance)
    uvs = None if instance.uv is None else mesh_uvs(vertices, instance.uv)
    r = rotation(instance.rotate)
    positions: npt.NDArray[np.float64] = np.asarray(vertices @ r.T + np.array(instance.translate), np.float64)
    normals = np.asarray(normals @ r.T, np.float64)
    colors: npt.NDArray[np.uint8] = np.tile(np.array(instance.color, np.uint8), (len(positions), 1))
    if instance.patches:
        # One colour per patch: every face gets its own three vertices (normals kept from the shared ones).
        patches = _patches(instance, len(faces))
        corners = faces.reshape(-1)
        positions, normals = positions[corners], normals[corners]
        uvs = None if uvs is None else uvs[corners]
        colors = np.repeat(meshes.patch_colors(patches[: len(faces)]), 3, axis=0)
        faces = np.arange(len(corners), dtype=np.int32).reshape(-1, 3)
    return positions, normals, colors, faces, uvs


@functools.lru_cache(maxsize=8)
def scene_geometry(scene: Scene, resolve_mesh: MeshResolver = harness_mesh) -> SceneGeometry:
    """Resolve a 3D scene once per process and resolver (the references and the oracle share the harness's;
    the CPU renderer's adapter passes its own, see MeshResolver)."""
    positions: list[npt.NDArray[np.float64]] = []
    normals: list[npt.NDArray[np.float64]] = []
    colors: list[npt.NDArray[np.uint8]] = []
    faces: list[npt.NDArray[np.int32]] = []
    uvs: list[npt.NDArray[np.float64]] = []
    count = 0
    if scene.triangles_3d:
        v = np.array([t.vertices for t in scene.triangles_3d], np.float64)  # [T, 3, 3]
        face_normal = _unit(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]))
        n = np.array(
            [t.normals if t.normals is not None else (face_normal[i],) * 3 for i, t in enumerate(scene.triangles_3d)],
            np.float64,
        )
        positions.append(v.reshape(-1, 3))
        normals.append(_unit(n.reshape(-1, 3)))
        colors.append(np.array([t.colors for t in scene.triangles_3d], np.uint8).reshape(-1, 3))
        faces.append(np.arange(3 * len(v), dtype=np.int32).reshape(-1, 3))
        uvs.append(
            np.array(
                [t.uvs if t.uvs is not None else ((0.0, 0.0),) * 3 for t in scene.triangles_3d], np.float64
            ).reshape(-1, 2)
        )
        count = 3 * len(v)
    for instance in scene.meshes:
        p, n, c, f, uv = _mesh_arrays(instance, resolve_mesh)
        uvs.append(uv if uv is not None else np.zeros((len(p), 2)))
        positions.append(p)
        normals.append(n)
        colors.append(c)
        faces.append(f + count)
        count += len(p)
    lines = scene.lines_3d
    return SceneGeometry(
        positions=np.ascontiguousarray(np.concatenate(positions) if positions else np.zeros((0, 3)), np.float64),
        normals=np.ascontiguousarray(np.concatenate(normals) if normals else np.zeros((0, 3)), np.float64),
        colors=np.ascontiguousarray(np.concatenate(colors) if colors else np.zeros((0, 3)), np.uint8),
        faces=np.ascontiguousarray(np.concatenate(faces) if faces else np.zeros((0, 3)), np.int32),
        line_positions=np.ascontiguousarray(
            np.array([(ln.start, ln.end) for ln in lines], np.float64).reshape(-1, 2, 3)
        ),
        line_colors=np.ascontiguousarray(np.array([ln.colors for ln in lines], np.uint8).reshape(-1, 2, 3)),
        uvs=np.ascontiguousarray(np.concatenate(uvs), np.float64) if scene.texture is not None and uvs else None,
    )
