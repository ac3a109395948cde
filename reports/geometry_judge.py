"""Every image judged against the scene's own geometry before it is compared with anything: the CPU renderer's,
each OpenGL reference's, a candidate's (DESIGN.md 4b).

The facts come from the geometric oracle (reports.geometry_oracle), computed by the harness alone. The rules
hold whichever legal fill convention drew the image:

- *crack*: a pixel whose centre every legal rule covers (strictly inside a triangle, or on an edge where both
  llvmpipe's and D3D's tie rules give it to some triangle: the interior of the union of a surface) left undrawn.
  GL 4.5 14.6.1: a centre on an edge shared by two polygons belongs to exactly one of them, never to neither.
- *outside*: a pixel drawn though no primitive comes within `OUTSIDE_DISTANCE` of its centre.
- *half-pixel shift*: coverage that matches the geometry sampled half a pixel off (at pixel corners, the classic
  bug of sampling (i, j) instead of (i + 1/2, j + 1/2)) far better than at the centres, even though every pixel
  it gets wrong lies within a pixel of an edge.
- *tie rule*: where the two legal rules disagree, which one the image follows (gl, d3d, both — the lab's
  Bresenham edges draw every edge pixel —, or neither consistently); reported, and used by the comparison to
  excuse tie pixels of a renderer that follows another legal rule than the reference's.

A reference that fails these (nothing drawn where the geometry says something must be, or drawing far outside
it) is a broken reference: its comparisons would judge nothing.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from reports.geometry_oracle import GeometryOracle, Snap, segment_distance, undirected_edge_keys
from reports.reductions import all_of, any_of, reduce_axes
from scenes.model import Scene

# A pixel drawn farther than this from every primitive's edge (and not inside one) is drawn outside the geometry:
# the lab's Bresenham edge pixels lie within half a pixel of the edge along the minor axis (at most 0.71 px
# away), GL's diamond-exit line pixels within a pixel of the segment; 1.5 px leaves a margin for unsnapped
# references (pyrender) and a guard for float32 vertices, and no more.
OUTSIDE_DISTANCE = 1.5
# Under the half-space modes the renderers snap vertices to 1/256 pixel (llvmpipe's 8 subpixel bits), the oracle
# keeps the exact positions: a centre this close to an edge may fall either way.
SNAP_UNCERTAINTY = 2.0**-7
# A shift is diagnosed when sampling half a pixel off explains the coverage this much better than the centres
# (mismatching pixels at the shift at most this share of those at the centres) and the centres leave at least
# SHIFT_MIN_PIXELS unexplained: the lab's Bresenham edges (a superset of centre coverage on every side) stay far
# from it, a renderer sampling corners comes to ~0 (measured on the library, tests/test_geometry_judge.py).
SHIFT_RATIO = 0.25
SHIFT_MIN_PIXELS = 8
SHIFTS: tuple[tuple[float, float], ...] = tuple(
    (dx, dy) for dx in (-0.5, 0.0, 0.5) for dy in (-0.5, 0.0, 0.5) if (dx, dy) != (0.0, 0.0)
)


@functools.lru_cache(maxsize=8)
def oracle_for(scene: Scene, snap: Snap) -> GeometryOracle:
    """The scene's oracle, computed once per process for each vertex model (the classifier's outlines and every
    image's geometry verdict share it). A 2D scene's vertices are integer pixels under either model: one oracle."""
    if not scene.is_3d and snap != "lab":
        return dataclasses.replace(oracle_for(scene, "lab"), snap=snap)
    return GeometryOracle.from_scene(scene, snap)


def snap_for(raster: str) -> Snap:
    """The vertex model of a rasterizer: the lab's integer pixels, or GL's exact positions (half-space)."""
    return "lab" if raster == "lab" else "none"


@dataclass(frozen=True)
class Problem:
    """One way an image breaks the geometry: its kind, how many pixels, a sentence, and a few of the pixels."""

    kind: str  # crack | outside | blank | shift | tie-rule
    pixels: int
    message: str
    where: list[tuple[int, int]] = field(default_factory=list)  # (x, y), up to 8

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "pixels": self.pixels, "message": self.message, "where": self.where}


@dataclass(frozen=True)
class GeometryVerdict:
    """An image against the scene's geometry."""

    passed: bool
    problems: list[Problem]
    tie_rule: str  # gl | d3d | both | neither | mixed | none (no tie the rules disagree on)
    must_draw: int  # pixels every legal rule covers (judged, certain)
    drawn: int
    judged: bool  # False when the oracle judges no pixel of this scene (e.g. a vertex behind the eye)
    tie_mask: npt.NDArray[np.bool_] = field(repr=False)  # pixels where the two legal rules disagree
    shift: tuple[float, float] | None = None

    @property
    def summary(self) -> str:
        if not self.judged:
            return "geometry: not judged (the oracle does not model this scene's clipping)"
        if self.passed:
            rule = {"gl": "llvmpipe's (GL)", "d3d": "D3D's top-left", "both": "both (every edge pixel drawn)"}
            tie = f"; ties by {rule[self.tie_rule]} rule" if self.tie_rule in rule else ""
            return f"geometry: every centre inside drawn, nothing drawn outside{tie}"
        return "geometry: " + "; ".join(p.message for p in self.problems)

    def to_json(self) -> dict[str, Any]:
        return {
            "passed": self.passed,
            "judged": self.judged,
            "summary": self.summary,
            "tie_rule": self.tie_rule,
            "must_draw": self.must_draw,
            "drawn": self.drawn,
            "shift": list(self.shift) if self.shift else None,
            "problems": [p.to_json() for p in self.problems],
        }


def drawn_mask(frame: Frame, background: tuple[int, int, int]) -> npt.NDArray[np.bool_]:
    """Where a frame drew: its primitive ids where it reports them, else every pixel not of the background
    colour (a candidate's image)."""
    if frame.primitive_id is not None:
        return np.asarray(frame.primitive_id != -1)
    return np.asarray(np.any(frame.color != np.array(background, np.uint8), axis=2))


def _where(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    ys, xs = np.nonzero(mask)
    return [(int(x), int(y)) for y, x in zip(ys[:8], xs[:8], strict=True)]


def judge_geometry(
    scene: Scene,
    oracle: GeometryOracle,
    frame: Frame,
    *,
    background_ambiguous: npt.NDArray[np.bool_] | None = None,
    slack: float = 0.0,
) -> GeometryVerdict:
    """Judge one image against the geometry (see the module's rules).

    slack: pixels this close to an edge may go either way (and no shift is diagnosed): a renderer whose vertices
        may lie that far from the oracle's (pyrender places them by its own camera, unsnapped: half a pixel's
        diagonal, as reports.classify.SILHOUETTE_EDGE_DISTANCE allows).
    background_ambiguous: pixels where undrawn cannot be told from drawn in the background colour (a candidate
        without primitive ids, where the reference also shows the background colour there): not counted as
        cracks.
    """
    drawn = drawn_mask(frame, scene.background)
    certain = ~oracle.uncertain
    # llvmpipe's 1/256 snapping of a 3D scene's exact vertices (2D vertices are on pixel centres: nothing to
    # snap), or the renderer's own vertex placement.
    blur = max(SNAP_UNCERTAINTY if oracle.snap == "none" and scene.is_3d else 0.0, slack)
    if blur > 0:
        certain &= ~(oracle.edge_distance < blur)
    judged = bool(certain.any()) and bool(oracle.judged.any())
    must = (oracle.inside_count > 0) | (_union_interior_ties(oracle) & ~_clipped_ties(oracle))
    must &= certain
    near_union = blur > 0 and blur <= SNAP_UNCERTAINTY and judged
    if near_union:
        # A centre that close to an edge may fall on either side of it, but on either side of a shared edge lies
        # a triangle of the surface: the union covers it whatever the vertices' snapping (a crack still shows).
        # (Not for pyrender's wider slack: most of a dense mesh's centres lie that near an edge, 0.4 s on the
        # armadillo for a reference check that its interiors already make.)
        must |= _union_interior_near(oracle, blur)
    rules_differ = ((oracle.covered_gl > 0) != (oracle.covered_d3d > 0)) & certain & (oracle.inside_count == 0)
    problems: list[Problem] = []
    if not judged:
        return GeometryVerdict(True, [], "none", 0, int(drawn.sum()), False, rules_differ)

    missing = must & ~drawn
    if background_ambiguous is not None:
        missing &= ~background_ambiguous
    count = int(missing.sum())
    if must.any() and count == int(must.sum()):
        problems.append(Problem("blank", count, f"blank: nothing drawn where the geometry covers {count} pixels"))
    elif count:
        shared = oracle.on_shared_edge | (_union_interior_near(oracle, blur) if near_union else False)
        where = "along shared edges" if bool((missing & shared).any()) else "inside the primitives"
        problems.append(
            Problem(
                "crack",
                count,
                f"crack: {count} pixels {where} drawn by no primitive, though every legal fill rule covers them",
                _where(missing),
            )
        )

    near = (oracle.edge_distance <= OUTSIDE_DISTANCE + slack) | (oracle.inside_count > 0) | (oracle.tie_count > 0)
    near |= oracle.line_cover > 0
    outside = drawn & ~near & certain
    count = int(outside.sum())
    if count:
        problems.append(
            Problem(
                "outside",
                count,
                f"outside: {count} pixels drawn more than {OUTSIDE_DISTANCE:g} px from every primitive",
                _where(outside),
            )
        )

    tie_rule = _tie_rule(drawn, oracle, rules_differ)
    ids = frame.primitive_id if frame.primitive_id is not None else ids_by_colour(scene, frame)
    if ids is not None and not scene.is_3d:  # on shared edges both rules cover: who owns the tie tells the rule
        owners_differ = (oracle.last_gl != oracle.last_d3d) & certain & (oracle.inside_count == 0)
        owners_differ &= oracle.line_cover == 0
        if owners_differ.any() and tie_rule in ("none", "gl", "d3d"):
            by_owner = _tie_rule_by_owner(ids, oracle, owners_differ)
            tie_rule = by_owner if tie_rule in ("none", by_owner) else "mixed"
    # A renderer sampling half a pixel off leaves centres inside undrawn on one side (and draws outside them on
    # the other): only where some are missing can the coverage be a shift (the lab's Bresenham edges only add).
    shift = _shift(oracle, drawn, certain) if missing.any() and slack == 0 else None
    if shift is not None:
        problems = [p for p in problems if p.kind != "crack"]
        problems.insert(
            0,
            Problem(
                "shift",
                int(missing.sum()),
                f"half-pixel shift: the coverage is the geometry sampled {_direction(shift)} of each pixel centre "
                f"(at pixel corners), not at the centre: {int(missing.sum())} centres inside left undrawn",
                _where(missing),
            ),
        )
    return GeometryVerdict(
        not problems, problems, tie_rule, int(must.sum()), int(drawn.sum()), True, rules_differ, shift
    )


@functools.lru_cache(maxsize=16)
def _union_interior_ties(oracle: GeometryOracle) -> npt.NDArray[np.bool_]:
    """Tie pixels inside the union of the triangles, which every consistent fill rule gives to some triangle: a
    centre on an edge shared by two triangles lying on its opposite sides (GL 4.5 14.6.1: exactly one of them
    owns it), or a vertex both llvmpipe's and D3D's rules give to some triangle there. A centre on an edge of the
    union's boundary may be left by a legal rule (softpipe's leaves left edges, llvmpipe's right ones). A fact of
    the geometry alone: computed once per oracle (read-only), whichever images it judges."""
    out = np.zeros((oracle.height, oracle.width), bool)
    ties = oracle.tie_edges
    if len(ties):
        edges = np.asarray(ties.edges, np.int64)
        vertex = (edges & (edges - 1)) != 0  # two bits: the sample is a corner
        flat = np.asarray(ties.y, np.int64) * oracle.width + np.asarray(ties.x, np.int64)
        primitive = np.asarray(ties.primitive, np.int64)
        inside = _corners_inside(oracle.triangles, flat[vertex], primitive[vertex], edges[vertex])
        shared = ~vertex & np.asarray(ties.shared, bool)
        inside = np.concatenate(
            [inside, _opposite_sides(oracle.triangles, flat[shared], primitive[shared], edges[shared])]
        )
        out.reshape(-1)[inside] = True
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=16)
def _edge_table(
    oracle: GeometryOracle,
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float64], npt.NDArray[np.void], npt.NDArray[np.int64]]:
    """The drawn triangles (judged, not culled, of some area, inside the viewport: GL's clipper leaves them be)
    and every edge of theirs under a key that ignores direction (endpoints in (x, y) order), sorted: (usable [T],
    keys [3T, 4], the sorted keys of usable triangles' edges as 32-byte records, their rows 3 t + k)."""
    triangles = oracle.triangles
    count = len(triangles)
    low = np.array([-0.5, -0.5])
    high = np.array([oracle.width - 0.5, oracle.height - 0.5])
    with np.errstate(invalid="ignore"):
        inside_view = all_of((triangles >= low) & (triangles <= high), (1, 2))
    usable = oracle.judged[:count] & ~oracle.culled & ~oracle.degenerate & inside_view
    keys = undirected_edge_keys(triangles) + 0.0  # -0.0 reads as 0.0 (the keys are compared as bytes)
    rows = np.flatnonzero(np.repeat(usable, 3))
    table = np.ascontiguousarray(keys[rows]).view(np.dtype((np.void, 32))).reshape(-1)
    order = np.argsort(table, kind="stable")
    return usable, keys, table[order], rows[order]


@functools.lru_cache(maxsize=16)
def _union_interior_near(oracle: GeometryOracle, blur: float) -> npt.NDArray[np.bool_]:
    """Centres within `blur` of an edge that lie inside the union of a surface's triangles however the vertices
    move by up to `blur` (llvmpipe's 1/256-pixel snapping, pyrender's own camera): the nearest edge is shared by
    exactly two drawn triangles on its opposite sides, and the centre lies farther than 2 * blur from their other
    edges. Then the centre is in one of the two triangles or on their edge (a point within d of the edge but
    outside its triangle would be nearer than d to another edge), and stays so when the vertices move: a fill
    rule gives it to one of them (GL 4.5 14.6.1), so a renderer that leaves it undrawn has a crack, in 3D as in
    2D. A fact of the geometry alone, computed once per oracle and blur (read-only)."""
    height, width = oracle.height, oracle.width
    out = np.zeros((height, width), bool)
    triangles = oracle.triangles
    count = len(triangles)
    nearest = oracle.nearest_primitive.reshape(-1)
    flat = np.flatnonzero(
        (oracle.edge_distance.reshape(-1) < blur) & ~oracle.uncertain.reshape(-1) & (nearest >= 0) & (nearest < count)
    )
    usable, keys, table, rows = _edge_table(oracle)
    if len(flat) and len(table) >= 2:
        ids = nearest[flat].astype(np.int64)
        at = np.arange(len(ids))
        point = np.column_stack([flat % width, flat // width]).astype(np.float64)
        mine = triangles[ids]
        distances = [segment_distance(mine[:, k], mine[:, (k + 1) % 3], point) for k in range(3)]
        edge = np.argmin(np.stack(distances, axis=1), axis=1)  # the nearest edge of the nearest triangle
        query = np.ascontiguousarray(keys[ids * 3 + edge]).view(table.dtype).reshape(-1)
        first = np.searchsorted(table, query, side="left")
        pair = (np.searchsorted(table, query, side="right") - first == 2) & usable[ids]  # two drawn triangles
        first = np.minimum(first, len(table) - 2)
        row_one, row_two = rows[first], rows[first + 1]
        pair &= (row_one // 3 == ids) | (row_two // 3 == ids)
        partner_row = np.where(row_one // 3 == ids, row_two, row_one)
        theirs, partner_edge = triangles[partner_row // 3], partner_row % 3
        a, b = mine[at, edge], mine[at, (edge + 1) % 3]
        pair &= _cross(a, b, mine[at, (edge + 2) % 3]) * _cross(a, b, theirs[at, (partner_edge + 2) % 3]) < 0
        for corners, shared in ((mine, edge), (theirs, partner_edge)):  # far from the pair's other edges
            for k in (1, 2):
                other = (shared + k) % 3
                pair &= segment_distance(corners[at, other], corners[at, (other + 1) % 3], point) > 2 * blur
        out.reshape(-1)[flat[pair]] = True
    out.setflags(write=False)
    return out


def _cross(
    a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], c: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    return np.asarray((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _corners_inside(
    triangles: npt.NDArray[np.float64],
    flat: npt.NDArray[np.int64],
    primitive: npt.NDArray[np.int64],
    bits: npt.NDArray[np.int64],
) -> npt.NDArray[np.int64]:
    """The samples (flat indices) at triangle corners that lie inside the union: the triangles meeting there go
    all the way round (as at a fan's centre); a corner on the union's rim (a fan's outer vertex) may be left.

    Each triangle covers the sector between its two edges at the corner; the sectors (overlapping folds of a mesh
    may sum to a full turn and still leave a gap) must leave no direction uncovered, to within 1e-9 rad. All
    samples at once: the sectors' pieces as intervals on [0, 2 pi], sorted by sample and angle; the circle is
    covered when the intervals, each widened by the tolerance, form one run (their open count never falls to 0
    before the sample's last event) from 0 to 2 pi."""
    if not len(flat):
        return np.zeros(0, np.int64)
    # The corner is the vertex shared by the two edges whose bits are set: k where edges k-1 and k meet.
    has = [(bits & (1 << e)) != 0 for e in range(3)]
    k = np.where(has[0] & has[2], 0, np.where(has[0] & has[1], 1, 2))
    corners = triangles[primitive]
    rows = np.arange(len(flat))
    p, q, r = corners[rows, k], corners[rows, (k + 1) % 3], corners[rows, (k + 2) % 3]
    towards_q = np.arctan2(q[:, 1] - p[:, 1], q[:, 0] - p[:, 0])
    towards_r = np.arctan2(r[:, 1] - p[:, 1], r[:, 0] - p[:, 0])
    turn = 2 * np.pi
    width = (towards_r - towards_q) % turn
    backwards = width > np.pi  # the sector is the other way round (the triangle's winding)
    first = np.where(backwards, towards_r, towards_q)
    width = np.where(backwards, turn - width, width)
    start = first % turn
    end = start + width
    samples, group = np.unique(flat, return_inverse=True)
    total = np.bincount(group, weights=width, minlength=len(samples))
    # Pieces: [start, min(end, 2 pi)], and [0, end - 2 pi] for a sector across angle 0; each end widened by the
    # tolerance; and one piece [-1, tolerance] per sample, the run's beginning at angle 0.
    wraps = np.flatnonzero(end > turn)
    tolerance = 1e-9
    piece_group = np.concatenate([group, group[wraps], np.arange(len(samples))])
    piece_start = np.concatenate([start, np.zeros(len(wraps)), np.full(len(samples), -1.0)])
    piece_end = np.concatenate([np.minimum(end, turn), end[wraps] - turn, np.zeros(len(samples))]) + tolerance
    # Events: +1 at a start, -1 at an end; at equal angles starts first, so that touching pieces join.
    event_group = np.concatenate([piece_group, piece_group])
    event_angle = np.concatenate([piece_start, piece_end])
    event_kind = np.concatenate([np.zeros(len(piece_start), np.int8), np.ones(len(piece_end), np.int8)])
    order = np.lexsort((event_kind, event_angle, event_group))
    event_group, event_angle = event_group[order], event_angle[order]
    step = np.where(event_kind[order] == 0, 1, -1)
    open_count = np.cumsum(step)  # every sample's events sum to 0: the count starts at 0 in each group
    last_of_group = np.ones(len(order), bool)
    last_of_group[:-1] = event_group[1:] != event_group[:-1]
    broken = np.zeros(len(samples), bool)
    broken[event_group[(open_count == 0) & ~last_of_group]] = True
    reach = np.full(len(samples), -np.inf)
    np.maximum.at(reach, piece_group, piece_end)
    covered = (total >= turn - tolerance) & ~broken & (reach >= turn)
    return np.asarray(samples[covered], np.int64)


def _opposite_sides(
    triangles: npt.NDArray[np.float64],
    flat: npt.NDArray[np.int64],
    primitive: npt.NDArray[np.int64],
    bits: npt.NDArray[np.int64],
) -> npt.NDArray[np.int64]:
    """The samples (flat indices) on a shared edge with triangles on its two sides: one row per (sample, edge
    through it), the edge's direction with its triangle's interior on the left (lab frame) rounded to 1e-9; two
    rows of one sample with opposite directions are triangles on opposite sides."""
    if not len(flat):
        return np.zeros(0, np.int64)
    k = np.log2(bits).astype(np.int64)
    corners = triangles[primitive]
    rows = np.arange(len(flat))
    a, b, c = corners[rows, k], corners[rows, (k + 1) % 3], corners[rows, (k + 2) % 3]
    side = np.sign(_cross(a, b, c))
    direction = (b - a) * side[:, None]
    norm = np.hypot(direction[:, 0], direction[:, 1])
    unit = np.rint(direction / np.where(norm > 0, norm, 1.0)[:, None] * 1e9).astype(np.int64)  # rint(-u) = -rint(u)
    # Each row's direction up to sign (the sign making it point right, or down when vertical) and that sign: two
    # rows of one sample with opposite directions share the first and differ in the second.
    forward = (unit[:, 0] > 0) | ((unit[:, 0] == 0) & (unit[:, 1] > 0))
    axis = np.where(forward[:, None], unit, -unit)
    order = np.lexsort((axis[:, 1], axis[:, 0], flat))
    key = np.column_stack([flat[order], axis[order]])
    new = np.concatenate([[True], any_of(key[1:] != key[:-1])])
    group = np.cumsum(new) - 1
    ahead = np.zeros(int(new.sum()), bool)
    behind = np.zeros(len(ahead), bool)
    ahead[group[forward[order]]] = True
    behind[group[~forward[order]]] = True
    found = np.zeros(len(flat), bool)
    found[order] = (ahead & behind)[group] | ~any_of(axis[order] != 0)  # no direction: its own opposite
    return np.asarray(flat[found], np.int64)


@functools.lru_cache(maxsize=16)
def _clipped_ties(oracle: GeometryOracle) -> npt.NDArray[np.bool_]:
    """Tie pixels of triangles that cross the viewport's border: GL's clipper cuts them there (Mesa's in float32,
    llvmpipe measured on triangles/off_image) and its new corners move the other edges by rounding, so a centre
    exactly on such an edge may fall either way (dEQP's verifier counts such pixels as weak)."""
    triangles = oracle.triangles
    low = np.array([-0.5, -0.5])
    high = np.array([oracle.width - 0.5, oracle.height - 0.5])
    with np.errstate(invalid="ignore"):
        crosses = any_of((triangles < low) | (triangles > high), (1, 2))
    crosses_border: npt.NDArray[np.bool_] = np.asarray(crosses, bool).reshape(-1)
    weak = np.zeros((oracle.height, oracle.width), bool)
    ties = oracle.tie_edges
    if len(ties):
        primitive = np.asarray(ties.primitive, np.int64)
        mine = primitive < len(crosses_border)
        hit = np.zeros(len(primitive), bool)
        hit[mine] = crosses_border[primitive[mine]]
        weak[np.asarray(ties.y)[hit], np.asarray(ties.x)[hit]] = True
    weak.setflags(write=False)
    return weak


def ids_by_colour(scene: Scene, frame: Frame) -> npt.NDArray[np.int32] | None:
    """A 2D scene of flat triangles in distinct colours tells its triangles apart by colour: the id of the triangle
    whose colour each pixel shows (-1 background, -2 no triangle's); None for any other scene."""
    if scene.is_3d or not scene.triangles or not all(t.flat for t in scene.triangles):
        return None
    colours = [tuple(t.colors[0]) for t in scene.triangles]
    if len(set(colours)) != len(colours) or tuple(scene.background) in colours:
        return None
    ids = np.full(frame.color.shape[:2], -2, np.int32)
    ids[np.all(frame.color == np.array(scene.background, np.uint8), axis=2)] = -1
    for index, colour in enumerate(colours):
        ids[np.all(frame.color == np.array(colour, np.uint8), axis=2)] = index
    return ids


def _tie_rule_by_owner(ids: npt.NDArray[np.int32], oracle: GeometryOracle, differ: npt.NDArray[np.bool_]) -> str:
    """Which rule's owner each tie pixel shows, where the two rules give it to different triangles."""
    got = ids[differ]
    gl, d3d = got == oracle.last_gl[differ], got == oracle.last_d3d[differ]
    if gl.all():
        return "gl"
    if d3d.all():
        return "d3d"
    return "mixed"


def _tie_rule(drawn: npt.NDArray[np.bool_], oracle: GeometryOracle, differ: npt.NDArray[np.bool_]) -> str:
    """Which legal rule the drawn ties follow, where the rules disagree."""
    if not differ.any():
        return "none"
    gl = oracle.covered_gl[differ] > 0
    got = drawn[differ]
    if np.array_equal(got, gl):
        return "gl"
    if np.array_equal(got, ~gl):
        return "d3d"
    if got.all():
        return "both"
    if not got.any():
        return "neither"
    return "mixed"


def _direction(shift: tuple[float, float]) -> str:
    dx, dy = shift
    parts = []
    if dy:
        parts.append("above" if dy < 0 else "below")
    if dx:
        parts.append("left" if dx < 0 else "right")
    return "half a pixel " + " and ".join(parts)


def _shift(
    oracle: GeometryOracle, drawn: npt.NDArray[np.bool_], certain: npt.NDArray[np.bool_]
) -> tuple[float, float] | None:
    """The half-pixel offset whose samples explain the drawn triangles' coverage far better than the centres."""
    triangles = oracle.triangles[oracle.judged[: oracle.triangle_count] & ~oracle.culled & ~oracle.degenerate]
    triangles = triangles[all_of(np.isfinite(triangles), (1, 2))]
    if len(triangles) == 0:
        return None
    region = certain & (oracle.line_cover == 0)  # lines are judged by their own rules
    inside0, tie0 = coverage_at(triangles, oracle.width, oracle.height, (0.0, 0.0))
    base = int(((drawn != inside0) & region & ~tie0).sum())
    if base < SHIFT_MIN_PIXELS:
        return None
    best: tuple[int, tuple[float, float]] | None = None
    for offset in SHIFTS:
        inside, tie = coverage_at(triangles, oracle.width, oracle.height, offset)
        mismatch = int(((drawn != inside) & region & ~tie).sum())
        if best is None or mismatch < best[0]:
            best = (mismatch, offset)
    assert best is not None
    return best[1] if best[0] <= SHIFT_RATIO * base else None


def coverage_at(
    triangles: npt.NDArray[np.float64], width: int, height: int, offset: tuple[float, float]
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """Whether the sample (x + dx, y + dy) of each pixel (lab frame: integer points are the centres) lies strictly
    inside some triangle [T, 3, 2], and whether it lies exactly on one's edge (either way under a rule). Float64
    edge functions: ties are exact for the integer and half-integer coordinates this is asked about."""
    inside = np.zeros(height * width, bool)
    tie = np.zeros(height * width, bool)
    dx, dy = offset
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    keep = area != 0
    triangles, area = triangles[keep], area[keep]
    low = np.floor(reduce_axes(np.minimum, triangles, 1) - np.array([dx, dy])).astype(np.int64)
    high = np.ceil(reduce_axes(np.maximum, triangles, 1) - np.array([dx, dy])).astype(np.int64)
    low = np.maximum(low, 0)
    high = np.minimum(high, np.array([width - 1, height - 1]))
    spans = np.maximum(high - low + 1, 0)
    size = reduce_axes(np.maximum, spans)
    visible = all_of(spans > 0)
    smaller = 0
    for side in (4, 16, 64):
        chosen = np.flatnonzero(visible & (size > smaller) & (size <= side))
        smaller = side
        step = max(1, (1 << 18) // (side * side))  # samples of one block: a few MB of arrays
        for start in range(0, len(chosen), step):
            index = chosen[start : start + step]
            _rasterize(triangles[index], area[index], low[index], np.array([side, side]), offset, width, inside, tie)
    for k in np.flatnonzero(visible & (size > smaller)):  # large triangles one at a time, over their own box
        _rasterize(triangles[k : k + 1], area[k : k + 1], low[k : k + 1], spans[k], offset, width, inside, tie)
    return inside.reshape(height, width), (tie & ~inside).reshape(height, width)


def _rasterize(
    triangles: npt.NDArray[np.float64],
    area: npt.NDArray[np.float64],
    low: npt.NDArray[np.int64],
    span: npt.NDArray[np.int64],
    offset: tuple[float, float],
    width: int,
    inside: npt.NDArray[np.bool_],
    tie: npt.NDArray[np.bool_],
) -> None:
    """Mark the samples of a block of triangles, each over a span[0] x span[1] box from its `low` corner."""
    height_limit = len(inside) // width
    gx, gy = np.meshgrid(np.arange(span[0]), np.arange(span[1]))
    xs = low[:, 0:1] + gx.reshape(1, -1)  # [N, K]
    ys = low[:, 1:2] + gy.reshape(1, -1)
    valid = (xs < width) & (ys < height_limit)
    px, py = xs + offset[0], ys + offset[1]
    sign = np.sign(area)[:, None]
    all_in = np.ones(xs.shape, bool)
    all_ok = np.ones(xs.shape, bool)
    for k in range(3):
        p, q = triangles[:, k], triangles[:, (k + 1) % 3]
        e = ((q[:, 0] - p[:, 0])[:, None] * (py - p[:, 1:2]) - (q[:, 1] - p[:, 1])[:, None] * (px - p[:, 0:1])) * sign
        all_in &= e > 0
        all_ok &= e >= 0
    flat = (ys * width + xs)[valid]
    inside[flat[all_in[valid]]] = True
    tie[flat[(all_ok & ~all_in)[valid]]] = True


def judge_geometry_any(
    scene: Scene,
    oracles: list[GeometryOracle],
    frame: Frame,
    *,
    background_ambiguous: npt.NDArray[np.bool_] | None = None,
) -> GeometryVerdict:
    """A candidate against every legal vertex model at once (the lab's vertices snapped to integer pixels, GL's
    exact ones): it passes when one model fits; otherwise the verdict of a model under which the coverage is the
    geometry sampled half a pixel off (a systematic mistake explains it better than any count: the lab's snapped
    vertices, moved by up to half a pixel, fit a shifted image with a few "crack" pixels), else of the model that
    fits best (fewest pixels in problems)."""
    verdicts = [judge_geometry(scene, o, frame, background_ambiguous=background_ambiguous) for o in oracles]
    passing = [v for v in verdicts if v.passed and v.judged]
    if passing:
        return passing[0]
    judged = [v for v in verdicts if v.judged]
    if not judged:
        return verdicts[0]
    shifted = [v for v in judged if v.shift is not None]
    return min(shifted or judged, key=lambda v: sum(p.pixels for p in v.problems))


def judge_lab_lines(scene: Scene, oracle: GeometryOracle, frame: Frame) -> list[Problem]:
    """The lab's rule for every segment (its part II): a Bresenham line, one pixel per step of its major axis,
    each within half a pixel of the ideal segment (a pixel exactly half-way either way), both endpoints drawn:
    max(|dx|, |dy|) + 1 pixels (36 for the lab's fig. 4 segment). A step whose pixels another primitive covers
    cannot be told apart and is not judged; nor is the part of a segment outside the image."""
    drawn = drawn_mask(frame, scene.background)
    triangles = (oracle.inside_count > 0) | (oracle.tie_count > 0)
    problems: list[Problem] = []
    for index in range(oracle.primitive_count - oracle.triangle_count):
        primitive = oracle.triangle_count + index
        if not oracle.judged[primitive]:
            continue
        ends = oracle.outlines[primitive, :2]
        if not np.isfinite(ends).all():
            continue
        start = (int(ends[0, 0]), int(ends[0, 1]))
        end = (int(ends[1, 0]), int(ends[1, 1]))
        problems += _lab_line(drawn, triangles, oracle.line_cover, start, end)
    return problems


def _lab_line(
    drawn: npt.NDArray[np.bool_],
    triangles: npt.NDArray[np.bool_],
    line_cover: npt.NDArray[np.int32],
    p0: tuple[int, int],
    p1: tuple[int, int],
) -> list[Problem]:
    """What a drawn mask lacks or adds against the Bresenham rule on one segment (see judge_lab_lines)."""
    height, width = drawn.shape
    others = triangles | (line_cover > 1)  # where this line's pixels cannot be told from another primitive's
    (x0, y0), (x1, y1) = p0, p1
    dx, dy = x1 - x0, y1 - y0
    length = max(abs(dx), abs(dy))
    x_major = abs(dx) >= abs(dy)
    segment = f"the line from {p0} to {p1}"

    def inside(x: int, y: int) -> bool:
        return bool(0 <= x < width and 0 <= y < height)

    missing: list[tuple[int, int]] = []
    doubled: list[tuple[int, int]] = []
    for step in range(length + 1):
        # The legal pixels of this step: the minor coordinate(s) within half a pixel of the ideal segment.
        if x_major:
            x = x0 + (step if dx >= 0 else -step)
            exact = y0 + (dy * (x - x0)) / dx if dx else y0
            options = [(x, y) for y in {int(np.floor(exact + 0.5)), int(np.ceil(exact - 0.5))}]
        else:
            y = y0 + (step if dy >= 0 else -step)
            exact = x0 + (dx * (y - y0)) / dy if dy else x0
            options = [(x, y) for x in {int(np.floor(exact + 0.5)), int(np.ceil(exact - 0.5))}]
        options = [p for p in options if inside(*p)]
        if not options or any(others[y, x] for x, y in options):
            continue
        hits = [p for p in options if drawn[p[1], p[0]]]
        if not hits:
            missing.append(options[0])
        elif len(hits) > 1:
            doubled.append(hits[0])
    problems: list[Problem] = []
    for end, word in ((p0, "first"), (p1, "last")):
        if end in missing:
            problems.append(
                Problem(
                    "line-endpoint",
                    1,
                    f"missing {word} pixel: {segment} lacks {end}; a Bresenham line draws both endpoints, "
                    f"max(|dx|, |dy|) + 1 = {length + 1} pixels",
                    [end],
                )
            )
    inner = [p for p in missing if p not in (p0, p1)]
    if inner:
        problems.append(
            Problem("line-gap", len(inner), f"gap: {segment} lacks {len(inner)} of its {length + 1} pixels", inner[:8])
        )
    if doubled:
        problems.append(
            Problem("line-thick", len(doubled), f"thick: {segment} draws two pixels at {len(doubled)} steps", doubled)
        )
    # One step past either end along the major axis: the line must stop at its endpoints.
    sx = 0 if not x_major else (1 if dx >= 0 else -1)
    sy = 0 if x_major else (1 if dy >= 0 else -1)
    for end, sign, word in ((p0, -1, "before its first"), (p1, 1, "past its last")):
        beyond = (end[0] + sign * sx, end[1] + sign * sy)
        foreign = triangles[beyond[1], beyond[0]] or line_cover[beyond[1], beyond[0]] > 0 if inside(*beyond) else True
        if length and not foreign and drawn[beyond[1], beyond[0]]:
            problems.append(
                Problem("line-overshoot", 1, f"overshoot: {segment} draws {beyond}, {word} pixel", [beyond])
            )
    return problems
