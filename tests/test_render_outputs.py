"""The renderer pays only for the outputs a caller asks for: outlines recorded on request, the picture the same
either way (issue 13, point 2)."""

from __future__ import annotations

import numpy as np
import pytest

from cpu_renderer import Camera, ImageDrawableZBuffer, RasterMode, RenderEngine
from cpu_renderer._core import RenderState
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import render_scene, render_scene_3d
from scenes import library_paths, load_scene

# A triangle inside the view and one crossing the near plane (clipped into a quadrilateral).
POSITIONS = np.array(
    [[-1.0, 0.5, 2.0], [1.0, 0.5, 2.0], [0.0, -0.8, 2.0], [-1.0, 0.6, 2.0], [1.0, 0.6, 2.0], [0.0, -0.2, -3.0]]
)
COLORS = np.full((6, 3), 200, np.uint8)
FACES = np.array([[0, 1, 2], [3, 4, 5]], np.int32)


def draw(raster: str, record: bool) -> tuple[RenderEngine, ImageDrawableZBuffer]:
    state = RenderState()
    state.raster = RasterMode.HALFSPACE if raster == "halfspace" else RasterMode.LAB
    image = ImageDrawableZBuffer(64)
    image.set_state(state)
    engine = RenderEngine(Camera(fov_y=90.0, near=0.5), state)
    engine.record_outlines = record
    engine.render_triangles(image, POSITIONS, COLORS, FACES)
    return engine, image


@pytest.mark.parametrize("raster", ["lab", "halfspace"])
def test_outlines_recorded_on_request_and_skipped_by_default(raster: str) -> None:
    assert not RenderEngine(Camera()).record_outlines  # a picture alone does not need them
    recorded, image = draw(raster, record=True)
    skipped, same = draw(raster, record=False)
    assert recorded.record_outlines and not skipped.record_outlines
    outlines = np.asarray(recorded.outlines)
    assert outlines.shape == (2, 9, 2) and np.isfinite(outlines).all()
    # The face inside the view keeps its three corners; the clipped one has more (GL's path also clips x and y at
    # the viewport: six here).
    corners = [len({tuple(p) for p in o.tolist()}) for o in outlines]
    assert corners == [3, 4 if raster == "lab" else 6]
    assert np.asarray(skipped.outlines).shape == (0, 9, 2)
    assert (image.pixels == same.pixels).all() and (image.primitive_ids == same.primitive_ids).all()
    assert np.array_equal(image.depth, same.depth)
    assert (image.primitive_ids == 0).sum() > 0 and (image.primitive_ids == 1).sum() > 0


@pytest.mark.parametrize("mode", sorted(MODES))
def test_picture_without_outlines_is_the_comparisons_picture(mode: str) -> None:
    scene = load_scene(next(p for p in library_paths(["projection"])))
    full = render_scene_3d(scene, MODES[mode])
    picture = render_scene(scene, MODES[mode])
    assert full.outlines.shape[1:] == (9, 2) and full.outlines.shape[0] >= len(scene.triangles_3d) > 0
    assert render_scene_3d(scene, MODES[mode], outlines=False).outlines.shape == (0, 9, 2)
    assert np.array_equal(full.frame.color, picture.color)
    assert np.array_equal(full.frame.primitive_id, picture.primitive_id)  # type: ignore[arg-type]
    assert full.frame.depth is not None and picture.depth is not None
    assert full.frame.depth.tobytes() == picture.depth.tobytes()
