"""The vertex stage on its own (issue: the half-space modes hand GL the CPU's clip coordinates): the CPU's clip
coordinates against GL's own transform of the same world positions, within VERTEX_ULPS float32 ulps."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import pytest

from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import clip_coordinates
from reference.vertex_check import VERTEX_ULPS, compare_clip
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry

pytestmark = pytest.mark.gl
SCENES = [p for p in library_paths() if load_scene(p).is_3d]


@pytest.mark.parametrize("path", SCENES, ids=[f"{p.parent.name}/{p.stem}" for p in SCENES])
def test_vertex_stage_cpu_clip_coordinates_are_gls_within_ulps(path: Path, moderngl_renderer: Any) -> None:
    scene = load_scene(path)
    positions = scene_geometry(scene).positions
    check = compare_clip(clip_coordinates(scene, MODES["gl-exact"], positions),
                         moderngl_renderer.vertex_clip_coordinates(scene, positions))  # fmt: skip
    assert check.vertices > 0
    assert check.passed, f"{check.max_ulps} ulps > {VERTEX_ULPS}"


def test_vertex_stage_a_projection_off_by_a_hundredth_of_a_degree_fails(moderngl_renderer: Any) -> None:
    scene = load_scene(next(p for p in SCENES if p.stem == "cgal_cow"))
    positions = scene_geometry(scene).positions
    wrong = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, fov_y=scene.camera.fov_y + 0.01))
    check = compare_clip(clip_coordinates(wrong, MODES["gl-exact"], positions),
                         moderngl_renderer.vertex_clip_coordinates(scene, positions))  # fmt: skip
    assert not check.passed and check.max_ulps > 10 * VERTEX_ULPS
