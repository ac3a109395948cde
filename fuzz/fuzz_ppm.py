"""Fuzz the PPM reader: any input gives an image or a ValueError naming the source; nothing else."""

from __future__ import annotations

import sys

import atheris

from cpu_renderer import Image


def test_one_input(data: bytes) -> None:
    try:
        image = Image.parse_ppm(data, "fuzz.ppm")
    except ValueError as error:
        assert str(error).startswith("fuzz.ppm"), error
        return
    assert image.pixels.shape == (image.height, image.width, 3)


if __name__ == "__main__":
    atheris.instrument_all()  # the editable install's loader defeats instrument_imports
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
