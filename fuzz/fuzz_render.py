"""Fuzz the CLI's scene -> frame path with a small budget: a fuzzed TOML scene through scenes.loader's
parse_scene_text, and, when it loads, drawn by the CPU renderer alone (crosscheck.renderers.cpu.render_scene, no
GL) at most 48 x 48 pixels. Loading gives a scene or a SceneError naming the source; drawing gives a frame of the
scene's size whose ids stay within its primitives; nothing else."""

from __future__ import annotations

import dataclasses
import sys

import atheris
import numpy as np
from instrument import instrument_modules
from scene_input import fuzzed_scene

from crosscheck.renderers.cpu import render_scene
from scenes.loader import _procedural_triangles

MAX_SIDE = 48
MAX_TRIANGLES = 20000  # procedural triangles drawn per input; more only slows the fuzzer


def test_one_input(data: bytes) -> None:
    scene = fuzzed_scene(data)
    if scene is None:
        return
    if any(m.path is not None for m in scene.meshes):  # mesh files: the OFF fuzzer's business, and slow
        return
    mesh_triangles = sum(_procedural_triangles(m) for m in scene.meshes)
    if mesh_triangles > MAX_TRIANGLES:
        return
    scene = dataclasses.replace(scene, size=(min(scene.width, MAX_SIDE), min(scene.height, MAX_SIDE)))
    frame = render_scene(scene)
    assert frame.color.shape == (scene.height, scene.width, 3) and frame.color.dtype == np.uint8
    ids = frame.primitive_id
    assert ids is not None and ids.shape == (scene.height, scene.width)
    primitives = scene.primitive_count + (mesh_triangles if scene.is_3d else 0)
    assert ids.min() >= -1 and ids.max() < primitives, (ids.min(), ids.max(), primitives)


if __name__ == "__main__":
    instrument_modules(__name__, "scenes.loader", "scenes.model", "crosscheck.renderers.cpu", "scenes.geometry")
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
