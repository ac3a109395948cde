"""projection stage: the lab's camera and projection (question 7), look-at, and near-plane clipping."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from cpu_renderer import Camera, ImageDrawableZBuffer, Projection, RenderEngine


def test_projection_lab_project_divides_by_z() -> None:
    assert RenderEngine.project((2.0, -4.0, 2.0)) == [1.0, -2.0, 2.0]
    with pytest.raises(ValueError, match="z must be positive"):
        RenderEngine.project((1.0, 1.0, 0.0))


def test_projection_known_points_perspective_and_orthographic() -> None:
    camera = Camera(fov_y=90.0)  # f = H/2 / tan(45°) = H/2
    # The principal point is the centre of pixel (W/2, H/2): window (50.5, 40.5) on 100 x 80.
    assert camera.project((0.0, 0.0, 5.0), 100, 80) == pytest.approx((50.5, 40.5, 5.0))
    assert camera.project((1.0, -0.5, 2.0), 100, 80) == pytest.approx((50.5 + 40 * 0.5, 40.5 - 40 * 0.25, 2.0))
    ortho = Camera(projection=Projection.ORTHOGRAPHIC, height=4.0)
    assert ortho.project((1.0, 1.0, 7.0), 100, 80) == pytest.approx((50.5 + 20.0, 40.5 + 20.0, 7.0))


def test_projection_look_at_frame_is_the_labs() -> None:
    camera = Camera.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    assert camera.forward == pytest.approx((0, 0, -1)) and camera.right == pytest.approx((1, 0, 0))
    assert camera.down == pytest.approx((0, -1, 0))  # world up is image up
    assert camera.to_view((1.0, 2.0, 0.0)) == pytest.approx((1.0, -2.0, 3.0))
    with pytest.raises(ValueError, match="parallel"):
        Camera.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="near"):
        Camera(near=0.0)


def test_projection_near_plane_clipping_never_divides_by_small_z() -> None:
    # One vertex behind the camera: the visible part is a quadrilateral, filled under the one primitive id.
    image = ImageDrawableZBuffer(64)
    engine = RenderEngine(Camera(fov_y=90.0, near=0.5))
    engine.record_outlines = True
    positions = np.array([[-1.0, 0.5, 2.0], [1.0, 0.5, 2.0], [0.0, -0.2, -3.0]])
    colors = np.full((3, 3), 200, np.uint8)
    engine.render_triangles(image, positions, colors, np.array([[0, 1, 2]], np.int32))
    drawn = image.primitive_ids == 0
    # Nothing nearer than the near plane but the Bresenham edge pixels just outside it, whose depth the
    # interpolation extends by at most a pixel's gradient.
    assert drawn.sum() > 0 and np.all(image.depth[drawn] >= 0.45)
    outline = engine.outlines[0]
    assert np.isfinite(outline).all()
    assert len({tuple(p) for p in outline.tolist()}) == 4  # the triangle clipped by one plane has 4 vertices
    assert math.isfinite(float(image.depth[drawn].max()))


def test_projection_far_and_behind_are_not_drawn() -> None:
    image = ImageDrawableZBuffer(16)
    engine = RenderEngine(Camera(near=1.0, far=10.0))
    engine.record_outlines = True
    positions = np.array([[-1.0, -1.0, -2.0], [1.0, -1.0, -2.0], [0.0, 1.0, -2.0]])  # behind the camera
    positions = np.vstack([positions, positions * [1, 1, -10]])  # beyond the far plane
    engine.render_triangles(image, positions, np.zeros((6, 3), np.uint8), np.array([[0, 1, 2], [3, 4, 5]], np.int32))
    assert (image.primitive_ids >= 0).sum() == 0 and np.isnan(engine.outlines).all()


def test_projection_clipping_changes_which_pixels_are_drawn_never_their_values() -> None:
    # A tilted triangle with per-vertex colours, drawn with a far plane that cuts it and with one that does not:
    # wherever both draw, colour and depth are the same (the lab's screen-space interpolation over the whole
    # triangle, as GL's noperspective varyings).
    positions = np.array([[-1.0, 0.8, 2.0], [1.0, 0.8, 2.0], [0.0, 0.8, 30.0]])
    colors = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255]], np.uint8)
    frames = []
    for far in (100.0, 8.0):
        image = ImageDrawableZBuffer(80)
        RenderEngine(Camera(fov_y=60.0, near=0.5, far=far)).render_triangles(
            image, positions, colors, np.array([[0, 1, 2]], np.int32)
        )
        frames.append((image.pixels.copy(), image.depth.copy(), image.primitive_ids.copy()))
    (full_rgb, full_z, full_id), (cut_rgb, cut_z, cut_id) = frames
    both = (full_id == 0) & (cut_id == 0)
    assert (cut_id == 0).sum() < (full_id == 0).sum() and both.sum() > 100
    # Equal up to rounding: the values at each new vertex are computed at its integer pixel.
    assert np.abs(full_rgb[both].astype(int) - cut_rgb[both]).max() <= 1
    assert np.abs(full_z[both] - cut_z[both]).max() <= 1e-5 * full_z[both].max()


@pytest.mark.gl
def test_projection_clipping_where_two_ends_share_x_over_w(moderngl_renderer: Any) -> None:
    # Found by the property tests: clipped at the viewport's right and bottom, an edge whose ends have equal
    # x/w made Mesa's noperspective varyings 0/0 (NaN), so GL's depth test dropped nearly all the triangle.
    # The reference now interpolates noperspective values from the original triangle, and so does the CPU.
    from crosscheck.knobs import MODES
    from crosscheck.renderers.cpu import render_scene
    from scenes.model import CameraSpec, Scene, Triangle3D

    triangle = Triangle3D(((1.0, 0.0, 1.0), (0.0, 0.0, 2.0), (0.0, 1.0, 1.0)), ((0, 0, 0),) * 3, True)
    scene = Scene(name="x/w", stage="projection", size=(40, 40), triangles_3d=(triangle,),
                  camera=CameraSpec(fov_y=60.0, near=0.5))  # fmt: skip
    for knobs in (MODES["lab"], MODES["gl-exact"]):
        cpu, gl = render_scene(scene, knobs), moderngl_renderer.render(scene, knobs)
        assert (gl.primitive_id == 0).sum() > 350 and np.isfinite(gl.depth[gl.primitive_id == 0]).all()
        assert (cpu.primitive_id == 0).sum() > 350
    assert np.array_equal(cpu.primitive_id, gl.primitive_id)  # gl-exact
