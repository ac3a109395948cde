"""Threads (issue 13, point 4): the rasterizers fill bands of rows (half-space) or columns (the lab's scanline) on
several threads, each band's triangles in draw order, so every picture is the same for any number of threads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cpu_renderer import Camera, ImageDrawableZBuffer, RasterMode, RenderEngine
from cpu_renderer._core import RenderState
from crosscheck.frame import Frame
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import CpuRenderer, render_scene
from scenes import library_paths, load_scene

LIBRARY_3D = [path for path in library_paths() if load_scene(path).is_3d]


def planes(frame: Frame) -> dict[str, bytes]:
    """Every output of a frame, as bytes (depth and uv compared bit for bit, NaN included)."""
    out = {"color": frame.color.tobytes()}
    for name in ("depth", "primitive_id", "texcoords"):
        value = getattr(frame, name)
        if value is not None:
            out[name] = np.ascontiguousarray(value).tobytes()
    return out


@pytest.mark.parametrize("mode", sorted(MODES))
@pytest.mark.parametrize("path", LIBRARY_3D, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_library_scene_is_the_same_on_1_2_and_3_threads(path: Path, mode: str) -> None:
    scene = load_scene(path)
    one, two, three = (planes(render_scene(scene, MODES[mode], threads=n)) for n in (1, 2, 3))
    assert one == two == three
    assert one == planes(CpuRenderer(threads=3).render(scene, knobs=MODES[mode]))


def engine_and_image(
    raster: RasterMode, threads: int, width: int, height: int
) -> tuple[RenderEngine, ImageDrawableZBuffer]:
    """An engine on `threads` threads with the default knobs but `raster`, and an image to draw into."""
    state = RenderState()
    state.raster = raster
    image = ImageDrawableZBuffer(width, height)
    image.set_state(state)
    engine = RenderEngine(Camera(fov_y=90.0), state)
    engine.threads = threads
    return engine, image


@pytest.mark.parametrize("raster", [RasterMode.LAB, RasterMode.HALFSPACE])
def test_bands_meet_inside_triangles(raster: RasterMode) -> None:
    # One large triangle and a nearer one overlapping it, both crossing many 16-pixel bands of rows and columns:
    # every band draws its part, whichever thread has it, so the pictures agree pixel for pixel.
    positions = np.array(
        [[-2.0, -2.0, 4.0], [2.0, -1.5, 4.0], [0.0, 2.0, 4.0], [-1.0, 1.0, 3.0], [1.5, 0.5, 3.0], [0.0, -1.5, 3.0]]
    )
    colors = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [250, 250, 0], [0, 250, 250], [250, 0, 250]], np.uint8)
    faces = np.array([[0, 1, 2], [3, 4, 5]], np.int32)
    pictures = []
    for threads in (1, 2, 3, 7):
        engine, image = engine_and_image(raster, threads, 97, 61)
        engine.render_triangles(image, positions, colors, faces)
        pictures.append((image.pixels.copy(), image.primitive_ids.copy(), image.depth.copy()))
    first = pictures[0]
    rows, columns = np.nonzero(first[1] >= 0)
    assert (first[1] == 0).sum() > 150 and (first[1] == 1).sum() > 150
    assert np.ptp(rows) > 16 and np.ptp(columns) > 16  # over two bands or more either way
    for other in pictures[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(first, other, strict=True))


def test_thread_count_is_checked() -> None:
    engine = RenderEngine(Camera())
    assert engine.threads == 1  # by default; 0 is every core
    engine.threads = 0
    assert engine.threads == 0
    engine.threads = 2
    assert engine.threads == 2
    with pytest.raises(ValueError, match="threads must be 0"):
        engine.threads = -1
    with pytest.raises(ValueError, match="threads must be 0"):
        CpuRenderer(threads=-2)


@pytest.mark.parametrize("raster", [RasterMode.LAB, RasterMode.HALFSPACE])
def test_the_vertex_stage_on_threads_names_the_first_bad_vertex(raster: RasterMode) -> None:
    # The vertices are shaded in contiguous runs, one per thread (runs of 4096 or more): a non-finite vertex in
    # each run fails the draw, naming the first, as one thread does, and nothing is drawn.
    count = 3 * 4096
    rng = np.random.default_rng(5)
    positions = np.column_stack([rng.uniform(-1, 1, count), rng.uniform(-1, 1, count), np.full(count, 4.0)])
    positions[[700, 5000, 9000], 2] = np.nan
    colors = np.full((count, 3), 200, np.uint8)
    faces = np.arange(count, dtype=np.int32).reshape(-1, 3)
    for threads in (1, 2, 3):
        engine, image = engine_and_image(raster, threads, 64, 64)
        with pytest.raises(ValueError, match=r"^vertex 700: coordinates must be finite"):
            engine.render_triangles(image, positions, colors, faces)
        assert (image.primitive_ids == -1).all()


@pytest.mark.parametrize("raster", [RasterMode.LAB, RasterMode.HALFSPACE])
@pytest.mark.parametrize("bad_index", [-1, 400, 2**31 - 1])
def test_a_face_out_of_range_draws_the_faces_before_it_then_names_it(raster: RasterMode, bad_index: int) -> None:
    # Each thread finds the bad face on its own walk (the half-space bands check every face as they go): whatever
    # the number of threads, the faces before it are drawn, it is named, and the image is the one a draw of the
    # faces before it gives, with the failing face's id taken, as face by face (outlines recorded).
    rng = np.random.default_rng(11)
    count = 300
    positions = np.column_stack([rng.uniform(-3, 3, count), rng.uniform(-3, 3, count), rng.uniform(3.0, 5.0, count)])
    colors = rng.integers(0, 256, (count, 3), dtype=np.uint8)
    faces = rng.integers(0, count, (count, 3), dtype=np.int32)
    bad = 150
    faces[bad, 1] = bad_index
    faces[bad + 20, 0] = -7  # a later bad face is never reached
    first, _ = engine_and_image(raster, 1, 96, 80)
    expected = ImageDrawableZBuffer(96, 80)
    expected.set_state(first.state)
    first.render_triangles(expected, positions, colors, faces[:bad])
    pictures = []
    for threads, record in ((1, False), (2, False), (3, False), (2, True)):
        engine, image = engine_and_image(raster, threads, 96, 80)
        engine.record_outlines = record
        with pytest.raises(ValueError, match=rf"^face {bad}: vertex index {bad_index} out of range 0..{count - 1}$"):
            engine.render_triangles(image, positions, colors, faces)
        pictures.append((image.pixels.tobytes(), image.depth.tobytes(), image.primitive_ids.tobytes()))
        # The next primitive drawn (a triangle in front of the mesh) takes the id after the failing face's.
        near = np.array([[-1.0, -1.0, 1.5], [1.0, -1.0, 1.5], [0.0, 1.0, 1.5]])
        engine.render_triangles(image, near, colors[:3], np.array([[0, 1, 2]], np.int32))
        assert image.primitive_ids.max() == bad + 1
    assert (expected.primitive_ids >= 0).sum() > 1000
    assert all(
        p == (expected.pixels.tobytes(), expected.depth.tobytes(), expected.primitive_ids.tobytes()) for p in pictures
    )
