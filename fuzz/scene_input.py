"""The scene fuzzers' common first step: fuzzed bytes as a scene, or None where they are not one."""

from __future__ import annotations

from scenes.loader import SceneError, parse_scene_text
from scenes.model import Scene


def fuzzed_scene(data: bytes) -> Scene | None:
    """The scene the bytes describe; None for bytes that are not UTF-8 and for a SceneError, which must name its
    source (anything else the loader raises is a bug the fuzzer reports)."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return None
    try:
        return parse_scene_text(text, "fuzz.toml")
    except SceneError as error:
        assert str(error).startswith("fuzz.toml"), error
        return None
