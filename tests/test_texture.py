"""Textures: texel addressing at the edges of a 2x2 texture (both filters, both wraps, both arithmetics),
llvmpipe's sampler reproduced bit for bit, affine against perspective-correct coordinates on a known plane, and
bad texture input. `pytest -k texture` also runs the stage's cross-check scenes (test_crosscheck_scenes)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cpu_renderer._core import Texture, TextureArithmetic, TextureFilter, TextureWrap
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers.cpu import render_scene
from scenes import SceneError, library_paths, load_scene

# Image rows top first: GL's texel (i, j) counts rows from the bottom, so texel (0, 0) is the image's A.
C, D = (0, 0, 0), (255, 255, 255)  # top row
A, B = (40, 80, 120), (200, 100, 0)  # bottom row: v = 0
PIXELS = np.array([[C, D], [A, B]], np.uint8)
ARITHMETICS = [TextureArithmetic.EXACT, TextureArithmetic.LLVMPIPE]


def texture(filter_: TextureFilter, wrap: TextureWrap) -> Texture:
    return Texture(PIXELS, filter_, wrap)


def mean(*colours: tuple[int, int, int]) -> tuple[int, int, int]:
    r, g, b = (math.floor(sum(c[k] for c in colours) / len(colours) + 0.5) for k in range(3))
    return r, g, b


@pytest.mark.parametrize("arithmetic", ARITHMETICS)
def test_texture_nearest_addressing_at_the_edges_of_2x2(arithmetic: TextureArithmetic) -> None:
    repeat, clamp = (texture(TextureFilter.NEAREST, w) for w in (TextureWrap.REPEAT, TextureWrap.CLAMP_TO_EDGE))
    for t in (repeat, clamp):
        assert t.sample(0.25, 0.25, arithmetic) == A
        assert t.sample(0.75, 0.25, arithmetic) == B
        assert t.sample(0.25, 0.75, arithmetic) == C
        assert t.sample(0.5, 0.5, arithmetic) == D  # floor(1.0): a boundary belongs to the texel above it
        assert t.sample(0.0, 0.0, arithmetic) == A
    # u = 1 is texel 2: the first again when repeating, the last when clamping; below 0 the other way round.
    assert repeat.sample(1.0, 0.25, arithmetic) == A and clamp.sample(1.0, 0.25, arithmetic) == B
    assert repeat.sample(-0.01, 0.25, arithmetic) == B and clamp.sample(-0.01, 0.25, arithmetic) == A
    assert repeat.sample(0.25, 1.0, arithmetic) == A and clamp.sample(0.25, 1.0, arithmetic) == C
    assert repeat.sample(2.75, -0.75, arithmetic) == B and clamp.sample(2.75, -0.75, arithmetic) == B
    assert repeat.sample(-7.75, 5.25, arithmetic) == A  # far outside: still periodic


@pytest.mark.parametrize("arithmetic", ARITHMETICS)
def test_texture_bilinear_addressing_at_the_edges_of_2x2(arithmetic: TextureArithmetic) -> None:
    repeat, clamp = (texture(TextureFilter.LINEAR, w) for w in (TextureWrap.REPEAT, TextureWrap.CLAMP_TO_EDGE))
    for t in (repeat, clamp):
        assert t.sample(0.25, 0.25, arithmetic) == A  # a texel centre takes that texel alone
        assert t.sample(0.75, 0.75, arithmetic) == D
        assert t.sample(0.5, 0.25, arithmetic) == mean(A, B)  # half-way between two centres
        assert t.sample(0.5, 0.5, arithmetic) == mean(A, B, C, D)
    # At u = 0 the sample point is half a texel left of the first centre: repeating blends in the last column,
    # clamping repeats the first.
    assert repeat.sample(0.0, 0.25, arithmetic) == mean(A, B) and clamp.sample(0.0, 0.25, arithmetic) == A
    assert repeat.sample(1.0, 0.25, arithmetic) == mean(A, B) and clamp.sample(1.0, 0.25, arithmetic) == B
    assert repeat.sample(0.25, 0.0, arithmetic) == mean(A, C) and clamp.sample(0.25, 0.0, arithmetic) == A
    assert clamp.sample(-3.0, 9.0, arithmetic) == C  # far outside, clamped to the corner texel


def test_texture_bilinear_exact_and_llvmpipe_differ_by_the_8_bit_weights() -> None:
    t = Texture(np.array([[C, D]], np.uint8), TextureFilter.LINEAR, TextureWrap.CLAMP_TO_EDGE)
    u = np.linspace(0.25, 0.75, 1001)
    exact = np.array([t.sample(x, 0.5, TextureArithmetic.EXACT)[0] for x in u])
    fixed = np.array([t.sample(x, 0.5, TextureArithmetic.LLVMPIPE)[0] for x in u])
    assert np.array_equal(exact, np.floor((u - 0.25) * 2 * 255 + 0.5))  # the exact ramp from 0 to 255
    # llvmpipe rounds the coordinate to 1/256 texel, then lerps with 8-bit weights: at most 1 LSB away.
    assert 0 < int(np.abs(exact - fixed).max()) <= 1
    assert set(np.unique(fixed)) == set(range(256))


@pytest.mark.gl
@pytest.mark.parametrize("filter_", ["nearest", "linear"])
@pytest.mark.parametrize("wrap", ["repeat", "clamp"])
@pytest.mark.parametrize("size", [(4, 4), (3, 5)], ids=["pot", "npot"])
def test_texture_llvmpipe_arithmetic_equals_gl_bit_for_bit(
    moderngl_renderer: Any, filter_: str, wrap: str, size: tuple[int, int]
) -> None:
    # Each pixel samples a known float32 coordinate (read with texelFetch, so no interpolation in between):
    # random ones from -3 to 4, and ones 1 ulp around texel boundaries and centres.
    import moderngl

    ctx = moderngl_renderer.ctx
    rng = np.random.default_rng(11)
    width, height = size
    pixels = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    side = 64
    uv = rng.uniform(-3.0, 4.0, (side, side, 2)).astype(np.float32)
    edges = (np.arange(-2 * width, 3 * width) / (2 * width)).astype(np.float32)
    around = np.concatenate([np.nextafter(edges, -np.inf), edges, np.nextafter(edges, np.inf)])
    uv[: len(around) // side + 1].reshape(-1, 2)[: len(around), 0] = around
    with ctx:
        coords = ctx.texture((side, side), 2, uv.tobytes(), dtype="f4")
        tex = ctx.texture((width, height), 3, np.ascontiguousarray(pixels[::-1]).tobytes(), alignment=1)
        gl_filter = moderngl.LINEAR if filter_ == "linear" else moderngl.NEAREST
        tex.filter = (gl_filter, gl_filter)
        tex.repeat_x = tex.repeat_y = wrap == "repeat"
        coords.filter = (moderngl.NEAREST, moderngl.NEAREST)
        program = ctx.program(
            vertex_shader="#version 330\nin vec2 p; void main() { gl_Position = vec4(p, 0.0, 1.0); }",
            fragment_shader="#version 330\nuniform sampler2D coords; uniform sampler2D tex; out vec4 f;\n"
            "void main() { f = texture(tex, texelFetch(coords, ivec2(gl_FragCoord.xy), 0).xy); }",
        )
        program["coords"].value, program["tex"].value = 0, 1  # type: ignore[union-attr]
        coords.use(0)
        tex.use(1)
        vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], np.float32).tobytes())
        vao = ctx.vertex_array(program, [(vbo, "2f", "p")])
        fbo = ctx.simple_framebuffer((side, side))
        fbo.use()
        vao.render(moderngl.TRIANGLES)
        gl = np.frombuffer(fbo.read(components=3), np.uint8).reshape(side, side, 3)
        for thing in (fbo, vao, vbo, program, tex, coords):
            thing.release()
    cpu_texture = Texture(
        pixels,
        TextureFilter.LINEAR if filter_ == "linear" else TextureFilter.NEAREST,
        TextureWrap.REPEAT if wrap == "repeat" else TextureWrap.CLAMP_TO_EDGE,
    )
    cpu = np.array(
        [[cpu_texture.sample(float(u), float(v), TextureArithmetic.LLVMPIPE) for u, v in row] for row in uv],
        np.uint8,
    )
    assert int((cpu != gl).any(axis=2).sum()) == 0


FLOOR = {p.stem: p for p in library_paths(["texture"])}


def _floor_pixels(scene: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pixel centres that see the floor, and the floor's (u, v) there by ray-plane intersection: the lab's
    camera at the origin looking along +z, y down, the floor at y = 1 from z = 1 to 30, u = x + 4 and
    v = 8 (z - 1) / 29."""
    width, height = scene.size
    f = 0.5 * height / math.tan(math.radians(scene.camera.fov_y) / 2)
    j, i = np.mgrid[0:height, 0:width].astype(np.float64)
    dx, dy = (i - width / 2) / f, (j - height / 2) / f  # the lab's principal point: the centre of pixel (W/2, H/2)
    with np.errstate(divide="ignore", invalid="ignore"):  # the rows above the horizon see no floor
        z = np.where(dy > 0, 1.0 / dy, np.inf)
        x = np.where(dy > 0, z * dx, np.inf)
    return x + 4.0, 8.0 * (z - 1.0) / 29.0, z, x


def test_texture_perspective_coordinates_are_the_planes_own_and_affine_ones_are_not() -> None:
    # The half-space raster (no snapping to the lab's integer pixels), so that the plane is exactly the scene's.
    knobs = RenderKnobs(raster="halfspace")
    perspective = render_scene(load_scene(FLOOR["floor_perspective"]), knobs)
    affine = render_scene(load_scene(FLOOR["floor_affine"]), knobs)
    u, v, z, x = _floor_pixels(load_scene(FLOOR["floor_perspective"]))
    inside = (perspective.primitive_id >= 0) & (z > 1.05) & (z < 29) & (np.abs(x) < 3.9)
    assert inside.sum() > 10_000
    got = perspective.texcoords
    assert got is not None and affine.texcoords is not None
    # float32 window positions: a few parts in 10^6 of the coordinates, which reach 8.
    assert np.abs(got[..., 0] - u)[inside].max() < 1e-4 and np.abs(got[..., 1] - v)[inside].max() < 1e-4
    # Affine coordinates are linear in screen space within each triangle: far from the plane's own.
    off = np.abs(affine.texcoords[..., 1] - v)[inside]
    assert off.max() > 1.0  # more than a checkerboard square (1/8 of v's range) away


def test_texture_affine_coordinates_are_linear_along_a_row() -> None:
    frame = render_scene(load_scene(FLOOR["floor_affine"]), RenderKnobs(raster="halfspace"))
    assert frame.texcoords is not None
    row = frame.texcoords[120, 40:60, 0]  # inside one triangle (left of the diagonal at that depth)
    assert np.abs(np.diff(row, 2)).max() < 1e-9


def test_texture_frames_of_untextured_scenes_have_no_coordinates() -> None:
    frame = render_scene(load_scene(library_paths(["shading"])[0]))
    assert frame.texcoords is None


def _scene(tmp_path: Path, texture: str, uvs: bool = True) -> Path:
    path = tmp_path / "t.toml"
    path.write_text(
        '[scene]\nname = "t"\nstage = "texture"\nsize = [8, 8]\n'
        + texture
        + "\n[[triangles]]\nvertices = [[0, 0, 2], [1, 0, 2], [0, 1, 2]]\ncolor = [255, 255, 255]\n"
        + ("uvs = [[0, 0], [1, 0], [0, 1]]\n" if uvs else "")
    )
    return path


def _png(tmp_path: Path, name: str, data: bytes) -> str:
    (tmp_path / name).write_bytes(data)
    return f'[texture]\nimage = "{name}"'


def _png_header(width: int, height: int) -> bytes:
    import struct
    import zlib

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    chunk = struct.pack(">I", 13) + b"IHDR" + ihdr + struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    return b"\x89PNG\r\n\x1a\n" + chunk


def test_texture_scene_errors_name_the_file_and_key(tmp_path: Path) -> None:
    from PIL import Image

    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "ok.png")
    whole = (tmp_path / "ok.png").read_bytes()
    cases = [
        (_png(tmp_path, "cut.png", whole[: len(whole) // 2]), r"texture.image: .*cut.png: not a readable image"),
        (_png(tmp_path, "magic.png", b"GIF89a" + whole[6:]), r"texture.image: .*magic.png: not a readable image"),
        (
            _png(tmp_path, "zero.ppm", b"P3\n0 0\n255\n"),
            r"zero.ppm: not a readable image: a P3 PPM declaring 0x0",
        ),
        (_png(tmp_path, "short.ppm", b"P6\n2 2\n255\nabc"), r"texture.image: .*short.ppm: not a readable image"),
        # Declared sizes past the budget are refused from the header, before anything is decoded.
        (_png(tmp_path, "huge.ppm", b"P6\n16384 16384\n255\n"), r"huge.ppm: declares 16384x16384 pixels, over the"),
        (_png(tmp_path, "bomb.png", _png_header(100_000, 100_000)), r"bomb.png: declares 100000x100000 pixels"),
        ('[texture]\nimage = "nowhere.png"', r"texture.image: no such texture file: .*nowhere.png"),
        ('[texture]\nimage = "t.toml"', r"texture.image: expected a PNG or PPM file, got t.toml"),
        ('[texture]\nimage = "skimage:moon_landing"', r"texture.image: unknown scikit-image image 'moon_landing'"),
        ('[texture]\nimage = "skimage:chelsea"\nfilter = "cubic"', r"texture.filter: expected one of nearest, linear"),
        ('[texture]\nimage = "skimage:chelsea"\nwrap = "mirror"', r"texture.wrap: expected one of repeat, clamp"),
        ('[texture]\nimage = "skimage:chelsea"\nmipmaps = true', r"texture.mipmaps: unknown key"),
    ]
    for table, message in cases:
        with pytest.raises(SceneError, match=message):
            load_scene(_scene(tmp_path, table))
    with pytest.raises(SceneError, match="a texture needs texture coordinates"):
        load_scene(_scene(tmp_path, '[texture]\nimage = "skimage:chelsea"', uvs=False))


def test_texture_api_rejects_empty_and_wrong_arrays() -> None:
    with pytest.raises(ValueError, match=r"texture: size 0x0 outside 1..16384"):
        Texture(np.zeros((0, 0, 3), np.uint8))
    with pytest.raises(TypeError):
        Texture(np.zeros((2, 2, 3), np.float32))  # uint8 only: no silent conversion of 0..1 floats
    with pytest.raises(TypeError):
        Texture(np.zeros((2, 2, 4), np.uint8))
    t = Texture(PIXELS, TextureFilter.NEAREST, TextureWrap.REPEAT)
    assert t.sample(float("nan"), float("inf")) == A  # non-finite coordinates sample texel (0, 0), never garbage
    assert (t.width, t.height) == (2, 2)


def test_texture_scene_keys_round_trip() -> None:
    scene = load_scene(FLOOR["uv_outside_clamp"])
    assert scene.texture is not None and scene.texture.wrap == "clamp" and scene.texture.filter == "linear"
    assert scene.resolved()["texture"]["source"] == "skimage:chelsea"
    assert dataclasses.replace(scene, texture=None).resolved()["texture"] is None


@pytest.mark.gl
def test_texture_tolerance_catches_a_texel_off_away_from_boundaries(moderngl_renderer: Any) -> None:
    # The texel model excuses texels on a boundary only: a candidate sampling a quarter texel to the right fails.
    from reports.compare import compare, texel_ties
    from reports.tolerance import tolerance_for

    scene = load_scene(FLOOR["quad_nearest_ppm"])
    shifted = dataclasses.replace(
        scene,
        triangles_3d=tuple(
            dataclasses.replace(t, uvs=tuple((u + 1 / 16, v) for u, v in t.uvs))  # type: ignore[arg-type, union-attr]
            for t in scene.triangles_3d
        ),
    )
    gl = moderngl_renderer.render(scene)
    good, bad = render_scene(scene), render_scene(shifted)
    ties = texel_ties(good, scene)
    # The texel boundaries of this quad run through pixel centres (25 px a texel): 4% of its pixels are exact ties.
    assert ties is not None and 0 < ties.sum() < 0.05 * ties.size
    assert compare(good, gl, "moderngl", scene, tolerance_for(scene)).passed
    result = compare(bad, gl, "moderngl", scene, tolerance_for(scene))
    assert not result.passed and "away from edges and texel boundaries" in result.verdict_reason


@settings(max_examples=300, deadline=None)
@given(
    u=st.floats(allow_nan=True, allow_infinity=True, width=32),
    v=st.floats(allow_nan=True, allow_infinity=True, width=32),
    width=st.integers(1, 9),
    height=st.integers(1, 9),
    linear=st.booleans(),
    repeat=st.booleans(),
    llvmpipe=st.booleans(),
)
def test_texture_any_coordinate_samples_within_the_texels(
    u: float, v: float, width: int, height: int, linear: bool, repeat: bool, llvmpipe: bool
) -> None:
    # Huge, tiny, infinite and NaN coordinates on any size: a colour within the texels' range, never a read
    # outside the texture (the sanitizer build runs this too).
    pixels = np.random.default_rng(width * 10 + height).integers(0, 256, (height, width, 3), dtype=np.uint8)
    t = Texture(
        pixels,
        TextureFilter.LINEAR if linear else TextureFilter.NEAREST,
        TextureWrap.REPEAT if repeat else TextureWrap.CLAMP_TO_EDGE,
    )
    colour = np.array(t.sample(u, v, TextureArithmetic.LLVMPIPE if llvmpipe else TextureArithmetic.EXACT))
    flat = pixels.reshape(-1, 3)
    assert np.all(colour >= flat.min(axis=0)) and np.all(colour <= flat.max(axis=0))
    if not linear:
        assert any(np.array_equal(colour, p) for p in flat)
