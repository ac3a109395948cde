"""The Gouraud fill in SIMD lanes (SSE2, AVX2 chosen at run time) draws what the one-fragment-at-a-time path draws,
bit for bit (issue 13, point 3): colour, depth and ids, on the library and on faces that reach every rounding and
clamping case of a channel."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cpu_renderer import ImageDrawableZBuffer
from cpu_renderer._core import SimdLevel, best_simd_level, default_simd_level
from crosscheck.bench import ApiFrames, sphere_scene
from crosscheck.cli import main
from crosscheck.frame import Frame
from crosscheck.knobs import MODES, RenderKnobs
from crosscheck.renderers.cpu import render_scene
from scenes import library_paths, load_scene

LEVELS = [level.name for level in SimdLevel if level.value <= best_simd_level().value]
SIMD_LEVELS = [name for name in LEVELS if name != "scalar"]

# The Gouraud fill's specialisations: float and double, screen-space and perspective-correct weights, the lab's
# view z and GL's window z beside them, float and 24-bit depth.
VARIANTS = {
    "fast": MODES["fast"],
    "gl-exact-barycentric": dataclasses.replace(MODES["gl-exact"], interpolation="barycentric"),
    "perspective-window-z": dataclasses.replace(MODES["fast"], interpolation="perspective", depth="window_z"),
    "double-perspective-unorm24": dataclasses.replace(
        MODES["gl-exact"], interpolation="perspective", depth="window_z", depth_format="unorm24"
    ),
}


def planes(frame: Frame) -> list[np.ndarray]:
    return [np.asarray(p) for p in (frame.color, frame.depth, frame.primitive_id) if p is not None]


def same_frames(a: Frame, b: Frame) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(planes(a), planes(b), strict=True))


def render_at(monkeypatch: pytest.MonkeyPatch, level: str, scene_path: object, knobs: RenderKnobs) -> Frame:
    monkeypatch.setenv("CPU_RENDERER_SIMD", level)
    return render_scene(load_scene(scene_path), knobs)  # type: ignore[arg-type]


def test_levels_run_here_and_the_environment_picks_one(monkeypatch: pytest.MonkeyPatch) -> None:
    assert SIMD_LEVELS and "sse2" in SIMD_LEVELS  # every x86-64 CPU has SSE2
    monkeypatch.delenv("CPU_RENDERER_SIMD", raising=False)
    # SSE2 unless asked: AVX2 slowed a mesh of small faces on the Xeon this was measured on (span_fill.hpp).
    assert default_simd_level() == SimdLevel.sse2 == ImageDrawableZBuffer(4).simd
    for name in LEVELS:
        monkeypatch.setenv("CPU_RENDERER_SIMD", name)
        assert ImageDrawableZBuffer(4).simd == SimdLevel[name]
    image = ImageDrawableZBuffer(4)
    image.simd = SimdLevel.scalar
    assert image.simd == SimdLevel.scalar


@pytest.mark.parametrize("value", ["avx512", "SSE2", " "])
def test_a_simd_level_the_tool_does_not_know_is_refused_by_name(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], value: str
) -> None:
    monkeypatch.setenv("CPU_RENDERER_SIMD", value)
    with pytest.raises(ValueError, match=f"CPU_RENDERER_SIMD must be scalar, sse2 or avx2.*got '{value}'"):
        ImageDrawableZBuffer(4)
    assert main(["scenes"]) == 2  # the command's exit for bad input, before any work
    assert "CPU_RENDERER_SIMD must be" in capsys.readouterr().err


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_every_level_draws_the_library_bit_for_bit(monkeypatch: pytest.MonkeyPatch, variant: str) -> None:
    knobs = VARIANTS[variant]
    paths = [p for p in library_paths() if load_scene(p).is_3d]
    assert len(paths) >= 20
    for path in paths:
        reference = render_at(monkeypatch, "scalar", path, knobs)
        for level in SIMD_LEVELS:
            assert same_frames(render_at(monkeypatch, level, path, knobs), reference), f"{path.stem} at {level}"


@pytest.mark.parametrize("mode", ["fast", "gl-exact"])
@pytest.mark.parametrize("triangles", [1000, 10000])
def test_every_level_draws_a_lit_sphere_bit_for_bit(monkeypatch: pytest.MonkeyPatch, mode: str, triangles: int) -> None:
    # Large faces (long runs: many steps of every width) whose specular highlight goes past 255 (the clamp),
    # whose gradients cross every fraction of a channel (the rounding), on a background (no fragment: lanes past
    # a run's end must not be written).
    frames = ApiFrames(sphere_scene(triangles), dataclasses.replace(MODES[mode], interpolation="barycentric"))
    images = {}
    for level in LEVELS:
        monkeypatch.setenv("CPU_RENDERER_SIMD", level)
        images[level] = frames._draw()  # a new image each frame, at the environment's level
        assert images[level].simd == SimdLevel[level]
    reference = images["scalar"]
    colors = np.asarray(reference.pixels)
    assert (colors == 255).any()  # the clamp at 255 reached
    assert len(np.unique(colors[..., 0])) > 100
    assert not np.isfinite(np.asarray(reference.depth)).all()  # background left around the sphere
    for level in SIMD_LEVELS:
        image = images[level]
        assert np.array_equal(np.asarray(image.pixels), colors), level
        assert np.array_equal(np.asarray(image.depth), np.asarray(reference.depth)), level
        assert np.array_equal(np.asarray(image.primitive_ids), np.asarray(reference.primitive_ids)), level
