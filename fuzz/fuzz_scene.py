"""Fuzz the scene loader: any TOML text gives a scene or a SceneError / TOMLDecodeError; nothing else."""

from __future__ import annotations

import sys

import atheris
import tomllib

from scenes.loader import SceneError, parse_scene


def test_one_input(data: bytes) -> None:
    try:
        document = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError):
        return
    try:
        scene = parse_scene(document, "fuzz.toml")
    except SceneError as error:
        assert str(error).startswith("fuzz.toml"), error
        return
    assert scene.width >= 1 and scene.height >= 1 and scene.primitive_count >= 1


if __name__ == "__main__":
    atheris.instrument_all()  # the editable install's loader defeats instrument_imports
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
