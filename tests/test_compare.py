"""The comparison on hand-made frame pairs with known answers: classes, metrics and tolerance verdicts."""

from __future__ import annotations

import numpy as np
import pytest

from crosscheck.frame import Frame
from reports.compare import CLASSES, compare, ssim
from scenes.model import Line2D, Scene, Tolerance, Triangle2D

WHITE = (255, 255, 255)
SQUARE = Scene(
    name="square",
    stage="triangles",
    size=(12, 12),
    triangles=(Triangle2D(((2, 2), (9, 2), (2, 9)), ((255, 0, 0),) * 3, True),),
)


def frame_of(scene: Scene) -> Frame:
    from crosscheck.renderers.cpu import render_scene

    frame = render_scene(scene)
    return Frame(np.array(frame.color), None, np.array(frame.primitive_id))


def classes_of(a: Frame, b: Frame, scene: Scene = SQUARE, model: str = "edge", lsb: int = 0) -> dict[str, int]:
    return compare(a, b, "ref", scene, Tolerance(model, lsb)).classes


def test_compare_identical_frames() -> None:
    a = frame_of(SQUARE)
    result = compare(a, frame_of(SQUARE), "ref", SQUARE, Tolerance("exact"))
    assert result.differing == 0 and result.passed and result.psnr is None and result.ssim == pytest.approx(1.0)
    assert result.verdict_reason == "exact: identical"


def test_compare_one_pixel_off_on_an_edge_is_edge() -> None:
    a, b = frame_of(SQUARE), frame_of(SQUARE)
    b.color[5, 5] = WHITE  # on the hypotenuse x + y = 11... (5, 5) is 0.7 px from it
    b.primitive_id[5, 5] = -1
    assert classes_of(a, b) == dict.fromkeys(CLASSES, 0) | {"edge": 1}
    assert compare(a, b, "ref", SQUARE, Tolerance("edge")).passed
    assert not compare(a, b, "ref", SQUARE, Tolerance("exact")).passed


def test_compare_interior_colour_is_shading_and_missing_is_coverage() -> None:
    a, b = frame_of(SQUARE), frame_of(SQUARE)
    b.color[4, 4] = (250, 0, 0)  # interior, same primitive, another colour
    assert classes_of(a, b) == dict.fromkeys(CLASSES, 0) | {"shading": 1}
    assert compare(a, b, "ref", SQUARE, Tolerance("lsb", 5)).passed
    assert not compare(a, b, "ref", SQUARE, Tolerance("lsb", 4)).passed
    assert not compare(a, b, "ref", SQUARE, Tolerance("edge", 0)).passed
    b.color[4, 4] = WHITE
    b.primitive_id[4, 4] = -1  # a hole 2 px inside: coverage, not excused by `edge`
    result = compare(a, b, "ref", SQUARE, Tolerance("edge", 0))
    assert result.classes["coverage"] == 1 and not result.passed
    assert "1 pixels beyond ±0 away from edges" in result.verdict_reason


def test_compare_line_endpoint_class() -> None:
    scene = Scene(name="l", stage="lines", size=(20, 20), lines=(Line2D((2, 2), (15, 9), ((0, 0, 0),) * 2),))
    a, b = frame_of(scene), frame_of(scene)
    b.color[9, 15] = WHITE
    b.primitive_id[9, 15] = -1
    assert classes_of(a, b, scene) == dict.fromkeys(CLASSES, 0) | {"endpoint": 1}


def test_compare_unreported_primitive_ids_are_inferred_from_colour() -> None:
    a, b = frame_of(SQUARE), frame_of(SQUARE)
    b.color[5, 5] = WHITE
    candidate = Frame(b.color)  # an external program: no primitive ids
    assert compare(candidate, a, "ref", SQUARE, Tolerance("edge")).classes["edge"] == 1


def test_compare_deviation_model_accepts_a_shift_by_one_pixel() -> None:
    a = frame_of(SQUARE)
    shifted = Frame(np.ascontiguousarray(np.roll(a.color, 1, axis=1)), None, np.roll(a.primitive_id, 1, axis=1))
    assert compare(a, shifted, "ref", SQUARE, Tolerance("deviation")).passed
    far = Frame(np.ascontiguousarray(np.roll(a.color, 3, axis=1)), None, np.roll(a.primitive_id, 3, axis=1))
    assert not compare(a, far, "ref", SQUARE, Tolerance("deviation")).passed


def test_compare_metrics_known_values() -> None:
    a, b = frame_of(SQUARE), frame_of(SQUARE)
    b.color[4, 4] = (245, 0, 0)
    result = compare(a, b, "ref", SQUARE, Tolerance("lsb", 10))
    assert result.differing == 1 and result.share == pytest.approx(1 / 144) and result.max_error == 10
    assert result.mean_error == pytest.approx(10 / (144 * 3))
    assert result.psnr == pytest.approx(10 * np.log10(255**2 / (100 / 432)))


@pytest.mark.parametrize("side", [1, 2, 3, 4, 6, 7, 50])
def test_compare_ssim_never_fails_on_small_images(side: int) -> None:
    a = np.zeros((side, side + 1, 3), np.uint8)
    value, full = ssim(a, a.copy())
    if side < 3:
        assert value is None and full is None
    else:
        assert value == pytest.approx(1.0) and full is not None and full.shape == (side, side + 1)


@pytest.mark.parametrize(
    ("height", "width", "spots"), [(40, 50, [(3, 4)]), (120, 90, [(60, 20), (70, 80)]), (9, 9, [(8, 0)])]
)
def test_compare_ssim_is_scikit_images_though_computed_only_around_the_differences(
    height: int, width: int, spots: list[tuple[int, int]]
) -> None:
    """SSIM is computed only in a box around the differing pixels (elsewhere exactly 1): its map is scikit-image's
    over the whole image, and its value within float32's rounding of it."""
    from skimage.metrics import structural_similarity

    rng = np.random.default_rng(5)
    a = rng.integers(0, 256, (height, width, 3)).astype(np.uint8)
    b = a.copy()
    for y, x in spots:
        b[y, x] = 255 - b[y, x]
    value, full = ssim(a, b)
    win = min(7, min(height, width) if min(height, width) % 2 else min(height, width) - 1)
    expected_value, expected = structural_similarity(
        a.astype(np.float32), b.astype(np.float32), data_range=255, channel_axis=-1, win_size=win, full=True
    )
    assert full is not None and value is not None
    assert np.abs(full - np.asarray(expected, np.float64).mean(axis=2)).max() <= 1e-6
    assert value == pytest.approx(float(expected_value), abs=1e-6) and value < 1.0


def test_compare_rejects_mismatched_shapes() -> None:
    a = frame_of(SQUARE)
    with pytest.raises(ValueError, match="image shapes differ"):
        compare(a, Frame(np.zeros((5, 5, 3), np.uint8)), "ref", SQUARE, Tolerance("exact"))


def test_compare_every_tolerance_model_has_its_judge() -> None:
    from reports.judge import JUDGES
    from scenes.model import TOLERANCE_MODELS

    assert set(JUDGES) == set(TOLERANCE_MODELS)


@pytest.mark.parametrize("name", ["floor_perspective", "floor_affine", "elephant_planar"])
def test_texel_ties_of_an_external_candidate_come_from_the_geometry_texture(name: str) -> None:
    """A candidate that reports no texture coordinates gets the texel-boundary pixels of the scene's own geometry:
    its (u, v) per pixel (float64, perspective-correct where the scene says) agrees with the coordinates the CPU
    renderer sampled in gl-exact mode to float32's rounding wherever both show the same triangle (a few centres
    within 1/256 pixel of an edge fall to its neighbour under llvmpipe's snapping), and the boundary pixels are
    nearly the same ones."""
    from crosscheck.knobs import MODES
    from crosscheck.renderers.cpu import render_scene
    from reports.classify import geometry_texcoords, texel_ties
    from reports.geometry_judge import oracle_for
    from scenes.loader import load_scene

    scene = load_scene(f"scenes/texture/{name}.toml")
    cpu = render_scene(scene, MODES["gl-exact"])
    assert cpu.texcoords is not None
    oracle = oracle_for(scene, "none")
    uv = geometry_texcoords(scene, oracle)
    assert uv is not None
    both = np.isfinite(uv).all(axis=2) & np.isfinite(cpu.texcoords).all(axis=2)
    both &= np.asarray(cpu.primitive_id) == oracle.front
    assert both.sum() > 0.99 * np.isfinite(cpu.texcoords).all(axis=2).sum()
    assert np.abs(uv[both] - cpu.texcoords[both]).max() < 1e-5
    external = Frame(np.array(cpu.color), None, None)  # what a candidate gives: colours only
    from_geometry = texel_ties(external, scene, oracle)
    from_cpu = texel_ties(cpu, scene)
    assert from_geometry is not None and from_cpu is not None
    assert texel_ties(external, scene) is None  # no coordinates and no oracle: nothing to excuse
    assert int((from_geometry ^ from_cpu)[both].sum()) <= max(2, int(from_cpu.sum()) // 20)


def _collinear_scene() -> Scene:
    """Face 0 has no area on screen (three corners on row 10); face 1 is an ordinary triangle below it."""
    from scenes.model import CameraSpec, Triangle3D

    grey = ((128, 128, 128),) * 3
    return Scene(
        name="collinear", stage="zbuffer", size=(20, 20),
        triangles_3d=(
            Triangle3D(((-5.0, 0.0, 5.0), (0.0, 0.0, 5.0), (5.0, 0.0, 5.0)), grey, True),
            Triangle3D(((-5.0, 2.0, 5.0), (5.0, 2.0, 5.0), (0.0, 8.0, 5.0)), grey, True),
        ),
        camera=CameraSpec(projection="orthographic", height=20.0),
    )  # fmt: skip


def _frames(offset_on: tuple[int, int]) -> tuple[Frame, Frame]:
    """The reference draws face 0 on row 10 and face 1 at (10, 14); the candidate the same, but farther and
    lighter at the pixel `offset_on` (row, column)."""
    color = np.full((20, 20, 3), 255, np.uint8)
    ids = np.full((20, 20), -1, np.int32)
    depth = np.full((20, 20), np.inf, np.float32)
    for (row, column), face in [((10, c), 0) for c in range(5, 16)] + [((14, 10), 1)]:
        color[row, column], ids[row, column], depth[row, column] = 128, face, 5.0
    reference = Frame(color.copy(), depth.copy(), ids.copy())
    color[offset_on], depth[offset_on] = 168, 5.5
    return Frame(color, depth, ids), reference


def test_a_face_of_no_area_is_not_depth_compared() -> None:
    # Interpolation over no area is undefined (softpipe extrapolates depth by 0.2% on collinear faces).
    from reports.geometry_oracle import GeometryOracle

    scene = _collinear_scene()
    oracle = GeometryOracle.from_scene(scene, "none")
    assert oracle.degenerate.tolist() == [True, False]
    candidate, reference = _frames((10, 9))
    result = compare(candidate, reference, "ref", scene, Tolerance("edge", 40), oracle=oracle)
    assert result.depth is not None and result.depth.passed and result.depth.compared == 1  # face 1 alone
    candidate, reference = _frames((14, 10))  # the same error on the face with an area fails
    result = compare(candidate, reference, "ref", scene, Tolerance("edge", 40), oracle=oracle)
    assert result.depth is not None and not result.depth.passed and not result.passed


def test_a_face_of_no_area_is_all_edge_under_the_edge_model_and_kept_under_coverage() -> None:
    from reports.geometry_oracle import GeometryOracle

    scene = _collinear_scene()
    oracle = GeometryOracle.from_scene(scene, "none")
    candidate, reference = _frames((10, 9))
    result = compare(candidate, reference, "ref", scene, Tolerance("edge", 1), oracle=oracle)
    assert result.classes["edge"] == 1 and result.classes["shading"] == 0 and result.passed
    result = compare(candidate, reference, "ref", scene, Tolerance("coverage", 1), oracle=oracle)
    assert result.classes["shading"] == 1 and not result.passed  # gl-exact reproduces llvmpipe's values there
    candidate, reference = _frames((14, 10))  # a face with an area: its colours are judged
    result = compare(candidate, reference, "ref", scene, Tolerance("edge", 1), oracle=oracle)
    assert result.classes["shading"] == 1 and not result.passed
