"""Fuzz the scene loader: any text gives a scene or a SceneError naming the source; nothing else (tomllib's own
RecursionError and ValueError included: scenes.loader.parse_scene_text turns them into SceneErrors)."""

from __future__ import annotations

import sys

import atheris
from scene_input import fuzzed_scene


def test_one_input(data: bytes) -> None:
    scene = fuzzed_scene(data)
    if scene is None:
        return
    assert scene.width >= 1 and scene.height >= 1 and scene.primitive_count >= 1


if __name__ == "__main__":
    atheris.instrument_all()  # the editable install's loader defeats instrument_imports
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
