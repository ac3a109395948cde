"""Fuzz the OFF parsers against each other: the renderer's Mesh.parse_off (C++) and the harness's own reading
(scenes.geometry: trimesh where it reads the lab's dialect, its own parser otherwise). Any input gives a mesh or
a ValueError naming the source; both sides accept the same files with the same vertices and faces, and refuse
the same files naming the same line."""

from __future__ import annotations

import re
import sys

import atheris
import numpy as np
from instrument import instrument_modules

from cpu_renderer import Mesh
from scenes.geometry import OffError, _parse_off, _trimesh_off

_WHERE = re.compile(r"fuzz\.off(:\d+)?:")


def _where(message: str) -> str:
    match = _WHERE.match(message)
    assert match is not None, message
    return match.group(0)


def test_one_input(data: bytes) -> None:
    text = data.decode("latin-1")
    try:
        mesh = Mesh.parse_off(data, "fuzz.off")
    except ValueError as error:
        with_line = _where(str(error))
        try:
            _trimesh_off(text, "fuzz.off") or _parse_off(text, "fuzz.off")
        except OffError as theirs:
            assert _where(str(theirs)) == with_line, (str(error), str(theirs))
            return
        raise AssertionError(f"C++ refuses ({error}), the harness accepts") from None
    faces, vertices = mesh.faces, mesh.vertices
    assert faces.size == 0 or (faces.min() >= 0 and faces.max() < len(vertices))
    assert len(mesh.face_colors) in (0, len(faces))
    mesh.compute_normal()
    try:
        theirs = _trimesh_off(text, "fuzz.off") or _parse_off(text, "fuzz.off")
    except OffError as error:
        raise AssertionError(f"the harness refuses ({error}), C++ accepts") from None
    assert np.array_equal(theirs[0], vertices) and np.array_equal(theirs[1], faces)


if __name__ == "__main__":
    instrument_modules(__name__, "scenes.geometry")
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
