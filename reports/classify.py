"""The classification of every differing pixel: coverage, endpoint, edge, depth order or shading, from each
side's primitive ids and the primitives' outlines; the pixels that ties excuse (depth, texel boundaries)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from reports.reductions import all_of

if TYPE_CHECKING:
    from reports.geometry_oracle import GeometryOracle
from crosscheck.knobs import RenderKnobs
from scenes.model import Scene

# Classes of differing pixels, in the order the report lists them.
CLASSES = ("coverage", "tie", "endpoint", "edge", "depth_order", "shading")

CLASS_INDEX = {name: i for i, name in enumerate(CLASSES)}

# A differing pixel whose centre lies within this distance of a primitive's edge is an `edge` pixel: the two
# sides sample that primitive's boundary by different rules (Bresenham's half-pixel minor-axis rounding against
# GL's pixel-centre test), which moves coverage by at most one pixel.
EDGE_DISTANCE = 1.0

# pyrender does not snap vertices to the lab's pixel centres (moderngl's shader does, as the CPU renderer): its
# edges may lie up to half a pixel's diagonal further, so its silhouette's edge pixels reach that much further.
SILHOUETTE_EDGE_DISTANCE = EDGE_DISTANCE + math.sqrt(0.5)

# A candidate showing a surface this much farther (relative) than the reference's nearest triangle, where that
# triangle strictly contains the pixel's centre, drew a hidden surface: far beyond any depth precision (1e-5 to
# 3e-5 relative between the two sides, reports.tolerance), far below the gap between surfaces a depth test tells
# apart in the library (the pinned tests' 1e-3).
HIDDEN_DEPTH_GAP = 1e-3
UNKNOWN_PRIMITIVE = -2
# A side without primitive ids shows "another primitive" in a depth contest only when its colour differs by more
# than this from the other side's: more than any stage's rounding tolerance (5 LSB at most).
UNREPORTED_COLOUR_GAP = 8  # drawn, by a primitive the renderer did not report


@dataclass(frozen=True)
class Primitives:
    """The screen-space geometry of a scene's primitives, indexed by primitive id, for classification."""

    starts: npt.NDArray[np.float64]  # [P, K, 2]: the start of each boundary segment (a line repeats its one)
    ends: npt.NDArray[np.float64]  # [P, K, 2]
    is_line: npt.NDArray[np.bool_]  # [P]

    @staticmethod
    def from_scene(scene: Scene, knobs: RenderKnobs | None = None) -> Primitives:
        """The scene's own outlines, from the geometry oracle (never from the renderer being judged): in the
        lab's frame, with the lab's snapped vertices under the lab's raster and the exact ones otherwise."""
        if scene.is_3d:
            exact = knobs is not None and knobs.raster != "lab"
            return Primitives.from_outlines(*scene_outlines(scene, "none" if exact else "lab"))
        tri_xy, _ = scene.triangle_arrays()
        line_xy, _ = scene.line_arrays()
        tri = tri_xy.astype(np.float64)
        starts = [tri, np.repeat(line_xy[:, :1].astype(np.float64), 3, axis=1)]
        ends = [np.roll(tri, -1, axis=1), np.repeat(line_xy[:, 1:].astype(np.float64), 3, axis=1)]
        is_line = np.concatenate([np.zeros(len(tri), bool), np.ones(len(line_xy), bool)])
        return Primitives(np.concatenate(starts), np.concatenate(ends), is_line)

    @staticmethod
    def from_outlines(outlines: npt.NDArray[np.float64], triangle_count: int) -> Primitives:
        """Closed outlines [P, K, 2] (NaN-padded: a polygon of fewer corners repeats its first; a primitive with no
        corner at all is kept far away); the first triangle_count are triangles, the rest segments (whose outline
        is the segment there and back)."""
        finite: npt.NDArray[np.bool_] = all_of(np.isfinite(outlines))
        first = np.where(finite[:, :1, None], outlines[:, :1], 1e12)
        starts = np.where(finite[..., None], outlines, first)
        ends = np.roll(starts, -1, axis=1)
        is_line = np.arange(len(outlines)) >= triangle_count
        return Primitives(starts, ends, is_line)

    def __len__(self) -> int:
        return len(self.is_line)

    def edge_distance(self, points: npt.NDArray[np.float64], ids: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """Distance from each point [N, 2] to the boundary of primitive ids[N]."""
        a, b = self.starts[ids], self.ends[ids]  # [N, 3, 2]
        ab = b - a
        ap = points[:, None, :] - a
        length2 = np.einsum("nij,nij->ni", ab, ab)
        t = np.where(length2 > 0, np.einsum("nij,nij->ni", ap, ab) / np.where(length2 > 0, length2, 1), 0.0)
        closest = a + np.clip(t, 0.0, 1.0)[..., None] * ab
        return np.asarray(np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1))

    def nearest_edge_distance(self, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Distance from each point to the nearest boundary of any primitive (chunked to bound memory)."""
        best = np.full(len(points), np.inf)
        if len(self) == 0:
            return best
        for first in range(0, len(self), 256):
            ids = np.arange(first, min(first + 256, len(self)))
            for i in ids:
                best = np.minimum(best, self.edge_distance(points, np.full(len(points), i)))
        return best

    def near_line_endpoint(self, points: npt.NDArray[np.float64], ids: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
        """Whether each point is within one pixel (in x and y) of an endpoint of line primitive ids[N]."""
        valid = ids >= 0
        safe = np.where(valid, ids, 0)
        start, end = self.starts[safe, 0], self.ends[safe, 0]
        near = (np.abs(points - start).max(axis=1) <= 1) | (np.abs(points - end).max(axis=1) <= 1)
        result = valid & self.is_line[safe] & near
        unknown = ids == UNKNOWN_PRIMITIVE
        if unknown.any() and self.is_line.any():
            # An unreported primitive: near the endpoint of any line.
            ends = np.concatenate([self.starts[self.is_line, 0], self.ends[self.is_line, 0]])
            gap = np.abs(points[unknown][:, None, :] - ends[None, :, :]).max(axis=2).min(axis=1)
            result[unknown] = gap <= 1
        return np.asarray(result)


def scene_outlines(scene: Scene, snap: Literal["lab", "none"]) -> tuple[npt.NDArray[np.float64], int]:
    """The outline of every primitive of a 3D scene in the lab's frame, from the harness's own geometry: the
    oracle's projected triangles and lines, and for a triangle the near or far plane cuts, its part between them
    (clipped in the camera's frame, as GL clips, and projected without snapping). Returns [P, K, 2] NaN-padded
    outlines and the number of triangles."""
    from reports.geometry_judge import oracle_for
    from reports.geometry_oracle import to_view, window_positions
    from scenes.geometry import scene_geometry

    oracle = oracle_for(scene, snap)
    outlines = oracle.outlines
    spec = scene.camera
    geometry = scene_geometry(scene)
    view = to_view(geometry.positions, spec)
    z = view[:, 2]
    faces = geometry.faces
    cut = ((z[faces] < spec.near) | (z[faces] > spec.far)).any(axis=1) if len(faces) else np.zeros(0, bool)
    if not cut.any():
        return outlines, oracle.triangle_count
    polygons: dict[int, npt.NDArray[np.float64]] = {}
    for index in np.flatnonzero(cut).tolist():
        face = faces[index]
        polygon = _clip_depth(view[face], spec.near, spec.far)
        exact = window_positions(polygon, spec, scene.width, scene.height) - 0.5
        if snap == "lab" and len(exact):
            # Where a clipping-made corner lies in the lab's snapped world is not the lab's to say: GL clips
            # between the corners already snapped to their pixel centres. The outline is both, the exact polygon
            # and that one, joined at their first corners.
            snapped = _clip_depth(_snap_in_view(view[face], scene), spec.near, spec.far)
            if len(snapped):
                moved = window_positions(snapped, spec, scene.width, scene.height) - 0.5
                exact = np.concatenate([exact, exact[:1], moved, moved[:1]])
        polygons[index] = exact
    corners = max(3, *(len(p) for p in polygons.values()))
    padded = np.full((len(outlines), corners, 2), np.nan)
    padded[:, :3] = outlines
    for i, polygon in polygons.items():
        padded[i] = np.nan
        padded[i, : len(polygon)] = polygon
    return padded, oracle.triangle_count


def _snap_in_view(corners: npt.NDArray[np.float64], scene: Scene) -> npt.NDArray[np.float64]:
    """Corners [3, 3] in the camera's frame, those in front of the eye moved (at their depth) to the centre of the
    lab's pixel they project into, as the lab-mode reference snaps them before GL clips."""
    from reports.geometry_oracle import focal_pixels, window_positions

    spec = scene.camera
    window = window_positions(corners, spec, scene.width, scene.height)
    centre = np.array([0.5 * scene.width + 0.5, 0.5 * scene.height + 0.5])
    f = focal_pixels(spec, scene.height)
    out = corners.copy()
    for k in range(len(corners)):
        if np.isfinite(window[k]).all():
            scale = 1.0 if spec.projection == "orthographic" else corners[k, 2]
            out[k, :2] = (np.floor(window[k]) + 0.5 - centre) * scale / f
    return out


def _clip_depth(polygon: npt.NDArray[np.float64], near: float, far: float) -> npt.NDArray[np.float64]:
    """A convex polygon [N, 3] in the camera's frame clipped to near <= z <= far (Sutherland-Hodgman)."""
    points = [np.asarray(p, np.float64) for p in polygon]
    for plane, sign in ((near, 1.0), (far, -1.0)):  # kept: sign * (z - plane) >= 0
        clipped: list[npt.NDArray[np.float64]] = []
        for k, current in enumerate(points):
            previous = points[k - 1]
            inside, was_inside = sign * (current[2] - plane) >= 0, sign * (previous[2] - plane) >= 0
            if inside != was_inside:
                t = (plane - previous[2]) / (current[2] - previous[2])
                clipped.append(previous + t * (current - previous))
            if inside:
                clipped.append(current)
        points = clipped
        if not points:
            break
    return np.asarray(points, np.float64).reshape(-1, 3)


def primitive_ids(frame: Frame, background: tuple[int, int, int]) -> npt.NDArray[np.int32]:
    if frame.primitive_id is not None:
        return frame.primitive_id
    drawn = np.any(frame.color != np.array(background, dtype=np.uint8), axis=2)
    return np.where(drawn, UNKNOWN_PRIMITIVE, -1).astype(np.int32)


def classify(
    candidate: Frame,
    reference: Frame,
    differs: npt.NDArray[np.bool_],
    primitives: Primitives,
    background: tuple[int, int, int],
    has_depth: bool,
    edge_distance: float = EDGE_DISTANCE,
    *,
    oracle: GeometryOracle | None = None,
    scene: Scene | None = None,
) -> npt.NDArray[np.int8]:
    """A class for every differing pixel (see CLASSES); -1 elsewhere. A pixel within `edge_distance` of a
    primitive's edge is an edge pixel; with the geometry `oracle`, a centre exactly on an edge (and inside no
    primitive) is a tie, and a side that reports no primitive ids is told apart by the scene's colours (flat 2D
    scenes) or by the geometry (a differing pixel where several primitives overlap is a depth-order pixel)."""
    class_map = np.full(differs.shape, -1, dtype=np.int8)
    ys, xs = np.nonzero(differs)
    if len(ys) == 0:
        return class_map
    id_maps = (_ids_of(candidate, background, scene), _ids_of(reference, background, scene))
    a = id_maps[0][ys, xs].astype(np.int64)
    b = id_maps[1][ys, xs].astype(np.int64)
    unreported = (a == UNKNOWN_PRIMITIVE) | (b == UNKNOWN_PRIMITIVE)
    # An unreported primitive matches whatever the other side drew there.
    a = np.where((a == UNKNOWN_PRIMITIVE) & (b >= 0), b, a)
    b = np.where((b == UNKNOWN_PRIMITIVE) & (a >= 0), a, b)
    points = np.stack([xs, ys], axis=1).astype(np.float64)  # the lab's pixel centres are integer points

    def near_edge(ids: npt.NDArray[np.int64], mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        out = np.zeros(len(ids), bool)
        known = mask & (ids >= 0)
        if known.any():
            out[known] = primitives.edge_distance(points[known], ids[known]) <= edge_distance
        unknown = np.flatnonzero(mask & (ids < 0))
        if len(unknown) == 0:
            return out
        by_outlines = np.ones(len(unknown), bool)
        if oracle is not None and edge_distance <= oracle_radius(oracle):
            # The geometry's own distance to the nearest edge of any primitive; where a primitive the oracle does
            # not judge may draw (one crossing the eye plane), its clipped outline decides.
            out[unknown] = oracle.edge_distance[ys[unknown], xs[unknown]] <= edge_distance
            by_outlines = ~out[unknown] & oracle.uncertain[ys[unknown], xs[unknown]]
        rows = unknown[by_outlines]
        if not len(rows):
            return out
        if len(primitives) <= 256:
            out[rows] = primitives.nearest_edge_distance(points[rows]) <= edge_distance
        else:  # a large mesh: the primitives either side drew around the pixel are the candidates
            out[rows] = _near_neighbour_edge(primitives, points[rows], ys[rows], xs[rows], id_maps, edge_distance)
        return out

    classes = np.full(len(ys), CLASS_INDEX["coverage"], dtype=np.int8)
    same = (a == b) & (a >= 0)
    classes[same] = CLASS_INDEX["shading"]
    rest = ~same
    edge = rest & (near_edge(a, rest) | near_edge(b, rest))
    classes[edge] = CLASS_INDEX["edge"]
    both_drawn = rest & ~edge & (a != -1) & (b != -1)
    if has_depth:
        classes[both_drawn] = CLASS_INDEX["depth_order"]
        if oracle is not None:
            # A side without ids drew "the same primitive" by default: where the geometry says several overlap,
            # a different colour away from edges is a different primitive winning the depth test.
            contest = oracle.inside_count[ys, xs] >= 2
            far = oracle.edge_distance[ys, xs] > edge_distance
            # Beyond any rounding of one primitive's colour (the stages' LSB tolerances are at most 5).
            error = np.abs(candidate.color[ys, xs].astype(np.int16) - reference.color[ys, xs]).max(axis=1)
            unlike = error > UNREPORTED_COLOUR_GAP
            classes[same & unreported & contest & far & unlike] = CLASS_INDEX["depth_order"]
    if has_depth and oracle is not None and candidate.depth is not None and reference.depth is not None:
        # Near an edge a different winner is a matter of coverage, unless the reference shows the triangle the
        # geometry says is nearest and strictly contains the centre (every legal rule covers it there) while the
        # candidate shows something clearly farther: its depth test failed, edge or not.
        front = oracle.front[ys, xs]
        clear = oracle.edge_distance[ys, xs] > 2.0**-7  # beyond llvmpipe's 1/256-pixel snapping
        deeper = candidate.depth[ys, xs].astype(np.float64) > reference.depth[ys, xs] * (1.0 + HIDDEN_DEPTH_GAP)
        hidden = rest & edge & (a >= 0) & (b >= 0) & (b == front) & (a != front) & clear & deeper
        classes[hidden] = CLASS_INDEX["depth_order"]
    if oracle is not None:
        tie = (oracle.tie_count[ys, xs] > 0) & (oracle.inside_count[ys, xs] == 0) & (oracle.line_cover[ys, xs] == 0)
        # Where a side reports no ids it may have given the tie to the other owner: a tie as well.
        classes[tie & (rest | unreported)] = CLASS_INDEX["tie"]
    one_sided = rest & ((a == -1) != (b == -1))
    drawn_id = np.where(a != -1, a, b)
    endpoint = one_sided & primitives.near_line_endpoint(points, drawn_id)
    classes[endpoint] = CLASS_INDEX["endpoint"]
    class_map[ys, xs] = classes
    return class_map


def drawn_by_flagged(ids: npt.NDArray[np.int32], flags: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Pixels whose primitive id (an id map [H, W]) has its flag [P] set; ids beyond the flags (lines after the
    triangles), -1 and unreported ids never."""
    known = (ids >= 0) & (ids < len(flags))
    return np.asarray(known & flags[np.where(known, ids, 0)], bool)


def hidden_surfaces(candidate: Frame, reference: Frame, oracle: GeometryOracle) -> npt.NDArray[np.bool_]:
    """Pixels whose depth test the candidate failed, whatever their colours: the reference shows the triangle the
    geometry says is nearest and strictly contains the centre (every legal rule covers it there, beyond
    llvmpipe's 1/256-pixel snapping), or a line at one of its Bresenham pixels, the candidate another primitive
    at least HIDDEN_DEPTH_GAP farther. Both
    sides must name their primitives and keep depth (the CPU renderer and GL do; an external image does not): a
    flat colour (an ambient-lit sphere) hides a reversed depth test from the colours, not from this."""
    none = np.zeros(candidate.color.shape[:2], bool)
    if candidate.primitive_id is None or reference.primitive_id is None:
        return none
    if candidate.depth is None or reference.depth is None:
        return none
    a, b = candidate.primitive_id, reference.primitive_id
    front = oracle.front
    if front.shape != a.shape:
        return none
    clear = oracle.edge_distance > 2.0**-7
    shown_for_certain = (b == front) & clear
    # A line shown by the reference at one of the lab's Bresenham pixels of that very line: GL's rule and the
    # lab's both draw it there, so a candidate that shows something farther there failed its depth test.
    for line, pixels in enumerate(oracle.line_pixels):
        if len(pixels):
            here = np.zeros(a.shape, bool)
            here[pixels[:, 1], pixels[:, 0]] = True
            shown_for_certain |= here & (b == oracle.triangle_count + line)
    with np.errstate(invalid="ignore"):
        deeper = candidate.depth.astype(np.float64) > reference.depth.astype(np.float64) * (1.0 + HIDDEN_DEPTH_GAP)
    return np.asarray((a >= 0) & (b >= 0) & (a != b) & shown_for_certain & deeper & np.isfinite(reference.depth))


def oracle_radius(oracle: GeometryOracle) -> float:
    """How far the oracle's edge distances are exact (beyond, they read +inf)."""
    from reports.geometry_oracle import DISTANCE_RADIUS

    return DISTANCE_RADIUS


def _ids_of(frame: Frame, background: tuple[int, int, int], scene: Scene | None) -> npt.NDArray[np.int32]:
    """A frame's primitive ids; for one that reports none, those its colours tell (a flat 2D scene), else
    UNKNOWN_PRIMITIVE wherever it drew."""
    if frame.primitive_id is None and scene is not None:
        from reports.geometry_judge import ids_by_colour

        by_colour = ids_by_colour(scene, frame)
        if by_colour is not None:
            return by_colour
    return primitive_ids(frame, background)


def _near_neighbour_edge(
    primitives: Primitives,
    points: npt.NDArray[np.float64],
    ys: npt.NDArray[np.intp],
    xs: npt.NDArray[np.intp],
    id_maps: tuple[npt.NDArray[np.int32], npt.NDArray[np.int32]],
    edge_distance: float,
) -> npt.NDArray[np.bool_]:
    """Whether each point lies within edge_distance of the edge of a primitive drawn in its 5x5 neighbourhood."""
    near = np.zeros(len(points), bool)
    for ids in id_maps:
        padded = np.pad(ids, 2, constant_values=-1)
        for dy in range(5):
            for dx in range(5):
                neighbour = padded[ys + dy, xs + dx].astype(np.int64)
                ok = (neighbour >= 0) & ~near
                if ok.any():
                    near[ok] = primitives.edge_distance(points[ok], neighbour[ok]) <= edge_distance
    return near


def line_pixels_of(
    candidate: Frame, reference: Frame, primitives: Primitives, background: tuple[int, int, int]
) -> npt.NDArray[np.bool_]:
    """Pixels where either side drew a line primitive."""
    out = np.zeros(candidate.color.shape[:2], bool)
    if not primitives.is_line.any():
        return out
    for frame in (candidate, reference):
        ids = primitive_ids(frame, background)
        known = (ids >= 0) & (ids < len(primitives))
        out[known] |= primitives.is_line[ids[known]]
    return out


def depth_ties(
    candidate: Frame,
    reference: Frame,
    class_map: npt.NDArray[np.int8],
    tolerance: float,
    depth_floor: float = 1.0,
) -> npt.NDArray[np.bool_] | None:
    """Pixels where both sides drew, different primitives won, and the two winning depths agree within the depth
    tolerance: a tie that the depth buffers' precision (float32 here, 24-bit in GL) breaks either way, excused
    like an edge pixel."""
    if candidate.depth is None or reference.depth is None:
        return None
    a, b = candidate.depth.astype(np.float64), reference.depth.astype(np.float64)
    close = np.zeros(class_map.shape, bool)
    finite = np.isfinite(a) & np.isfinite(b)
    close[finite] = np.abs(a[finite] - b[finite]) <= tolerance * np.maximum(np.abs(b[finite]), depth_floor)
    other = (class_map >= 0) & (class_map != CLASS_INDEX["shading"]) & (class_map != CLASS_INDEX["coverage"])
    return np.asarray(other & close)


# A nearest texel is floor(u * size): where the CPU's coordinate lies this close to a texel boundary (in texels),
# GL's float32 coordinate may fall on the other side. GL's plane a0 + x dadx + y dady (and our float scalar knob)
# rounds terms as large as the largest coordinate on the primitive, so the distance is TEXEL_TIE_UNITS float32
# unit roundoffs (2^-24) of the scene's largest texel coordinate, and at least TEXEL_TIE_DISTANCE. Measured on
# the library: every texel that differs lies within 1.5e-14 texel of a boundary in the lab's mode (exact ties: a
# boundary through a pixel centre), within 4.6e-5 in gl-exact mode and within 2.7e-4 with the float scalar (the
# fast mode), on the grazing floor whose coordinates reach 1600 texels (2.8 units of 1600 x 2^-24).
TEXEL_TIE_DISTANCE = 1e-4

TEXEL_TIE_UNITS = 4.0


def texel_ties(candidate: Frame, scene: Scene, oracle: GeometryOracle | None = None) -> npt.NDArray[np.bool_] | None:
    """Pixels whose nearest texel lies within TEXEL_TIE_DISTANCE of a texel boundary, from the (u, v) the CPU
    renderer sampled, or for a renderer that reports none (an external candidate) from the scene's own geometry
    (`geometry_texcoords`); None for a bilinear or untextured scene, or without either."""
    if scene.texture is None or scene.texture.filter != "nearest":
        return None
    texcoords = candidate.texcoords
    if texcoords is None and oracle is not None:
        texcoords = geometry_texcoords(scene, oracle)
    if texcoords is None:
        return None
    from scenes.textures import texture_pixels

    height, width = texture_pixels(scene.texture).shape[:2]
    x = texcoords[..., 0] * width
    y = texcoords[..., 1] * height
    sampled = np.isfinite(x) & np.isfinite(y)
    if not sampled.any():
        return np.zeros(x.shape, bool)
    extent = float(max(np.abs(x[sampled]).max(), np.abs(y[sampled]).max()))
    tie = max(TEXEL_TIE_DISTANCE, TEXEL_TIE_UNITS * extent * 2.0**-24)
    with np.errstate(invalid="ignore"):
        near = (np.abs(x - np.round(x)) < tie) | (np.abs(y - np.round(y)) < tie)
    return np.asarray(near & sampled, bool)


# GL leaves the subpixel grid that vertices are rounded to, and the rounding, to the implementation (the
# conformance model asks for at least 4 bits): a vertex may move by up to 2^-4 px, and a varying at a centre inside
# the moved triangle is then the exact triangle's at a point within as far of the centre (the barycentric mean of
# the corners' moves). A driver with another rasterizer than llvmpipe (softpipe, a GPU's) may sample a texture as
# at any such point: softpipe samples the top row of texture/uv_outside_repeat, whose centres lie 0.047 px inside
# the quad, as at its edge, across the wrap seam (up to 49 LSB off the centre's texel).
SAMPLE_POSITION_SLACK = 2.0**-4
# A footprint wider than this many texels (a pixel minified that much) is not bounded: anything goes there.
FOOTPRINT_LIMIT = 16


def texture_position_span(
    scene: Scene, oracle: GeometryOracle, where: npt.NDArray[np.bool_], slack: float = SAMPLE_POSITION_SLACK
) -> npt.NDArray[np.float64] | None:
    """At the pixels `where` [H, W], a bound [H, W, 3] on how far the scene's bilinear texture varies (max - min,
    per channel) over the points within `slack` px of the centre on the plane of the triangle there (the one in
    front, or the one whose edge passes through the centre); 0 elsewhere (and where that triangle has no area).
    The box's image in (u, v) is the quadrilateral of its corners' (a projective map keeps lines), so every
    bilinear sample in it mixes the texels of the footprint around that quadrilateral's bounds: their range
    bounds the variation (inf where the footprint exceeds FOOTPRINT_LIMIT texels). None for a 2D, untextured or
    nearest-filtered scene (a nearest texel has its own tie rule: `texel_ties`)."""
    if not scene.is_3d or scene.texture is None or scene.texture.filter != "linear":
        return None
    from reports.geometry_oracle import to_view
    from scenes.geometry import scene_geometry
    from scenes.textures import texture_pixels

    geometry = scene_geometry(scene)
    if geometry.uvs is None or len(geometry.faces) != oracle.triangle_count:
        return None
    count = oracle.triangle_count
    front = oracle.front.reshape(-1)
    nearest = oracle.nearest_primitive.reshape(-1)
    on_edge = (oracle.tie_count.reshape(-1) > 0) & (nearest >= 0) & (nearest < count)  # a tie: distance 0
    owner = np.where(front >= 0, front, np.where(on_edge, nearest, -1))
    owner[owner >= 0] = np.where(oracle.degenerate[owner[owner >= 0]], -1, owner[owner >= 0])
    shown = np.flatnonzero(where.reshape(-1) & (owner >= 0))
    span = np.zeros((oracle.height * oracle.width, 3))
    if not len(shown):
        return span.reshape(oracle.height, oracle.width, 3)
    corners = oracle.triangles[owner[shown]]  # [N, 3, 2] lab frame: the centre of pixel (i, j) is (i, j)
    faces = geometry.faces[owner[shown]]
    uvs = geometry.uvs[faces]  # [N, 3, 2]
    depth = to_view(geometry.positions, scene.camera)[:, 2][faces] if scene.interpolation == "perspective" else None
    texels = texture_pixels(scene.texture)[::-1].astype(np.float64)  # GL's rows: v = 0 at the image's bottom
    height, width = texels.shape[:2]
    centre = np.column_stack([shown % oracle.width, shown // oracle.width]).astype(np.float64)
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    area = _doubled_area(a, b, c)
    at = []
    for dx, dy in ((-slack, -slack), (slack, -slack), (-slack, slack), (slack, slack)):
        q = centre + np.array([dx, dy])
        with np.errstate(invalid="ignore", divide="ignore"):
            weights = np.stack([_doubled_area(b, c, q), _doubled_area(c, a, q), _doubled_area(a, b, q)], axis=1)
            weights /= area[:, None]
            if depth is not None:
                weights = weights / depth
                weights /= weights.sum(axis=1, keepdims=True)
        uv = np.einsum("nk,nkc->nc", weights, uvs)
        at.append(np.column_stack([uv[:, 0] * width - 0.5, uv[:, 1] * height - 0.5]))  # texel coordinates
    texel = np.stack(at)  # [4, N, 2]
    with np.errstate(invalid="ignore"):
        first = np.floor(texel.min(axis=0))
        last = np.floor(texel.max(axis=0)) + 1
        sides = last - first + 1
        finite = all_of(np.isfinite(sides))  # else no sample there: nothing excused
        bounded = finite & all_of(sides <= FOOTPRINT_LIMIT)
    first, sides = first[bounded], sides[bounded].astype(np.int64)
    low = np.full((len(first), 3), np.inf)
    high = np.full((len(first), 3), -np.inf)
    for i in range(int(sides[:, 0].max(initial=0))):
        for j in range(int(sides[:, 1].max(initial=0))):
            inside = (i < sides[:, 0]) & (j < sides[:, 1])
            column = _wrapped(first[inside, 0] + i, width, scene.texture.wrap)
            row = _wrapped(first[inside, 1] + j, height, scene.texture.wrap)
            value = texels[row, column]
            low[inside] = np.minimum(low[inside], value)
            high[inside] = np.maximum(high[inside], value)
    rows = np.where(finite[:, None], np.inf, np.zeros((len(shown), 3)))
    rows[bounded] = high - low
    span[shown] = rows
    return span.reshape(oracle.height, oracle.width, 3)


def position_excused(
    diff: npt.NDArray[np.int16], over: npt.NDArray[np.bool_], lsb: int, scene: Scene, oracle: GeometryOracle
) -> npt.NDArray[np.bool_] | None:
    """Pixels of `over` whose channel differences `diff` [H, W, 3] lie within the texture's variation near the
    centre (`texture_position_span`) plus `lsb`: both sides sampled the texture within SAMPLE_POSITION_SLACK of
    it. None where the scene has no bilinear texture."""
    span = texture_position_span(scene, oracle, over)
    if span is None:
        return None
    return np.asarray(over & all_of(diff <= span + lsb), bool)


def _doubled_area(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], c: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    return np.asarray((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _wrapped(index: npt.NDArray[np.float64], size: int, wrap: str) -> npt.NDArray[np.int64]:
    """Texel indices as GL_REPEAT wraps them, or GL_CLAMP_TO_EDGE clamps them."""
    if wrap == "repeat":
        return np.asarray(np.mod(index, size), np.int64)
    return np.asarray(np.clip(index, 0, size - 1), np.int64)


def geometry_texcoords(scene: Scene, oracle: GeometryOracle) -> npt.NDArray[np.float64] | None:
    """The (u, v) [H, W, 2] of each pixel centre on the triangle in front there (NaN where none), from the
    scene's own vertices, in float64: screen-linear weights, divided by each corner's view depth where the scene
    interpolates perspective-correctly (GL's smooth varyings), as a correct renderer samples. None for a scene
    without texture coordinates or a 2D one."""
    if not scene.is_3d:
        return None
    from reports.geometry_oracle import to_view
    from scenes.geometry import scene_geometry

    geometry = scene_geometry(scene)
    if geometry.uvs is None or len(geometry.faces) != oracle.triangle_count:
        return None
    weights = oracle.front_weights.reshape(-1, 3)
    front = oracle.front.reshape(-1)
    out = np.full((len(front), 2), np.nan)
    shown = np.flatnonzero((front >= 0) & all_of(np.isfinite(weights)))
    corners = geometry.faces[front[shown]]  # [N, 3] vertex indices
    w = weights[shown]
    if scene.interpolation == "perspective":
        depth = to_view(geometry.positions, scene.camera)[:, 2][corners]
        w = w / np.where(depth != 0, depth, np.nan)
        w /= w.sum(axis=1, keepdims=True)
    out[shown] = np.einsum("nk,nkc->nc", w, geometry.uvs[corners])
    return out.reshape(oracle.height, oracle.width, 2)
