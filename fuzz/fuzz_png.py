"""Fuzz the texture readers: the harness's header-checked reader (scenes.image_files.read_image_file) and the
renderer's cpu_renderer.io.load_image (Pillow for PNG, the C++ reader for PPM). Any bytes give pixels or a
ValueError whose message starts with the file's path; nothing else (no Pillow exception, no MemoryError)."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris
import numpy as np
from instrument import instrument_modules
from PIL import Image, ImageFile, PngImagePlugin  # noqa: F401  (instrumented below)

from cpu_renderer.io import load_image
from scenes.image_files import read_image_file

# A small budget keeps each run fast; the code paths are the ones the default budgets take.
MAX_PIXELS = 1 << 16
Image.MAX_IMAGE_PIXELS = MAX_PIXELS
FOLDER = Path(tempfile.mkdtemp(prefix="fuzz_png-"))


def _check(path: Path, read: object) -> None:
    try:
        pixels = read(path)  # type: ignore[operator]
    except ValueError as error:
        assert str(error).startswith(str(path)), error
        return
    assert isinstance(pixels, np.ndarray) and pixels.dtype == np.uint8, type(pixels)
    assert pixels.ndim == 3 and pixels.shape[2] == 3 and pixels.shape[0] * pixels.shape[1] <= MAX_PIXELS, pixels.shape


def test_one_input(data: bytes) -> None:
    png, ppm = FOLDER / "fuzz.png", FOLDER / "fuzz.ppm"
    png.write_bytes(data)
    _check(png, lambda p: read_image_file(p, max_pixels=MAX_PIXELS))
    _check(png, load_image)
    if data[:2] in (b"P3", b"P6"):  # the renderer's PPM reader is chosen by the suffix
        ppm.write_bytes(data)
        _check(ppm, load_image)


if __name__ == "__main__":
    instrument_modules(__name__, "scenes.image_files", "cpu_renderer.io", "PIL.PngImagePlugin", "PIL.ImageFile")
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
