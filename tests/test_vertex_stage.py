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


def test_vertex_stage_wrong_clip_coordinates_fail_the_cpu_not_gl(tmp_path: Path, monkeypatch: Any) -> None:
    """GL drawing the CPU's clip coordinates (the half-space modes) is off the scene's geometry when those are
    wrong: the verdict blames the CPU's vertex stage (a failure, exit 1), not GL (a broken reference, exit 2)."""
    import numpy as np

    from crosscheck.renderers import cpu
    from crosscheck.run import RunOptions, run
    from tests.conftest import PLATFORM

    right = cpu.clip_coordinates

    def shifted(scene: Any, knobs: Any, positions: Any) -> Any:
        clip = np.array(right(scene, knobs, positions))
        clip[:, 0] += clip[:, 3] * (8.0 / scene.width)  # 4 pixels to the right
        return clip

    monkeypatch.setattr(cpu, "clip_coordinates", shifted)
    scene = Path(__file__).resolve().parents[1] / "scenes" / "zbuffer" / "interpenetrating.toml"
    options = RunOptions(scene_paths=(scene,), out_dir=tmp_path, references=("moderngl",), platform=PLATFORM,
                         jobs=1, knobs=MODES["gl-exact"])  # fmt: skip
    (result,) = run(options)
    outcome = result.references["moderngl"]
    assert outcome.status_error is False and outcome.error is None and not outcome.passed, outcome
    assert outcome.verdict.startswith("vertex stage: the CPU's clip coordinates are"), outcome.verdict
    assert "off the scene's geometry" in outcome.verdict and result.status == "failed"
