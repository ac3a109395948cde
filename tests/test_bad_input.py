"""extremes stage, bad input: arrays of the wrong dtype, shape or layout and non-finite values through the Python
API each give one exception naming the argument, the vertex or the face; nothing crashes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cpu_renderer as cr
from scenes import SceneError, load_scene

XY = np.array([[[1, 1], [8, 2], [4, 7]]], np.int32)
RGB = np.zeros((1, 3, 3), np.uint8)


@pytest.mark.parametrize(
    ("xy", "rgb", "message"),
    [
        (XY.astype(np.float64), RGB, r"xy: ndarray\[dtype=int32, shape=\(\*, 3, 2\)"),
        (XY.astype(np.int64), RGB, r"xy: ndarray\[dtype=int32"),
        (np.zeros((1, 3, 3), np.int32), RGB, r"xy: ndarray\[dtype=int32, shape=\(\*, 3, 2\)"),
        (np.ascontiguousarray(np.repeat(XY, 2, axis=2))[:, :, ::2], RGB, r"order='C'"),
        (XY, RGB.astype(np.float32), r"colors: ndarray\[dtype=uint8, shape=\(\*, 3, 3\)"),
    ],
    ids=["float64", "int64", "wrong-shape", "strided", "colour-dtype"],
)
def test_extremes_api_rejects_wrong_arrays_naming_the_argument(xy: np.ndarray, rgb: np.ndarray, message: str) -> None:
    image = cr.ImageDrawable(10)
    with pytest.raises(TypeError, match=message):
        image.triangles(xy, rgb, cr.TriangleFill.FLAT)


def test_extremes_api_batch_sizes_must_match() -> None:
    with pytest.raises(ValueError, match="triangles: 1 primitives but 2 colour sets"):
        cr.ImageDrawable(10).triangles(XY, np.zeros((2, 3, 3), np.uint8), cr.TriangleFill.FLAT)


def engine_draw(positions: np.ndarray, faces: np.ndarray, colors: np.ndarray | None = None) -> None:
    image = cr.ImageDrawableZBuffer(16)
    colors = np.zeros((len(positions), 3), np.uint8) if colors is None else colors
    cr.RenderEngine(cr.Camera()).render_triangles(image, positions, colors, faces)


def test_extremes_api_non_finite_and_out_of_range_name_the_vertex_and_face() -> None:
    good = np.array([[0.0, 0.0, 2.0], [1.0, 0.0, 2.0], [0.0, 1.0, 2.0]])
    for bad in (np.nan, np.inf, -np.inf):
        positions = good.copy()
        positions[1, 2] = bad
        with pytest.raises(ValueError, match="vertex 1: coordinates must be finite"):
            engine_draw(positions, np.array([[0, 1, 2]], np.int32))
    with pytest.raises(ValueError, match=r"face 0: vertex index 5 out of range 0..2"):
        engine_draw(good, np.array([[0, 1, 5]], np.int32))
    with pytest.raises(ValueError, match="colors: expected one colour per vertex"):
        engine_draw(good, np.array([[0, 1, 2]], np.int32), np.zeros((2, 3), np.uint8))
    with pytest.raises(TypeError, match=r"faces: ndarray\[dtype=int32"):
        engine_draw(good, np.array([[0, 1, 2]], np.int64))


def test_extremes_api_bad_camera_and_shading_values() -> None:
    with pytest.raises(ValueError, match=r"camera\.fov_y must be in"):
        cr.Camera(fov_y=180.0)
    with pytest.raises(ValueError, match=r"camera\.far must be finite and greater than near"):
        cr.Camera(near=1.0, far=float("nan"))
    with pytest.raises(ValueError, match="shading parameters must be finite"):
        cr.ShadingParameters(0.2, float("inf"), 0.0, 1.0)
    with pytest.raises(ValueError, match=r"subpixel_bits must be in 0\.\.16"):
        cr.RenderOptions(subpixel_bits=40)


@pytest.mark.parametrize("size", ["[1000000, 10]", "[0, 10]", "[10, -1]"])
def test_extremes_scene_sizes_out_of_range(tmp_path: Path, size: str) -> None:
    path = tmp_path / "s.toml"
    path.write_text(f'[scene]\nname = "t"\nstage = "lines"\nsize = {size}\n[[lines]]\nfrom = [0, 0]\nto = [1, 1]\n'
                    'color = [0, 0, 0]\n')  # fmt: skip
    with pytest.raises(SceneError, match=r"s.toml: scene.size\[\d\]: expected an integer in 1..16384"):
        load_scene(path)
