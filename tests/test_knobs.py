"""The speed/accuracy knobs: each one changes the CPU renderer as it says, and the GL reference follows it."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from cpu_renderer import (
    Camera,
    ImageDrawableZBuffer,
    LightParameters,
    RenderEngine,
    RenderOptions,
    ShadingMode,
    ShadingParameters,
)
from crosscheck.knobs import MODES, RenderKnobs
from crosscheck.renderers.cpu import render_scene
from reports.compare import compare
from reports.tolerance import tolerance_for
from scenes import library_paths, load_scene

VARIANTS = {
    **MODES,
    "perspective": RenderKnobs(interpolation="perspective"),
    "window_z": RenderKnobs(depth="window_z"),
    "unorm24": RenderKnobs(depth_format="unorm24"),
    "float": RenderKnobs(scalar="float"),
    "fragment": RenderKnobs(shading="fragment"),
    "halfspace-4": RenderKnobs(raster="halfspace", subpixel_bits=4),
    "halfspace-incremental": RenderKnobs(raster="halfspace", interpolation="incremental"),
    "gl-exact-everything": RenderKnobs("halfspace", 8, "perspective", "window_z", "unorm24", "float", "fragment"),
}
SCENES = [p for p in library_paths() if f"{p.parent.name}/{p.stem}" in {
    "interpolation/lab_rgb_barycentric", "zbuffer/interpenetrating", "projection/near_plane_clipping",
    "projection/far_plane_clipping", "shading/lab_fig9_sphere_patches", "mesh/procedural_torus_cube",
    "mesh/back_face_culling", "triangles/off_image",
}]  # fmt: skip


def test_knobs_modes_are_the_documented_presets() -> None:
    assert MODES["lab"] == RenderKnobs()
    assert MODES["gl-exact"].raster == "halfspace" and MODES["gl-exact"].subpixel_bits == 8
    assert MODES["fast"].scalar == "float" and MODES["fast"].interpolation == "barycentric"
    with pytest.raises(ValueError, match="depth must be one of"):
        RenderKnobs(depth="w_buffer")


@pytest.mark.gl
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("path", SCENES, ids=[f"{p.parent.name}/{p.stem}" for p in SCENES])
def test_knobs_every_variant_passes_against_its_gl_equivalent(path: Any, variant: str, moderngl_renderer: Any) -> None:
    scene = load_scene(path)
    knobs = VARIANTS[variant]
    result = compare(render_scene(scene, knobs), moderngl_renderer.render(scene, knobs), "moderngl", scene,
                     tolerance_for(scene, knobs))  # fmt: skip
    assert result.passed, result.verdict_reason


def test_knobs_window_z_is_gl_window_depth() -> None:
    # Fronto-parallel triangle at z = 2 with near 1 and far 3: NDC z = (f + n)/(f - n) - 2 f n / ((f - n) z)
    # = 2 - 1.5 = 0.5, window z = 0.75, constant over the triangle.
    knobs = RenderKnobs(depth="window_z")
    scene = load_scene(next(p for p in library_paths(["zbuffer"]) if p.stem == "lab_fig8_three_triangles"))
    import dataclasses

    first = scene.triangles_3d[0]
    flat = dataclasses.replace(first, vertices=tuple((x, y, 2.0) for x, y, _ in first.vertices))
    camera = dataclasses.replace(scene.camera, near=1.0, far=3.0)
    scene = dataclasses.replace(scene, triangles_3d=(flat,), camera=camera)
    depth = render_scene(scene, knobs).depth
    drawn = np.isfinite(depth)
    assert drawn.sum() > 100 and np.allclose(depth[drawn], 0.75, atol=1e-6)
    assert np.allclose(render_scene(scene).depth[drawn], 2.0)  # the lab's view z


def test_knobs_per_fragment_shading_puts_the_highlight_inside_a_triangle() -> None:
    # One large triangle facing the camera, the light straight in front of its middle: per vertex the highlight,
    # far from every vertex, is lost; per fragment it is there.
    positions = np.array([[-1.5, -1.5, 2.0], [1.5, -1.5, 2.0], [0.0, 1.5, 2.0]])
    normals = np.tile([0.0, 0.0, -1.0], (3, 1))
    colors = np.full((3, 3), 100, np.uint8)
    faces = np.array([[0, 1, 2]], np.int32)
    light = LightParameters((0.0, 0.0, -1.0))
    sha = ShadingParameters(0.2, 0.5, 200.0, 40.0)
    images = {}
    for mode in (ShadingMode.PER_VERTEX, ShadingMode.PER_FRAGMENT):
        image = ImageDrawableZBuffer(64)
        RenderEngine(Camera(fov_y=90.0), RenderOptions(shading=mode)).render_triangles(
            image, positions, colors, faces, normals=normals, shading=sha, light=light
        )
        images[mode] = image.pixels.astype(int)
    centre = (33, 32)  # the pixel straight under the light
    assert images[ShadingMode.PER_FRAGMENT][centre].min() > images[ShadingMode.PER_VERTEX][centre].min() + 100


def test_knobs_float_arithmetic_changes_little() -> None:
    scene = load_scene(next(p for p in library_paths(["interpolation"]) if p.stem == "large_gradient"))
    double = render_scene(scene).color.astype(int)
    single = render_scene(scene, RenderKnobs(scalar="float")).color.astype(int)
    assert np.abs(double - single).max() <= 1


def test_knobs_table_is_the_one_source_of_fields_options_and_enums() -> None:
    import argparse

    import cpu_renderer._core as core
    from crosscheck.cli import _add_knobs
    from crosscheck.knobs import KNOBS, cpp_value, knob_fields

    assert tuple(k.name for k in KNOBS) == knob_fields()
    for knob in KNOBS:
        assert getattr(RenderKnobs(), knob.name) == knob.default, knob.name
        if knob.cpp is not None:  # every value maps onto a member of the binding's enum
            members = {cpp_value(knob.name, v, core) for v in knob.values if v is not None}
            assert len(members) == len([v for v in knob.values if v is not None]), knob.name
    parser = argparse.ArgumentParser()
    _add_knobs(parser)
    options = {a.option_strings[0]: a for a in parser._actions if a.option_strings}
    for knob in KNOBS:
        assert tuple(options[knob.option].choices) == tuple(v for v in knob.values if v is not None)
    assert MODES["gl-exact"].label() == "halfspace/8"  # the scenes' own interpolation: nothing to say
    assert RenderKnobs(scalar="float", interpolation="barycentric").label() == "lab barycentric float"
    assert MODES["fast"].describe() == (
        "half-space raster, 8 subpixel bits, barycentric interpolation, float arithmetic"
    )
