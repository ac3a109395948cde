"""Per-pixel and SSIM comparison of two frames, the classification of every differing pixel, and verdicts."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from skimage.metrics import structural_similarity

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from reports.tolerance import DEPTH_RELATIVE_TOLERANCE
from scenes.model import Scene, Tolerance

# Classes of differing pixels, in the order the report lists them.
CLASSES = ("coverage", "endpoint", "edge", "depth_order", "shading")
CLASS_INDEX = {name: i for i, name in enumerate(CLASSES)}
# A differing pixel whose centre lies within this distance of a primitive's edge is an `edge` pixel: the two
# sides sample that primitive's boundary by different rules (Bresenham's half-pixel minor-axis rounding against
# GL's pixel-centre test), which moves coverage by at most one pixel.
EDGE_DISTANCE = 1.0
# pyrender does not snap vertices to the lab's pixel centres (moderngl's shader does, as the CPU renderer): its
# edges may lie up to half a pixel's diagonal further, so its silhouette's edge pixels reach that much further.
SILHOUETTE_EDGE_DISTANCE = EDGE_DISTANCE + math.sqrt(0.5)
_UNKNOWN = -2  # drawn, by a primitive the renderer did not report


@dataclass(frozen=True)
class Primitives:
    """The screen-space geometry of a scene's primitives, indexed by primitive id, for classification."""

    starts: npt.NDArray[np.float64]  # [P, K, 2]: the start of each boundary segment (a line repeats its one)
    ends: npt.NDArray[np.float64]  # [P, K, 2]
    is_line: npt.NDArray[np.bool_]  # [P]

    @staticmethod
    def from_scene(scene: Scene, knobs: RenderKnobs | None = None) -> Primitives:
        if scene.is_3d:
            from crosscheck.knobs import DEFAULT_KNOBS
            from crosscheck.renderers.cpu import render_scene_3d

            # The CPU renderer's own projection and clipping give each primitive's outline in pixels.
            outlines = render_scene_3d(scene, knobs or DEFAULT_KNOBS).outlines
            from scenes.geometry import scene_geometry

            return Primitives.from_outlines(outlines, scene_geometry(scene).triangle_count)
        tri_xy, _ = scene.triangle_arrays()
        line_xy, _ = scene.line_arrays()
        tri = tri_xy.astype(np.float64)
        starts = [tri, np.repeat(line_xy[:, :1].astype(np.float64), 3, axis=1)]
        ends = [np.roll(tri, -1, axis=1), np.repeat(line_xy[:, 1:].astype(np.float64), 3, axis=1)]
        is_line = np.concatenate([np.zeros(len(tri), bool), np.ones(len(line_xy), bool)])
        return Primitives(np.concatenate(starts), np.concatenate(ends), is_line)

    @staticmethod
    def from_outlines(outlines: npt.NDArray[np.float64], triangle_count: int) -> Primitives:
        """Closed outlines [P, K, 2] (NaN where nothing was drawn, kept far away); the first triangle_count are
        triangles, the rest segments (whose outline is the segment there and back)."""
        starts = np.where(np.isfinite(outlines), outlines, 1e12)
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
        unknown = ids == _UNKNOWN
        if unknown.any() and self.is_line.any():
            # An unreported primitive: near the endpoint of any line.
            ends = np.concatenate([self.starts[self.is_line, 0], self.ends[self.is_line, 0]])
            gap = np.abs(points[unknown][:, None, :] - ends[None, :, :]).max(axis=2).min(axis=1)
            result[unknown] = gap <= 1
        return np.asarray(result)


@dataclass
class DepthComparison:
    """The two depth buffers (the lab's view z) where both sides drew the same primitive."""

    compared: int  # pixels where both drew the same primitive
    max_error: float  # view-space units
    max_relative: float  # |dz| / z
    median_relative: float
    tolerance: float  # the relative error allowed (inf: reported, not judged)
    error_map: npt.NDArray[np.float32] = field(repr=False)  # relative error, NaN where not compared

    @property
    def passed(self) -> bool:
        return self.max_relative <= self.tolerance

    def metrics(self) -> dict[str, Any]:
        return {
            "compared_pixels": self.compared,
            "max_error": self.max_error,
            "max_relative_error": self.max_relative,
            "median_relative_error": self.median_relative,
            "relative_tolerance": None if math.isinf(self.tolerance) else self.tolerance,  # None: not judged
            "passed": self.passed,
        }


def _line_pixels(
    candidate: Frame, reference: Frame, primitives: Primitives, background: tuple[int, int, int]
) -> npt.NDArray[np.bool_]:
    """Pixels where either side drew a line primitive."""
    out = np.zeros(candidate.color.shape[:2], bool)
    if not primitives.is_line.any():
        return out
    for frame in (candidate, reference):
        ids = _primitive_ids(frame, background)
        known = (ids >= 0) & (ids < len(primitives))
        out[known] |= primitives.is_line[ids[known]]
    return out


def _depth_ties(
    candidate: Frame, reference: Frame, class_map: npt.NDArray[np.int8], tolerance: float
) -> npt.NDArray[np.bool_] | None:
    """Pixels where both sides drew, different primitives won, and the two winning depths agree within the depth
    tolerance: a tie that the depth buffers' precision (float32 here, 24-bit in GL) breaks either way, excused
    like an edge pixel."""
    if candidate.depth is None or reference.depth is None:
        return None
    a, b = candidate.depth.astype(np.float64), reference.depth.astype(np.float64)
    close = np.zeros(class_map.shape, bool)
    finite = np.isfinite(a) & np.isfinite(b)
    close[finite] = np.abs(a[finite] - b[finite]) <= tolerance * np.maximum(np.abs(b[finite]), 1.0)
    other = (class_map >= 0) & (class_map != CLASS_INDEX["shading"]) & (class_map != CLASS_INDEX["coverage"])
    return np.asarray(other & close)


def compare_depth(candidate: Frame, reference: Frame, tolerance: float) -> DepthComparison | None:
    if candidate.depth is None or reference.depth is None:
        return None
    a_ids, b_ids = candidate.primitive_id, reference.primitive_id
    both = np.isfinite(candidate.depth) & np.isfinite(reference.depth)
    if a_ids is not None and b_ids is not None:
        # A side that drew a primitive it does not name (-2: pyrender's mesh node) matches the other side.
        same = (a_ids == b_ids) | ((a_ids == _UNKNOWN) & (b_ids >= 0)) | ((b_ids == _UNKNOWN) & (a_ids >= 0))
        both &= same & ((a_ids >= 0) | (b_ids >= 0))
    a = candidate.depth.astype(np.float64)
    b = reference.depth.astype(np.float64)
    error = np.full(a.shape, np.nan)
    error[both] = np.abs(a[both] - b[both])
    # Relative to the depth, or absolute below 1: window z lies in [0, 1] and near 0 at the near plane.
    relative = np.where(both, error / np.maximum(np.abs(b), 1.0), np.nan)
    count = int(both.sum())
    return DepthComparison(
        compared=count,
        max_error=float(np.nanmax(error)) if count else 0.0,
        max_relative=float(np.nanmax(relative)) if count else 0.0,
        median_relative=float(np.nanmedian(relative)) if count else 0.0,
        tolerance=tolerance,
        error_map=relative.astype(np.float32),
    )


@dataclass
class Comparison:
    """The comparison of a candidate frame (the CPU renderer) against one reference."""

    reference: str
    differing: int
    share: float
    max_error: int
    mean_error: float
    psnr: float | None  # None when identical (infinite)
    ssim: float | None  # None when the image is too small for a 3x3 window
    classes: dict[str, int]
    tolerance: Tolerance
    passed: bool
    verdict_reason: str
    diff: npt.NDArray[np.uint8] = field(repr=False)  # per-channel absolute difference [H, W, 3]
    class_map: npt.NDArray[np.int8] = field(repr=False)  # CLASS_INDEX per pixel, -1 where equal
    ssim_map: npt.NDArray[np.float64] | None = field(repr=False, default=None)
    depth: DepthComparison | None = None

    def metrics(self) -> dict[str, Any]:
        return {
            "depth": None if self.depth is None else self.depth.metrics(),
            "reference": self.reference,
            "differing_pixels": self.differing,
            "differing_share": self.share,
            "max_error": self.max_error,
            "mean_error": self.mean_error,
            "psnr_db": self.psnr,
            "ssim": self.ssim,
            "classes": dict(self.classes),
            "tolerance": {
                "model": self.tolerance.model,
                "lsb": self.tolerance.lsb,
                "reason": self.tolerance.reason,
            },
            "passed": self.passed,
            "verdict": self.verdict_reason,
        }


# pyrender on the 3D stages: its lighting is its own and it interpolates depth perspective-correctly (the true
# depth), where the lab interpolates view z in screen space; measured on the library, the two depths differ by
# up to 0.3 relative on large tilted triangles and about 1e-2 on fine meshes. So its silhouette is judged
# (coverage may differ only within a pixel of an edge), and where the two sides show different primitives
# (depth_order: the lab's screen-space z against GL's window z decides differently, e.g. where surfaces
# interpenetrate) the pixels are counted and shown but not judged; its depth difference is reported.
SILHOUETTE_TOLERANCE = Tolerance(
    "silhouette",
    0,
    "pyrender lights by its own model: coverage judged (edge pixels excused); depth order and depth reported",
)


def silhouettes(candidate: Frame, reference: Frame) -> tuple[Frame, Frame]:
    """Both frames as coverage images: white where drawn, black where empty, and on the reference grey where
    the two sides drew different known primitives (a visible-surface difference). Depth and ids are kept."""

    def drawn(frame: Frame) -> npt.NDArray[np.bool_]:
        if frame.primitive_id is not None:
            return np.asarray(frame.primitive_id != -1)
        if frame.depth is not None:
            return np.asarray(np.isfinite(frame.depth))
        return np.ones(frame.color.shape[:2], bool)

    def image(mask: npt.NDArray[np.bool_], other: npt.NDArray[np.bool_] | None = None) -> npt.NDArray[np.uint8]:
        out = np.where(mask[..., None], np.uint8(255), np.uint8(0)).repeat(3, axis=2).astype(np.uint8)
        if other is not None:
            out[other] = 160
        return out

    a, b = drawn(candidate), drawn(reference)
    other = None
    if candidate.primitive_id is not None and reference.primitive_id is not None:
        ids_a, ids_b = candidate.primitive_id, reference.primitive_id
        other = a & b & (ids_a >= 0) & (ids_b >= 0) & (ids_a != ids_b)
    return (
        Frame(image(a), candidate.depth, candidate.primitive_id, candidate.timings),
        Frame(image(b, other), reference.depth, reference.primitive_id, reference.timings),
    )


def ssim(a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8]) -> tuple[float | None, npt.NDArray[np.float64] | None]:
    """SSIM over RGB with an explicit data range; the window shrinks (odd, >= 3) to fit small images."""
    if a.shape != b.shape:
        raise ValueError(f"SSIM needs images of the same shape, got {a.shape} and {b.shape}")
    side = min(a.shape[0], a.shape[1])
    if side < 3:
        return None, None
    win_size = min(7, side if side % 2 == 1 else side - 1)
    value, full = structural_similarity(  # type: ignore[no-untyped-call]
        a, b, data_range=255, channel_axis=-1, win_size=win_size, full=True
    )
    return float(value), np.asarray(full, dtype=np.float64).mean(axis=2)


def _primitive_ids(frame: Frame, background: tuple[int, int, int]) -> npt.NDArray[np.int32]:
    if frame.primitive_id is not None:
        return frame.primitive_id
    drawn = np.any(frame.color != np.array(background, dtype=np.uint8), axis=2)
    return np.where(drawn, _UNKNOWN, -1).astype(np.int32)


def classify(
    candidate: Frame,
    reference: Frame,
    differs: npt.NDArray[np.bool_],
    primitives: Primitives,
    background: tuple[int, int, int],
    has_depth: bool,
    edge_distance: float = EDGE_DISTANCE,
) -> npt.NDArray[np.int8]:
    """A class for every differing pixel (see CLASSES); -1 elsewhere. A pixel within `edge_distance` of a
    primitive's edge is an edge pixel."""
    class_map = np.full(differs.shape, -1, dtype=np.int8)
    ys, xs = np.nonzero(differs)
    if len(ys) == 0:
        return class_map
    id_maps = (_primitive_ids(candidate, background), _primitive_ids(reference, background))
    a = id_maps[0][ys, xs].astype(np.int64)
    b = id_maps[1][ys, xs].astype(np.int64)
    # An unreported primitive matches whatever the other side drew there.
    a = np.where((a == _UNKNOWN) & (b >= 0), b, a)
    b = np.where((b == _UNKNOWN) & (a >= 0), a, b)
    points = np.stack([xs, ys], axis=1).astype(np.float64)  # the lab's pixel centres are integer points

    def near_edge(ids: npt.NDArray[np.int64], mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        out = np.zeros(len(ids), bool)
        known = mask & (ids >= 0)
        if known.any():
            out[known] = primitives.edge_distance(points[known], ids[known]) <= edge_distance
        unknown = mask & (ids < 0)
        if unknown.any():
            if len(primitives) <= 256:
                out[unknown] = primitives.nearest_edge_distance(points[unknown]) <= edge_distance
            else:  # a large mesh: the primitives either side drew around the pixel are the candidates
                out[unknown] = _near_neighbour_edge(
                    primitives, points[unknown], ys[unknown], xs[unknown], id_maps, edge_distance
                )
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
    one_sided = rest & ((a == -1) != (b == -1))
    drawn_id = np.where(a != -1, a, b)
    endpoint = one_sided & primitives.near_line_endpoint(points, drawn_id)
    classes[endpoint] = CLASS_INDEX["endpoint"]
    class_map[ys, xs] = classes
    return class_map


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


def _deviation_ok(a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8], lsb: int) -> npt.NDArray[np.bool_]:
    """dEQP-style position deviation: each pixel of a matches some pixel of b within ±1 px (and lsb)."""
    height, width = a.shape[:2]
    padded = np.pad(b.astype(np.int16), ((1, 1), (1, 1), (0, 0)), mode="edge")
    ok = np.zeros((height, width), bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            shifted = padded[dy : dy + height, dx : dx + width]
            ok |= np.abs(a.astype(np.int16) - shifted).max(axis=2) <= lsb
    return ok


def _matches_within_a_pixel(a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8], lsb: int) -> npt.NDArray[np.bool_]:
    """Pixels where each image's colour is found in the other within ±1 px (and lsb): both ways."""
    return _deviation_ok(a, b, lsb) & _deviation_ok(b, a, lsb)


# A nearest texel is floor(u * size): where the CPU's coordinate lies this close to a texel boundary (in texels),
# GL's float32 coordinate may fall on the other side. GL's plane a0 + x dadx + y dady (and our float scalar knob)
# rounds terms as large as the largest coordinate on the primitive, so the distance is TEXEL_TIE_UNITS float32
# unit roundoffs (2^-24) of the scene's largest texel coordinate, and at least TEXEL_TIE_DISTANCE. Measured on
# the library: every texel that differs lies within 1.5e-14 texel of a boundary in the lab's mode (exact ties: a
# boundary through a pixel centre), within 4.6e-5 in gl-exact mode and within 2.7e-4 with the float scalar (the
# fast mode), on the grazing floor whose coordinates reach 1600 texels (2.8 units of 1600 x 2^-24).
TEXEL_TIE_DISTANCE = 1e-4
TEXEL_TIE_UNITS = 4.0


def texel_ties(candidate: Frame, scene: Scene) -> npt.NDArray[np.bool_] | None:
    """Pixels whose nearest texel lies within TEXEL_TIE_DISTANCE of a texel boundary, from the (u, v) the CPU
    renderer sampled; None without them (an external candidate, a bilinear or untextured scene)."""
    if scene.texture is None or scene.texture.filter != "nearest" or candidate.texcoords is None:
        return None
    from scenes.textures import texture_pixels

    height, width = texture_pixels(scene.texture).shape[:2]
    x = candidate.texcoords[..., 0] * width
    y = candidate.texcoords[..., 1] * height
    sampled = np.isfinite(x) & np.isfinite(y)
    if not sampled.any():
        return np.zeros(x.shape, bool)
    extent = float(max(np.abs(x[sampled]).max(), np.abs(y[sampled]).max()))
    tie = max(TEXEL_TIE_DISTANCE, TEXEL_TIE_UNITS * extent * 2.0**-24)
    with np.errstate(invalid="ignore"):
        near = (np.abs(x - np.round(x)) < tie) | (np.abs(y - np.round(y)) < tie)
    return np.asarray(near & sampled, bool)


def judge(
    tolerance: Tolerance,
    error: npt.NDArray[np.int16],
    class_map: npt.NDArray[np.int8],
    candidate: npt.NDArray[np.uint8],
    reference: npt.NDArray[np.uint8],
    depth_ties: npt.NDArray[np.bool_] | None = None,
    line_pixels: npt.NDArray[np.bool_] | None = None,
    texel_tie_pixels: npt.NDArray[np.bool_] | None = None,
) -> tuple[bool, str]:
    """Apply a tolerance model; the reason names the model and what decided it."""
    over = error > tolerance.lsb
    texel_excused = 0
    if texel_tie_pixels is not None:
        # A nearest texel on a texel boundary may be either: excused under every model.
        texel_excused = int((over & texel_tie_pixels).sum())
        over = over & ~texel_tie_pixels
    name = tolerance.describe()
    if tolerance.model == "exact":
        count = int((error > 0).sum())
        return count == 0, f"{name}: {count} pixels differ" if count else f"{name}: identical"
    if tolerance.model == "lsb":
        count = int(over.sum())
        return (
            count == 0,
            f"{name}: {count} pixels beyond ±{tolerance.lsb}" if count else f"{name}: all within",
        )
    if tolerance.model == "edge":
        excused = (class_map == CLASS_INDEX["edge"]) | (class_map == CLASS_INDEX["endpoint"])
        if depth_ties is not None:
            excused |= depth_ties
        bad = int((over & ~excused).sum())
        if bad:
            return False, f"{name}: {bad} pixels beyond ±{tolerance.lsb} away from edges and endpoints"
        return True, f"{name}: {int((over & excused).sum())} edge/endpoint pixels excused, the rest within"
    if tolerance.model == "coverage":
        # Every pixel the same primitive on both sides (depth ties excused); lines keep the edge model.
        lines = line_pixels if line_pixels is not None else np.zeros(class_map.shape, bool)
        ties = depth_ties if depth_ties is not None else np.zeros(class_map.shape, bool)
        other = (class_map >= 0) & (class_map != CLASS_INDEX["shading"]) & ~ties
        edge_like = (class_map == CLASS_INDEX["edge"]) | (class_map == CLASS_INDEX["endpoint"])
        wrong_primitive = int((other & ~lines).sum())
        wrong_colour = int((over & ~other & ~lines & ~ties).sum())
        wrong_line = int((lines & (error > max(tolerance.lsb, 2)) & ~edge_like).sum())
        if wrong_primitive or wrong_colour or wrong_line:
            return False, (
                f"{name}: {wrong_primitive} pixels show another primitive, {wrong_colour} beyond ±{tolerance.lsb}"
                + (f", {wrong_line} line pixels off" if wrong_line else "")
            )
        return True, f"{name}: every pixel the same primitive on both sides (lines aside), colours within"
    if tolerance.model == "silhouette":
        excused = (class_map == CLASS_INDEX["edge"]) | (class_map == CLASS_INDEX["endpoint"])
        order = int((class_map == CLASS_INDEX["depth_order"]).sum())
        bad = int((over & ~excused & (class_map != CLASS_INDEX["depth_order"])).sum())
        if bad:
            return False, f"{name}: {bad} pixels of coverage differ away from edges"
        return True, f"{name}: coverage equal but for {int((over & excused).sum())} edge pixels; {order} depth-order"
    if tolerance.model in ("texel", "band"):
        # The edge model, and a border one pixel off: nearest texels on a texel boundary (excused above by the
        # CPU's coordinates; without them, an external candidate, as for bands) and the borders of quantised
        # bands (a 1-LSB difference of the colour moves a band's border where the colour crosses its
        # threshold): a pixel whose colour the other side has within ±1 px, both ways.
        excused = (class_map == CLASS_INDEX["edge"]) | (class_map == CLASS_INDEX["endpoint"])
        if depth_ties is not None:
            excused |= depth_ties
        shifted = np.zeros(over.shape, bool)
        if tolerance.model == "band" or texel_tie_pixels is None:
            shifted = _matches_within_a_pixel(candidate, reference, tolerance.lsb)
        borders = int((over & ~excused & shifted).sum()) + texel_excused
        what = "band-border" if tolerance.model == "band" else "texel-boundary"
        where = "band borders" if tolerance.model == "band" else "texel boundaries"
        bad = int((over & ~excused & ~shifted).sum())
        if bad:
            return False, f"{name}: {bad} pixels beyond ±{tolerance.lsb} away from edges and {where}"
        return True, (
            f"{name}: {int((over & excused).sum())} edge pixels and {borders} {what} pixels excused, the rest within"
        )
    if tolerance.model == "deviation":
        ok = _matches_within_a_pixel(candidate, reference, tolerance.lsb)
        bad = int((over & ~ok).sum())
        if bad:
            return False, f"{name}: {bad} pixels match nothing within ±1 px"
        return True, f"{name}: every differing pixel matches within ±1 px"
    raise ValueError(f"unknown tolerance model {tolerance.model!r}")


def compare(
    candidate: Frame,
    reference: Frame,
    reference_name: str,
    scene: Scene,
    tolerance: Tolerance,
    primitives: Primitives | None = None,
    depth_tolerance: float | None = None,
) -> Comparison:
    """Compare two frames under `tolerance`; depth (3D scenes) within `depth_tolerance` relative, by default
    the tolerance's own or the stage-independent DEPTH_RELATIVE_TOLERANCE."""
    if candidate.color.shape != reference.color.shape:
        raise ValueError(
            f"{scene.id}: image shapes differ: candidate {candidate.color.shape}, "
            f"{reference_name} {reference.color.shape}"
        )
    primitives = primitives if primitives is not None else Primitives.from_scene(scene)
    if depth_tolerance is None:
        depth_tolerance = DEPTH_RELATIVE_TOLERANCE if tolerance.depth is None else tolerance.depth
    a, b = candidate.color, reference.color
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16))
    error = diff.max(axis=2)
    differs = error > 0
    edge_distance = SILHOUETTE_EDGE_DISTANCE if tolerance.model == "silhouette" else EDGE_DISTANCE
    class_map = classify(candidate, reference, differs, primitives, scene.background, scene.needs_depth, edge_distance)
    mse = float((diff.astype(np.float64) ** 2).mean())
    ssim_value, ssim_map = ssim(a, b)
    ties = _depth_ties(candidate, reference, class_map, depth_tolerance) if scene.needs_depth else None
    lines = _line_pixels(candidate, reference, primitives, scene.background)
    texel_tie_pixels = texel_ties(candidate, scene)
    passed, reason = judge(tolerance, error, class_map, a, b, ties, lines, texel_tie_pixels)
    if texel_tie_pixels is not None and tolerance.model != "texel":
        reason += f"; {int((texel_tie_pixels & (error > tolerance.lsb)).sum())} texel-boundary pixels excused"
    depth = compare_depth(candidate, reference, depth_tolerance) if scene.needs_depth else None
    if depth is not None and not depth.passed:
        passed = False
        reason += f"; depth off by up to {depth.max_relative:.2e} relative (allowed {depth.tolerance:.0e})"
    elif depth is not None and math.isinf(depth.tolerance):
        reason += (
            f"; depth reported, not judged: median {depth.median_relative:.1e}, max {depth.max_relative:.1e} "
            f"relative on {depth.compared} pixels"
        )
    elif depth is not None:
        reason += f"; depth within {depth.tolerance:.0e} relative on {depth.compared} pixels"
    return Comparison(
        reference=reference_name,
        differing=int(differs.sum()),
        share=float(differs.mean()),
        max_error=int(error.max()),
        mean_error=float(diff.mean()),
        psnr=None if mse == 0 else 10 * math.log10(255.0**2 / mse),
        ssim=ssim_value,
        classes={name: int((class_map == i).sum()) for i, name in enumerate(CLASSES)},
        tolerance=tolerance,
        passed=passed,
        verdict_reason=reason,
        diff=diff.astype(np.uint8),
        class_map=class_map,
        ssim_map=ssim_map,
        depth=depth,
    )
