"""Reading and writing images: PPM through the C++ core (as the lab does), PNG and others through Pillow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image as PILImage

from cpu_renderer._core import Image


def save_image(pixels: npt.NDArray[np.uint8] | Image, path: str | Path) -> None:
    """Write uint8 [H, W, 3] pixels (or an Image) to `path`: the lab's ASCII PPM for .ppm, else Pillow."""
    path = Path(path)
    if isinstance(pixels, Image):
        if path.suffix.lower() == ".ppm":
            pixels.export_ppm(str(path))
            return
        pixels = pixels.pixels
    array = np.asarray(pixels)
    if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 3:
        raise ValueError(f"{path}: expected uint8 pixels of shape [H, W, 3], got {array.dtype} {array.shape}")
    if path.suffix.lower() == ".ppm":
        height, width = array.shape[:2]
        image = Image(width, height)
        image.pixels[...] = array
        image.export_ppm(str(path))
        return
    PILImage.fromarray(np.ascontiguousarray(array), mode="RGB").save(path)


def load_image(path: str | Path) -> npt.NDArray[np.uint8]:
    """Read an image as uint8 [H, W, 3]: PPM through the C++ reader, anything else through Pillow."""
    path = Path(path)
    if path.suffix.lower() == ".ppm":
        return np.array(Image.import_ppm(str(path)).pixels)
    try:
        with PILImage.open(path) as opened:
            return np.asarray(opened.convert("RGB"), dtype=np.uint8).copy()
    except FileNotFoundError:
        raise
    except OSError as error:  # Pillow's UnidentifiedImageError is an OSError
        raise ValueError(f"{path}: not a readable image ({error})") from error
