"""Fuzz the OFF parser: any input gives a mesh or a ValueError naming the source; nothing else."""

from __future__ import annotations

import sys

import atheris

from cpu_renderer import Mesh


def test_one_input(data: bytes) -> None:
    try:
        mesh = Mesh.parse_off(data, "fuzz.off")
    except ValueError as error:
        assert str(error).startswith("fuzz.off"), error
        return
    faces, vertices = mesh.faces, mesh.vertices
    assert faces.size == 0 or (faces.min() >= 0 and faces.max() < len(vertices))
    mesh.compute_normal()


if __name__ == "__main__":
    atheris.instrument_all()  # the editable install's loader defeats instrument_imports
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
