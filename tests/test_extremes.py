"""extremes stage: the outcome each extreme scene decides, checked on the CPU side (the cross-check of every
scene against GL is in test_crosscheck_scenes)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cpu_renderer import LightParameters, ShadingParameters, shading
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import render_scene
from scenes import library_paths, load_scene

P, N, T = (0.0, 0.0, 2.0), (0.0, 0.0, -1.0), (0.0, 0.0, -1.0)


def extreme(stem: str) -> object:
    return load_scene(next(p for p in library_paths(["extremes"]) if p.stem == stem))


def test_extremes_specular_exponent_zero_is_ks_wherever_the_cosine_is_positive() -> None:
    light = LightParameters((0.0, -1.0, -1.0))  # the mirrored direction is not the view direction
    c = shading(P, N, T, (0, 0, 0), ShadingParameters(0.0, 0.0, 150.0, 0.0), light)
    assert c == pytest.approx((150.0, 150.0, 150.0))


@pytest.mark.parametrize("exponent", [1e4, 1e6])
def test_extremes_huge_specular_exponents_vanish_off_the_reflection_and_never_overflow(exponent: float) -> None:
    on_axis = shading(P, N, T, (0, 0, 0), ShadingParameters(0.0, 0.0, 255.0, exponent), LightParameters((0, 0, -5)))
    assert on_axis == pytest.approx((255.0, 255.0, 255.0))  # cosine exactly 1
    off_axis = shading(P, N, T, (0, 0, 0), ShadingParameters(0.0, 0.0, 255.0, exponent), LightParameters((1.0, 0, -5)))
    assert all(math.isfinite(v) and v < 1e-3 for v in off_axis)


def test_extremes_colours_past_255_clamp() -> None:
    c = shading(P, N, T, (250, 250, 250), ShadingParameters(0.6, 0.9, 150.0, 0.0), LightParameters((0, 0, -5)))
    assert c == (255.0, 255.0, 255.0)


def test_extremes_light_on_the_vertex_and_zero_normals_give_ambient_only() -> None:
    sha = ShadingParameters(0.3, 0.7, 100.0, 10.0)
    assert shading(P, N, T, (100, 100, 100), sha, LightParameters(P)) == pytest.approx((30.0, 30.0, 30.0))
    assert shading(P, (0.0, 0.0, 0.0), T, (100, 100, 100), sha, LightParameters((0, 0, -5))) == pytest.approx(
        (30.0, 30.0, 30.0)
    )


@pytest.mark.parametrize("mode", ["lab", "gl-exact"])
def test_extremes_far_distances_keep_their_depth_order(mode: str) -> None:
    frame = render_scene(extreme("far_distances"), MODES[mode])  # type: ignore[arg-type]
    ids, depth = frame.primitive_id, frame.depth
    assert {0, 1, 2} <= set(np.unique(ids).tolist())
    assert depth[ids == 0].min() > 9e6 and depth[ids == 1].max() < 2e4 and depth[ids == 2].max() < 2.0


@pytest.mark.parametrize("mode", ["lab", "gl-exact"])
def test_extremes_huge_screen_coordinates_draw_the_visible_part(mode: str) -> None:
    frame = render_scene(extreme("huge_screen_coordinates"), MODES[mode])  # type: ignore[arg-type]
    drawn = frame.primitive_id >= 0
    assert 0.3 * drawn.size < drawn.sum() < drawn.size  # both triangles reach across the image


@pytest.mark.parametrize("mode", ["lab", "gl-exact"])
def test_extremes_near_plane_limits_never_divide_by_small_z(mode: str) -> None:
    frame = render_scene(extreme("near_plane_limits"), MODES[mode])  # type: ignore[arg-type]
    for primitive in (0, 1, 2):
        z = frame.depth[frame.primitive_id == primitive]
        assert z.size > 20 and np.isfinite(z).all() and z.min() >= 0.45  # nothing nearer than the near plane


def test_extremes_slivers_draw_nothing_under_gl_rules() -> None:
    frame = render_scene(extreme("slivers_and_subpixel"), MODES["gl-exact"])  # type: ignore[arg-type]
    # The sliver (1e-4 px) and the zero-area triangle cover no pixel centre; the tiny triangle around the
    # centre of pixel (42, 11) covers exactly it.
    assert not (frame.primitive_id == 0).any() and not (frame.primitive_id == 1).any()
    assert (frame.primitive_id == 2).sum() <= 1


@pytest.mark.parametrize("mode", ["lab", "gl-exact"])
def test_extremes_tiny_coordinates_draw_the_scene_scaled_by_a_million(mode: str) -> None:
    import dataclasses

    from scenes.model import Scene

    tiny = extreme("tiny_coordinates")
    assert isinstance(tiny, Scene) and tiny.lighting is not None
    k = 1e6

    def scaled(v: tuple[float, float, float]) -> tuple[float, float, float]:
        return (v[0] * k, v[1] * k, v[2] * k)

    big = dataclasses.replace(
        tiny,
        camera=dataclasses.replace(tiny.camera, near=tiny.camera.near * k, far=tiny.camera.far * k),
        lighting=dataclasses.replace(tiny.lighting, light_position=scaled(tiny.lighting.light_position)),
        triangles_3d=tuple(
            dataclasses.replace(t, vertices=(scaled(t.vertices[0]), scaled(t.vertices[1]), scaled(t.vertices[2])))
            for t in tiny.triangles_3d
        ),
    )
    a, b = render_scene(tiny, MODES[mode]), render_scene(big, MODES[mode])
    assert (a.primitive_id >= 0).sum() > 3000 and len(np.unique(a.color.reshape(-1, 3), axis=0)) > 50  # lit
    assert np.array_equal(a.primitive_id, b.primitive_id) and np.array_equal(a.color, b.color)
    assert a.depth is not None and b.depth is not None
    drawn = a.primitive_id >= 0
    # The view z scales with the world: equal to float32 rounding.
    assert np.allclose(a.depth[drawn] * k, b.depth[drawn], rtol=3e-7)
