"""The renderer pays only for the outputs a caller asks for: outlines recorded on request, the picture the same
either way (issue 13, point 2)."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from cpu_renderer import Camera, ImageDrawableZBuffer, RasterMode, RenderEngine
from cpu_renderer._core import RenderState
from crosscheck.knobs import MODES, RenderKnobs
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


@pytest.mark.parametrize(
    "knobs",
    [MODES["fast"], MODES["gl-exact"], replace(MODES["fast"], interpolation="perspective", depth="window_z"),
     replace(MODES["gl-exact"], interpolation="barycentric", depth="window_z")],
    ids=["fast", "gl-exact", "fast-perspective-window-z", "gl-exact-barycentric-window-z"],
)  # fmt: skip
def test_the_users_picture_is_the_comparisons_on_the_library(knobs: RenderKnobs) -> None:
    # A picture alone (no outlines) of faces that need no clipping is drawn without a record, its fill chosen once
    # per draw; the comparison's (outlines recorded) face by face. The same pixels, depth and ids, on 1 and 2
    # threads, on every 3D scene of the library.
    scenes = [s for s in map(load_scene, library_paths()) if s.is_3d]
    assert len(scenes) >= 20
    for scene in scenes:
        compared = render_scene_3d(scene, knobs).frame
        for threads in (1, 2):
            picture = render_scene(scene, knobs, threads=threads)
            assert np.array_equal(compared.color, picture.color), (scene.id, threads)
            assert np.array_equal(compared.primitive_id, picture.primitive_id), (scene.id, threads)  # type: ignore[arg-type]
            assert compared.depth is not None and picture.depth is not None
            assert compared.depth.tobytes() == picture.depth.tobytes(), (scene.id, threads)


def _lit_sphere(count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from scenes.meshes import sphere

    vertices, faces, _ = sphere((count, count // 2))
    normals = vertices * np.linspace(0.5, 2.0, len(vertices))[:, None]  # of every length: normalised or not
    normals[::17] = 0.0  # and some zero (ambient only)
    normals[5::29] = (np.inf, 0.0, 0.0)  # and a few not finite (NaN shading: black)
    normals[7::31] = np.nan
    positions = vertices * 1.3 + np.array([0.4, -0.2, 2.2])  # partly outside the view and the near plane
    return positions, normals, faces, np.full((len(vertices), 3), (200, 90, 30), np.uint8)


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
@pytest.mark.parametrize(
    ("depth", "shading", "unit_normals", "saturate", "threads"),
    [("view_z", "vertex", True, True, 1), ("window_z", "vertex", False, False, 2),
     ("window_z", "fragment", True, True, 1), ("view_z", "fragment", False, True, 2)],
)  # fmt: skip
def test_shared_vertices_draw_as_each_face_drawn_on_its_own(
    projection: str, depth: str, shading: str, unit_normals: bool, saturate: bool, threads: int
) -> None:
    # GL's path shades a mesh's shared vertices once and keeps only what its faces read (the clip-space records of a
    # draw without extra varyings hold colour and depth alone); a mesh with face colours has each face's corners
    # shaded and clipped on their own instead. With every face coloured as its vertices, the two must draw the same
    # picture bit for bit: lit or not, either depth, per vertex or fragment, on 1 or 2 threads, clipped or not. The
    # shared vertices are shaded two at a time in SIMD lanes, the faces' corners one at a time: an even and an odd
    # count of vertices (762, 781) has the last one shaded on its own too.
    from cpu_renderer._core import DepthMode, LightParameters, Projection, ShadingMode, ShadingParameters

    light = LightParameters((-2.0, -3.0, -1.0), (255, 230, 200))
    shadings = (ShadingParameters(0.2, 0.9, 400.0, 3.0, unit_normals=unit_normals, saturate=saturate), None)
    for count, sha in itertools.product((40, 41), shadings):
        positions, normals, faces, colors = _lit_sphere(count)
        pictures = []
        for face_colors in (None, np.full((len(faces), 3), (200, 90, 30), np.uint8)):
            state = RenderState()
            state.raster = RasterMode.HALFSPACE
            state.depth_mode = DepthMode.WINDOW_Z if depth == "window_z" else DepthMode.VIEW_Z
            state.shading = ShadingMode.PER_FRAGMENT if shading == "fragment" else ShadingMode.PER_VERTEX
            kind = Projection.ORTHOGRAPHIC if projection == "orthographic" else Projection.PERSPECTIVE
            engine = RenderEngine(Camera(projection=kind, fov_y=70.0, height=3.0, near=1.5), state)
            engine.threads = threads
            image = ImageDrawableZBuffer(96, 80)
            image.set_state(state)
            lit = {"normals": normals, "shading": sha, "light": light} if sha is not None else {}
            engine.render_triangles(image, positions, colors, faces, face_colors=face_colors, **lit)
            pictures.append((image.pixels.copy(), image.depth.copy(), image.primitive_ids.copy()))
        (a, b) = pictures
        assert (a[2] >= 0).sum() > 2000 and (sha is None or len(np.unique(a[0].reshape(-1, 3), axis=0)) > 50)
        assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
