"""The judge is pinned: every tolerance number and reason is held by a table (tests/data/tolerance_table.json),
and each number is shown tight by an image pair just beyond it that fails; renderers broken on purpose (no depth
test, the depth test reversed) fail the 3D library scenes against moderngl. Loosening the judge fails here.

Ids carry the stage (`zbuffer/interpenetrating`), so `pytest -k zbuffer` selects by stage."""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

import cpu_renderer._core as core
from cpu_renderer._core import ImageDrawableZBuffer, LightParameters, RenderEngine, ShadingParameters, TextureArithmetic
from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, MODES, cpp_value
from crosscheck.renderers import cpu
from crosscheck.renderers.cpu import render_scene
from reports import classify as classify_module
from reports import tolerance as tolerance_module
from reports.compare import SILHOUETTE_TOLERANCE, Comparison, Primitives, compare, texel_ties
from reports.geometry_judge import oracle_for
from reports.tolerance import tolerance_for
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry
from scenes.model import Scene, Tolerance, Triangle2D

TABLE = json.loads((Path(__file__).parent / "data" / "tolerance_table.json").read_text(encoding="utf-8"))
LIBRARY = {f"{p.parent.name}/{p.stem}": p for p in library_paths()}
WHITE = (255, 255, 255)


@functools.cache
def scene_of(key: str) -> Scene:
    return load_scene(LIBRARY[key])


def pinned(entry: dict[str, Any]) -> Tolerance:
    return Tolerance(entry["model"], entry["lsb"], entry["reason"], entry["depth"])


def copy_frame(frame: Frame) -> Frame:
    def same(a: Any) -> Any:
        return None if a is None else np.array(a)

    return Frame(np.array(frame.color), same(frame.depth), same(frame.primitive_id), {}, same(frame.texcoords))


# --- 1. The table: every model's numbers and reasons --------------------------------------------------------------


@pytest.mark.parametrize("stage", list(TABLE["STAGE_DEFAULTS"]))
def test_pinned_stage_default(stage: str) -> None:
    assert tolerance_module.STAGE_DEFAULTS[stage] == pinned(TABLE["STAGE_DEFAULTS"][stage])


@pytest.mark.parametrize("stage", list(TABLE["HALFSPACE_DEFAULTS"]))
def test_pinned_halfspace_default(stage: str) -> None:
    assert tolerance_module.HALFSPACE_DEFAULTS[stage] == pinned(TABLE["HALFSPACE_DEFAULTS"][stage])


def test_pinned_tables_have_no_unpinned_entry() -> None:
    assert set(tolerance_module.STAGE_DEFAULTS) == set(TABLE["STAGE_DEFAULTS"])
    assert set(tolerance_module.HALFSPACE_DEFAULTS) == set(TABLE["HALFSPACE_DEFAULTS"])


def test_pinned_single_models() -> None:
    assert pinned(TABLE["HALFSPACE_DEFAULT"]) == tolerance_module.HALFSPACE_DEFAULT
    assert pinned(TABLE["ORACLE_TOLERANCE"]) == tolerance_module.ORACLE_TOLERANCE
    assert pinned(TABLE["SILHOUETTE_TOLERANCE"]) == SILHOUETTE_TOLERANCE


def test_pinned_numbers() -> None:
    numbers = TABLE["numbers"]
    current = {
        "DEPTH_RELATIVE_TOLERANCE": tolerance_module.DEPTH_RELATIVE_TOLERANCE,
        "HALFSPACE_DEPTH_TOLERANCE": tolerance_module.HALFSPACE_DEPTH_TOLERANCE,
        "EDGE_DISTANCE": classify_module.EDGE_DISTANCE,
        "SILHOUETTE_EDGE_DISTANCE": classify_module.SILHOUETTE_EDGE_DISTANCE,
        "TEXEL_TIE_DISTANCE": classify_module.TEXEL_TIE_DISTANCE,
        "TEXEL_TIE_UNITS": classify_module.TEXEL_TIE_UNITS,
        "SAMPLE_POSITION_SLACK": classify_module.SAMPLE_POSITION_SLACK,
        "FOOTPRINT_LIMIT": classify_module.FOOTPRINT_LIMIT,
    }
    assert current == numbers


@pytest.mark.parametrize("key", list(LIBRARY))
def test_pinned_scene_tolerance(key: str) -> None:
    """Every library scene's own [tolerance] is in the table, and a scene without one takes its stage's."""
    scene = scene_of(key)
    override = TABLE["scene_overrides"].get(key)
    assert scene.tolerance == (None if override is None else pinned(override))
    expected = pinned(override) if override else tolerance_module.STAGE_DEFAULTS[scene.stage]
    assert tolerance_for(scene) == expected
    if scene.stage != "lines":  # gl-exact: the half-space table, keeping the scene's own depth
        halfspace = tolerance_for(scene, MODES["gl-exact"])
        base = tolerance_module.HALFSPACE_DEFAULTS.get(scene.stage, tolerance_module.HALFSPACE_DEFAULT)
        depth = tolerance_module.HALFSPACE_DEPTH_TOLERANCE if override is None else override["depth"]
        depth = tolerance_module.HALFSPACE_DEPTH_TOLERANCE if depth is None else depth
        assert (halfspace.model, halfspace.lsb, halfspace.depth) == (base.model, base.lsb, depth)


# --- 1. Each number tight: just beyond it fails --------------------------------------------------------------------


@functools.cache
def drawing(key: str, mode: str = "lab") -> tuple[Frame, Primitives]:
    """The CPU renderer's frame of a library scene in a mode, and the scene's primitives (both read-only)."""
    scene, knobs = scene_of(key), MODES[mode]
    return render_scene(scene, knobs), Primitives.from_scene(scene, knobs)


def uniform_window(frame: Frame, radius: int) -> npt.NDArray[np.bool_]:
    """Pixels whose (2 radius + 1)^2 window is drawn by one primitive in one colour."""
    ids = frame.primitive_id
    assert ids is not None
    height, width = ids.shape
    ok = ids >= 0
    ids_pad = np.pad(ids, radius, constant_values=-1)
    colour_pad = np.pad(frame.color.astype(np.int16), ((radius, radius), (radius, radius), (0, 0)), constant_values=-1)
    for dy in range(2 * radius + 1):
        for dx in range(2 * radius + 1):
            ok &= ids_pad[dy : dy + height, dx : dx + width] == ids
            ok &= (colour_pad[dy : dy + height, dx : dx + width] == frame.color).all(axis=2)
    return ok


def interior_pixel(frame: Frame, scene: Scene, primitives: Primitives, margin: float = 3.0) -> tuple[int, int]:
    """A drawn pixel (y, x) in a flat 5x5 window of one primitive, farther than `margin` from that primitive's
    edges and not on a texel boundary: nothing excuses a change there but the model's LSB."""
    ids = frame.primitive_id
    assert ids is not None
    ok = uniform_window(frame, 2)
    ties = texel_ties(frame, scene)
    if ties is not None:
        ok &= ~ties
    if not ok.any():  # a gradient everywhere (interpolation) or a line: same primitive in a 5x5 window
        ok = (ids >= 0) & np.all([np.roll(ids, s, axis=a) == ids for s in (-2, 2) for a in (0, 1)], axis=0)
    if not ok.any():  # one-pixel lines
        ok = ids >= 0
    ys, xs = np.nonzero(ok)
    points = np.stack([xs, ys], axis=1).astype(np.float64)
    distance = primitives.edge_distance(points, ids[ys, xs].astype(np.int64))
    far = distance > margin
    if not far.any():  # small primitives (a mesh's facets): the farthest there is
        far = distance == distance.max()
    ys, xs = ys[far], xs[far]
    centre = np.array([ys.mean(), xs.mean()])
    best = int(np.argmin((ys - centre[0]) ** 2 + (xs - centre[1]) ** 2))
    return int(ys[best]), int(xs[best])


def shifted(frame: Frame, y: int, x: int, by: int) -> Frame:
    """A copy with one channel of one pixel moved by `by` LSB (up where it can, else down)."""
    out = copy_frame(frame)
    value = int(out.color[y, x, 0])
    out.color[y, x, 0] = value + by if value + by <= 255 else value - by
    return out


def judged(candidate: Frame, key: str, mode: str = "lab", tolerance: Tolerance | None = None) -> Comparison:
    scene = scene_of(key)
    reference, primitives = drawing(key, mode)
    chosen = tolerance if tolerance is not None else tolerance_for(scene, MODES[mode])
    return compare(candidate, reference, "reference", scene, chosen, primitives)


# (scene, mode, the table entry whose LSB it shows tight): one scene of each stage, the gl-exact models, and every
# scene with its own [tolerance].
LSB_CASES: list[tuple[str, str, tuple[str, ...]]] = [
    ("lines/axis_and_diagonal", "lab", ("STAGE_DEFAULTS", "lines")),
    ("triangles/lab_flat", "lab", ("STAGE_DEFAULTS", "triangles")),
    ("interpolation/lab_rgb_barycentric", "lab", ("STAGE_DEFAULTS", "interpolation")),
    ("zbuffer/interpenetrating", "lab", ("STAGE_DEFAULTS", "zbuffer")),
    ("projection/perspective_cube", "lab", ("STAGE_DEFAULTS", "projection")),
    ("shading/coloured_light_triangle", "lab", ("STAGE_DEFAULTS", "shading")),
    ("mesh/procedural_torus_cube", "lab", ("STAGE_DEFAULTS", "mesh")),
    ("programmable/posterize_triangle", "lab", ("STAGE_DEFAULTS", "programmable")),
    ("texture/quad_nearest_ppm", "lab", ("STAGE_DEFAULTS", "texture")),
    ("extremes/light_at_vertex", "lab", ("STAGE_DEFAULTS", "extremes")),
    ("triangles/lab_flat", "gl-exact", ("HALFSPACE_DEFAULTS", "triangles")),
    ("programmable/posterize_triangle", "gl-exact", ("HALFSPACE_DEFAULTS", "programmable")),
    ("texture/quad_nearest_ppm", "gl-exact", ("HALFSPACE_DEFAULTS", "texture")),
    ("interpolation/lab_rgb_barycentric", "gl-exact", ("HALFSPACE_DEFAULT",)),
    ("zbuffer/interpenetrating", "gl-exact", ("HALFSPACE_DEFAULT",)),
    *((key, "lab", ("scene_overrides", key)) for key in TABLE["scene_overrides"]),
]


def table_entry(path: tuple[str, ...]) -> dict[str, Any]:
    entry: Any = TABLE
    for part in path:
        entry = entry[part]
    return dict(entry)


@pytest.mark.parametrize(("key", "mode", "entry"), LSB_CASES, ids=[f"{k}-{m}" for k, m, _ in LSB_CASES])
def test_lsb_is_tight(key: str, mode: str, entry: tuple[str, ...]) -> None:
    """One pixel of the same primitive, far from every edge, off by the pinned LSB passes; by one more, fails."""
    lsb = table_entry(entry)["lsb"]
    reference, primitives = drawing(key, mode)
    y, x = interior_pixel(reference, scene_of(key), primitives)
    assert judged(shifted(reference, y, x, lsb), key, mode).passed
    beyond = judged(shifted(reference, y, x, lsb + 1), key, mode)
    assert not beyond.passed and beyond.classes["shading"] == 1


def test_lsb_oracle_is_exact() -> None:
    key = "programmable/step_triangles"
    reference, primitives = drawing(key)
    y, x = interior_pixel(reference, scene_of(key), primitives)
    tolerance = tolerance_module.ORACLE_TOLERANCE
    assert judged(shifted(reference, y, x, 0), key, tolerance=tolerance).passed
    assert not judged(shifted(reference, y, x, 1), key, tolerance=tolerance).passed


def depth_shifted(frame: Frame, y: int, x: int, relative: float) -> Frame:
    out = copy_frame(frame)
    assert out.depth is not None
    z = float(out.depth[y, x])
    out.depth[y, x] = np.float32(z + relative * max(abs(z), 1.0))
    return out


# (scene, mode, the pinned depth tolerance it shows tight).
DEPTH_CASES: list[tuple[str, str, float]] = [
    ("zbuffer/interpenetrating", "lab", TABLE["numbers"]["DEPTH_RELATIVE_TOLERANCE"]),
    ("mesh/procedural_torus_cube", "lab", TABLE["numbers"]["DEPTH_RELATIVE_TOLERANCE"]),
    ("zbuffer/interpenetrating", "gl-exact", TABLE["numbers"]["HALFSPACE_DEPTH_TOLERANCE"]),
    *((key, "lab", entry["depth"]) for key, entry in TABLE["scene_overrides"].items() if entry["depth"] is not None),
]


@pytest.mark.parametrize(("key", "mode", "allowed"), DEPTH_CASES, ids=[f"{k}-{m}" for k, m, _ in DEPTH_CASES])
def test_depth_tolerance_is_tight(key: str, mode: str, allowed: float) -> None:
    """Colours identical; one interior pixel's depth off by half the pinned tolerance passes, by twice fails:
    a failed depth check fails the verdict on its own."""
    reference, primitives = drawing(key, mode)
    y, x = interior_pixel(reference, scene_of(key), primitives)
    assert judged(depth_shifted(reference, y, x, 0.5 * allowed), key, mode).passed
    beyond = judged(depth_shifted(reference, y, x, 2.0 * allowed), key, mode)
    assert beyond.differing == 0 and not beyond.passed
    assert beyond.depth is not None and not beyond.depth.passed


@pytest.mark.parametrize("key", ["zbuffer/interpenetrating", "mesh/procedural_torus_cube", "shading/lab_fig10_diffuse"])
def test_depth_error_of_1e3_fails_a_3d_scene(key: str) -> None:
    reference, primitives = drawing(key)
    y, x = interior_pixel(reference, scene_of(key), primitives)
    assert not judged(depth_shifted(reference, y, x, 1e-3), key).passed


# The lab's triangle in a 40x40 image: legs on x = 2 and y = 2, hypotenuse x + y = 32; a hole at a pixel centre
# at a known distance from the nearest edge (and farther than 8 px from the others).
RIGHT_TRIANGLE = Scene(
    name="right triangle",
    stage="triangles",
    size=(40, 40),
    triangles=(Triangle2D(((2, 2), (30, 2), (2, 30)), ((200, 40, 40),) * 3, True),),
)
HOLES = {  # (x, y): distance to the nearest edge
    (15, 3): 1.0,
    (15, 16): math.sqrt(0.5),
    (15, 15): math.sqrt(2.0),
    (15, 14): math.sqrt(4.5),
    (15, 4): 2.0,
}


def hole_at(x: int, y: int) -> tuple[Frame, Frame]:
    reference = render_scene(RIGHT_TRIANGLE)
    assert reference.primitive_id is not None and reference.primitive_id[y, x] == 0
    candidate = copy_frame(reference)
    assert candidate.primitive_id is not None
    candidate.color[y, x] = WHITE
    candidate.primitive_id[y, x] = -1
    return candidate, reference


@pytest.mark.parametrize(
    ("model", "distance"),
    [("edge", TABLE["numbers"]["EDGE_DISTANCE"]), ("silhouette", TABLE["numbers"]["SILHOUETTE_EDGE_DISTANCE"])],
)
@pytest.mark.parametrize(("x", "y"), list(HOLES), ids=[f"d{d:.2f}" for d in HOLES.values()])
def test_edge_distance_is_tight(model: str, distance: float, x: int, y: int) -> None:
    """A hole in the triangle is excused as an edge pixel within the pinned distance of its edge, and is coverage
    (a failure) beyond it."""
    candidate, reference = hole_at(x, y)
    tolerance = SILHOUETTE_TOLERANCE if model == "silhouette" else tolerance_for(RIGHT_TRIANGLE)
    result = compare(candidate, reference, "reference", RIGHT_TRIANGLE, tolerance)
    within = HOLES[(x, y)] <= distance
    assert result.passed == within
    assert {name: count for name, count in result.classes.items() if count} == {"edge" if within else "coverage": 1}


def test_texel_tie_distance_is_tight() -> None:
    """A nearest texel within the pinned distance of a texel boundary is a tie; twice as far is not; and with a
    texel coordinate this large, the tie widens by the pinned float32 units."""
    key = "texture/quad_nearest_ppm"
    scene = scene_of(key)
    reference, _ = drawing(key)
    assert reference.texcoords is not None and scene.texture is not None
    from scenes.textures import texture_pixels

    width = texture_pixels(scene.texture).shape[1]
    y, x = np.argwhere(np.isfinite(reference.texcoords[..., 0]))[0]
    frame = copy_frame(reference)
    assert frame.texcoords is not None
    frame.texcoords[...] = np.nan

    def tie_at(u_texels: float, extent: float | None = None) -> bool:
        frame.texcoords[y, x] = (u_texels / width, 0.5 / width)  # v in the middle of a texel
        if extent is not None:
            frame.texcoords[0, 0] = (extent / width, 0.5 / width)
        ties = texel_ties(frame, scene)
        assert ties is not None
        return bool(ties[y, x])

    distance = TABLE["numbers"]["TEXEL_TIE_DISTANCE"]
    assert tie_at(7.0 + 0.5 * distance) and not tie_at(7.0 + 2.0 * distance)
    extent = 2.0**16  # units x extent x 2^-24 = 0.0156 texel at 4 units: far above the floor distance
    wide = TABLE["numbers"]["TEXEL_TIE_UNITS"] * extent * 2.0**-24
    assert tie_at(7.0 + 0.5 * wide, extent) and not tie_at(7.0 + 2.0 * wide, extent)


def _sampled_off_centre(offset: float) -> tuple[Frame, Frame, Scene, list[tuple[int, int]]]:
    """texture/uv_outside_repeat in gl-exact, and a copy whose quad's top row is sampled `offset` px above each
    centre (where v crosses GL_REPEAT's seam: rows 0 and 299 of chelsea differ by up to 150 LSB), computed here
    from the quad's own corners: the top-row pixels that then differ beyond the stage's 2 LSB."""
    key = "texture/uv_outside_repeat"
    scene = scene_of(key)
    frame, _ = drawing(key, "gl-exact")
    from reports.geometry_oracle import to_view, window_positions
    from scenes.textures import texture_pixels

    assert scene.texture is not None
    corners = np.array([[-1.0, -1.0, 2.2], [1.0, 1.0, 2.2]])  # the quad's top-left (uv -1, 2) and bottom-right
    (left, top), (right, bottom) = window_positions(to_view(corners, scene.camera), scene.camera, 150, 150)
    texels = texture_pixels(scene.texture)[::-1].astype(np.float64)  # v = 0 at the image's bottom
    height, width = texels.shape[:2]
    moved = copy_frame(frame)
    row = int(np.ceil(top - 0.5))  # the first row whose centre is inside the quad
    changed = []
    for x in range(int(np.ceil(left - 0.5)), int(np.floor(right - 0.5)) + 1):
        u = -1.0 + 3.0 * (x + 0.5 - left) / (right - left)
        v = 2.0 - 3.0 * (row + 0.5 - offset - top) / (bottom - top)
        tx, ty = u * width - 0.5, v * height - 0.5
        i, j = int(np.floor(tx)), int(np.floor(ty))
        fx, fy = tx - i, ty - j
        texel = [[texels[(j + b) % height, (i + a) % width] for a in (0, 1)] for b in (0, 1)]
        upper = (1 - fx) * texel[0][0] + fx * texel[0][1]
        value = (1 - fy) * upper + fy * ((1 - fx) * texel[1][0] + fx * texel[1][1])
        moved.color[row, x] = np.round(value).astype(np.uint8)
        if np.abs(moved.color[row, x].astype(int) - frame.color[row, x]).max() > 2:
            changed.append((row, x))
    return frame, moved, scene, changed


def test_sample_position_slack_excuses_a_driver_sampling_near_the_centre() -> None:
    """softpipe samples the quad's top row of texture/uv_outside_repeat as at its edge, 0.047 px above the centres:
    a driver with its own subpixel grid may (SAMPLE_POSITION_SLACK), llvmpipe's exact model may not, and a texel
    sampled a pixel off is no sampling freedom."""
    frame, moved, scene, changed = _sampled_off_centre(0.047)
    assert len(changed) >= 5  # softpipe showed 5 such pixels beyond 2 LSB
    oracle = oracle_for(scene, "none")
    conformance = tolerance_for(scene, None)
    free = compare(frame, moved, "driver", scene, conformance, oracle=oracle, sample_position_free=True)
    assert free.passed, free.verdict_reason
    assert f"{len(changed)} bilinear texels within the texture's variation" in free.verdict_reason
    assert not compare(frame, moved, "driver", scene, conformance, oracle=oracle).passed
    _, far, _, moved_far = _sampled_off_centre(1.0)  # a whole pixel above: outside the slack's footprint
    assert moved_far
    verdict = compare(frame, far, "driver", scene, conformance, oracle=oracle, sample_position_free=True)
    assert not verdict.passed, verdict.verdict_reason


def test_sample_position_span_grows_with_the_slack() -> None:
    """The bound is the slack's: four times the slack gives a wider footprint (a larger span) somewhere and a
    smaller one nowhere, and every pixel of the quad has a finite span at the pinned slack (its footprint stays
    within FOOTPRINT_LIMIT texels)."""
    scene = scene_of("texture/uv_outside_repeat")
    oracle = oracle_for(scene, "none")
    span = classify_module.texture_position_span(scene, oracle, np.ones((150, 150), bool))
    wide = classify_module.texture_position_span(scene, oracle, np.ones((150, 150), bool), 4 * 2.0**-4)
    assert span is not None and wide is not None
    inside = oracle.front >= 0
    assert (span[inside] <= wide[inside]).all() and (span[inside] < wide[inside]).any()
    assert np.isfinite(span[inside]).all()


def test_texel_tie_excuses_only_a_tie() -> None:
    """Through the comparison: a pixel off by far more than the LSB is excused on a texel boundary only."""
    key = "texture/quad_nearest_ppm"
    reference, primitives = drawing(key)
    y, x = interior_pixel(reference, scene_of(key), primitives)
    candidate = shifted(reference, y, x, 100)
    assert candidate.texcoords is not None
    assert not judged(candidate, key).passed
    from scenes.textures import texture_pixels

    texture = scene_of(key).texture
    assert texture is not None
    size = texture_pixels(texture).shape[1]
    u, v = candidate.texcoords[y, x]
    candidate.texcoords[y, x] = (np.round(u * size) / size, v)  # u on a texel boundary
    assert judged(candidate, key).passed


# --- 3. Another primitive far from every edge is never excused -----------------------------------------------------


def swapped_block(key: str, mode: str = "lab") -> Frame:
    """A copy of the CPU frame with a 3x3 block deep inside one primitive given another primitive's id, a colour of
    that primitive's and (3D) a depth behind: far from both primitives' edges."""
    scene = scene_of(key)
    reference, primitives = drawing(key, mode)
    ids, colors = reference.primitive_id, reference.color.astype(np.int16)
    assert ids is not None
    y, x = interior_pixel(reference, scene, primitives, margin=4.0)
    own = int(ids[y, x])
    point = np.array([[x, y]], np.float64)
    others = [p for p in np.unique(ids) if p >= 0 and p != own]
    far = [p for p in others if primitives.edge_distance(point, np.array([p], np.int64))[0] > 4.0]
    assert far, f"{key}: no other primitive far from ({x}, {y})"
    window = colors[y - 2 : y + 3, x - 2 : x + 3].reshape(-1, 3)

    def distinct(p: int) -> tuple[int, npt.NDArray[np.int16]]:
        mine = np.unique(colors[ids == p], axis=0)
        gap = np.abs(mine[:, None, :] - window[None, :, :]).max(axis=2).min(axis=1)
        return int(gap.max()), mine[int(gap.argmax())]

    gap, colour = max((distinct(p) for p in far), key=lambda item: item[0])
    other = next(p for p in far if distinct(p)[0] == gap)
    assert gap > 10
    candidate = copy_frame(reference)
    assert candidate.primitive_id is not None
    block = np.s_[y - 1 : y + 2, x - 1 : x + 2]
    candidate.color[block] = colour.astype(np.uint8)
    candidate.primitive_id[block] = other
    if candidate.depth is not None:
        candidate.depth[block] *= np.float32(1.5)
    return candidate


PRIMITIVE_CASES = [
    ("triangles/shared_edge", "lab"),
    ("zbuffer/lab_fig8_three_triangles", "lab"),
    ("zbuffer/interpenetrating", "gl-exact"),
    ("texture/quad_nearest_ppm", "lab"),
    ("programmable/cartoon_sphere", "lab"),
    ("mesh/procedural_torus_cube", "lab"),
]
MODELS = ("edge", "coverage", "band", "texel")


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize(("key", "mode"), PRIMITIVE_CASES, ids=[f"{k}-{m}" for k, m in PRIMITIVE_CASES])
def test_other_primitive_far_from_edges_fails(key: str, mode: str, model: str) -> None:
    candidate = swapped_block(key, mode)
    result = judged(candidate, key, mode, Tolerance(model, 2))
    assert not result.passed, result.verdict_reason
    expected = "depth_order" if scene_of(key).needs_depth else "coverage"
    assert result.classes[expected] >= 1 and result.classes["shading"] == 0


@pytest.mark.parametrize(("key", "mode"), PRIMITIVE_CASES, ids=[f"{k}-{m}" for k, m in PRIMITIVE_CASES])
def test_other_primitive_far_from_edges_fails_the_scene_tolerance(key: str, mode: str) -> None:
    assert not judged(swapped_block(key, mode), key, mode).passed


# --- 2. Renderers without a depth test, or with it reversed, fail the 3D scenes against moderngl -----------------

# The depth test each broken renderer applies: whether a fragment (depth new, primitive i_new) replaces what the
# pixel holds (old, i_old). "less" is the lab's own (0 < z < zbuffer, the first of equal depths kept).
DepthTest = Callable[[npt.NDArray[np.float32], npt.NDArray[np.float32]], npt.NDArray[np.bool_]]
DEPTH_TESTS: dict[str, DepthTest] = {
    "less": lambda new, old: np.asarray(new < old),
    "none": lambda new, old: np.ones(new.shape, bool),
    "greater": lambda new, old: np.asarray(new > old),
}


@functools.cache
def composited(key: str, test: str) -> Frame:
    """The CPU renderer's frame of a 3D scene drawn primitive by primitive, each alone (its own depth buffer), and
    composited in draw order by `test`: ids, colour, depth and texel coordinates all from the fragment that wins.
    With "less" it is the CPU renderer's own frame (checked below)."""
    scene, knobs = scene_of(key), DEFAULT_KNOBS
    geometry = scene_geometry(scene)
    image = ImageDrawableZBuffer(scene.width, scene.height)
    image.fill(scene.background)
    image.set_single_precision(knobs.scalar == "float")
    cpu.set_program(image, scene)
    image.set_texture(cpu.scene_texture(scene), TextureArithmetic.EXACT)
    depth_model = cpp_value("depth", knobs.depth, core), cpp_value("depth_format", knobs.depth_format, core)
    image.set_depth_model(*depth_model, scene.camera.far)
    camera, options = cpu.make_camera(scene.camera), cpu.render_state(scene, knobs)
    lit: dict[str, Any] = {}
    if scene.lighting is not None:
        light = scene.lighting
        lit = {
            "shading": ShadingParameters(light.ambient, light.diffuse, light.specular, light.exponent),
            "light": LightParameters(light.light_position, light.light_color),
        }
    depth, ids, color, uv = image.depth, image.primitive_ids, image.pixels, image.texcoords
    out_color, out_depth, out_ids = color.copy(), depth.copy(), ids.copy()
    out_uv = None if uv is None else np.array(uv)
    wins = DEPTH_TESTS[test]
    one = np.array([[0, 1, 2]], np.int32)

    def draw(primitive: Callable[[Any], None]) -> None:
        first = image.next_primitive_id
        engine = RenderEngine(camera, options)
        engine.record_outlines = True
        primitive(engine)
        outline = engine.outlines[0]
        outline = outline[np.isfinite(outline).all(axis=1)]
        if len(outline) == 0:
            return
        x0, y0 = np.maximum(np.floor(outline.min(axis=0)).astype(int) - 2, 0)
        x1, y1 = np.ceil(outline.max(axis=0)).astype(int) + 3
        box = np.s_[y0:y1, x0:x1]
        win = (ids[box] == first) & ((out_ids[box] == -1) | wins(depth[box], out_depth[box]))
        out_color[box][win], out_depth[box][win], out_ids[box][win] = color[box][win], depth[box][win], first
        if out_uv is not None and uv is not None:
            out_uv[box][win] = uv[box][win]
        depth[box] = np.inf  # the next primitive finds an empty depth buffer

    for face in geometry.faces:
        arrays = {"uvs": None if geometry.uvs is None else np.ascontiguousarray(geometry.uvs[face])}
        if lit:
            arrays["normals"] = np.ascontiguousarray(geometry.normals[face])
        positions, colours = np.ascontiguousarray(geometry.positions[face]), np.ascontiguousarray(geometry.colors[face])
        draw(lambda e, p=positions, c=colours, a=arrays: e.render_triangles(image, p, c, one, **a, **lit))
    for k in range(len(geometry.line_positions)):
        segment = np.s_[k : k + 1]
        draw(lambda e, s=segment: e.render_lines(image, geometry.line_positions[s], geometry.line_colors[s]))
    return Frame(out_color, out_depth, out_ids, {}, out_uv)


# The 3D scenes of more than MAX_FACES faces are not composited here (a face at a time: seconds each); the
# mesh stage's cow and elephant stand for them.
MAX_FACES = 6000
TOO_LARGE = {"mesh/cgal_armadillo", "mesh/cgal_camel", "mesh/cgal_chinesedragon", "extremes/subpixel_mesh"}
SCENES_3D = [key for key in LIBRARY if scene_of(key).is_3d and key not in TOO_LARGE]

# Scenes where the broken depth test decides no pixel differently (drawn back to front, a single triangle, or
# primitives that meet only at shared edges): nothing tells such a renderer from a correct one.
UNDECIDED = {
    "none": {
        "projection/far_plane_clipping", "shading/coloured_light_triangle", "programmable/posterize_triangle",
        "texture/floor_affine", "texture/floor_perspective", "texture/quad_bilinear_png", "texture/quad_nearest_ppm",
        "texture/uv_outside_clamp", "texture/uv_outside_repeat", "extremes/far_distances",
        "extremes/huge_screen_coordinates", "extremes/light_at_vertex", "extremes/long_lines",
        "extremes/near_plane_limits", "extremes/slivers_and_subpixel",
    },
    "greater": {
        "projection/far_plane_clipping", "shading/coloured_light_triangle", "programmable/posterize_triangle",
        "texture/floor_affine", "texture/floor_perspective", "texture/quad_bilinear_png", "texture/quad_nearest_ppm",
        "texture/uv_outside_clamp", "texture/uv_outside_repeat", "extremes/huge_screen_coordinates",
        "extremes/light_at_vertex", "extremes/near_plane_limits", "extremes/slivers_and_subpixel",
    },
}  # fmt: skip

# Scenes where the judge as it stands lets a broken depth test through (strict xfail: when the judge learns to
# catch them, the mark must go): none. A pixel where another primitive won is a depth-order pixel (not excused as
# an edge) where the reference shows the triangle the geometry says is nearest and strictly contains the centre,
# or a line at one of its Bresenham pixels (the reversed long lines, which cross nothing nearer), while the
# candidate shows a surface at least 1e-3 farther (colours alike or not: the ambient sphere's back facets over its
# front ones are one flat colour, caught by ids and depth).
MISSED: dict[str, dict[str, str]] = {"none": {}, "greater": {}}


def broken_cases(test: str) -> list[Any]:
    cases = []
    for key in SCENES_3D:
        why = MISSED[test].get(key)
        marks = [pytest.mark.xfail(strict=True, reason=f"judge too weak: {why}")] if why else []
        cases.append(pytest.param(key, marks=marks, id=key))
    return cases


def decided_differently(key: str, test: str) -> bool:
    """Whether the broken depth test shows, at some pixel, another primitive at another depth (1e-3 relative)."""
    ours, broken = drawing(key)[0], composited(key, test)
    assert ours.primitive_id is not None and broken.primitive_id is not None
    assert ours.depth is not None and broken.depth is not None
    both = (ours.primitive_id != broken.primitive_id) & (ours.primitive_id >= 0) & (broken.primitive_id >= 0)
    gap = np.abs(broken.depth[both].astype(np.float64) - ours.depth[both]) / np.abs(ours.depth[both])
    return bool((gap > 1e-3).any())


@pytest.mark.parametrize("key", [k for k in SCENES_3D if k.startswith(("zbuffer/", "mesh/procedural"))])
def test_composite_with_the_depth_test_is_the_cpu_frame(key: str) -> None:
    """The broken renderers are built faithfully: composited by the lab's own test, the frame is the CPU's."""
    ours, composite = drawing(key)[0], composited(key, "less")
    assert np.array_equal(ours.color, composite.color)
    assert np.array_equal(ours.primitive_id, composite.primitive_id)  # type: ignore[arg-type]
    assert np.array_equal(ours.depth, composite.depth)  # type: ignore[arg-type]


def check_broken_renderer(key: str, test: str, moderngl_renderer: Any) -> None:
    scene = scene_of(key)
    assert len(scene_geometry(scene).faces) <= MAX_FACES
    if not decided_differently(key, test):
        assert key in UNDECIDED[test], f"{key}: the depth test decides nothing here; list it in UNDECIDED"
        pytest.skip("the broken depth test decides no pixel differently here")
    assert key not in UNDECIDED[test], f"{key}: the depth test decides pixels here; take it off UNDECIDED"
    reference = moderngl_renderer.render(scene)
    oracle = oracle_for(scene, "lab")  # as the run judges the lab's mode
    result = compare(
        composited(key, test), reference, "moderngl", scene, tolerance_for(scene), drawing(key)[1], oracle=oracle
    )
    assert not result.passed, result.verdict_reason


@pytest.mark.gl
@pytest.mark.parametrize("key", broken_cases("none"))
def test_renderer_without_depth_test_fails_against_moderngl(key: str, moderngl_renderer: Any) -> None:
    check_broken_renderer(key, "none", moderngl_renderer)


@pytest.mark.gl
@pytest.mark.parametrize("key", broken_cases("greater"))
def test_renderer_with_depth_test_reversed_fails_against_moderngl(key: str, moderngl_renderer: Any) -> None:
    check_broken_renderer(key, "greater", moderngl_renderer)


def test_every_3d_scene_is_composited_or_too_large() -> None:
    for key in TOO_LARGE:
        assert len(scene_geometry(scene_of(key)).faces) > MAX_FACES, key
    assert set(SCENES_3D) | TOO_LARGE == {k for k in LIBRARY if scene_of(k).is_3d}
    for test in ("none", "greater"):
        assert UNDECIDED[test] <= set(SCENES_3D) and set(MISSED[test]) <= set(SCENES_3D)
        assert not UNDECIDED[test] & set(MISSED[test])
