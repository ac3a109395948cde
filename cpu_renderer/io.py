"""Reading and writing images: PPM through the C++ core (as the lab does), PNG and others through Pillow.

Hostile files get a `ValueError` naming the file, never Pillow's own exceptions: a header declaring more than
`MAX_PPM_PIXELS` pixels (or Pillow's `Image.MAX_IMAGE_PIXELS`) is refused before a pixel is decoded, and a corrupt
or truncated file (Pillow's `SyntaxError`, `OSError`, `DecompressionBombError`, zlib errors) is reported as
unreadable. A write whose bytes do not reach the disk is an `OSError` naming the path and the system's reason.
"""

from __future__ import annotations

import os
import warnings
import zlib
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image as PILImage

from cpu_renderer._core import MAX_PPM_PIXELS, Image


def _checked_path(path: str | Path) -> Path:
    text = os.fspath(path)
    if "\0" in text:
        raise ValueError(f"path {text!r} holds a NUL byte: a file name cannot contain one")
    return Path(text)


def save_image(pixels: npt.NDArray[np.uint8] | Image, path: str | Path) -> None:
    """Write uint8 [H, W, 3] pixels (or an Image) to `path`: the lab's ASCII PPM for .ppm, else Pillow."""
    path = _checked_path(path)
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
    picture = PILImage.fromarray(np.ascontiguousarray(array), mode="RGB")
    format_ = _pillow_format(path)
    try:
        # Pillow writes through a buffered file: a full disk shows at flush or close, both inside this `with`.
        with open(path, "wb") as file:
            picture.save(file, format=format_)
            file.flush()
    except OSError as error:
        raise OSError(error.errno, f"cannot write '{path}': {error.strerror or error}") from error


def _pillow_format(path: Path) -> str:
    PILImage.init()
    format_ = PILImage.EXTENSION.get(path.suffix.lower())
    if format_ is None:
        raise ValueError(f"{path}: unknown image format {path.suffix!r}; expected .ppm, .png or another Pillow type")
    return format_


def load_image(path: str | Path) -> npt.NDArray[np.uint8]:
    """Read an image as uint8 [H, W, 3]: PPM through the C++ reader, anything else through Pillow.

    The declared size is checked before decoding (at most MAX_PPM_PIXELS, and Pillow's MAX_IMAGE_PIXELS when set);
    a file that is not a readable image is a ValueError naming it; a missing file is FileNotFoundError.
    """
    path = _checked_path(path)
    if path.suffix.lower() == ".ppm":
        return np.array(Image.import_ppm(str(path)).pixels)
    budget = MAX_PPM_PIXELS
    if PILImage.MAX_IMAGE_PIXELS is not None:
        budget = min(budget, PILImage.MAX_IMAGE_PIXELS)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", PILImage.DecompressionBombWarning)
            with PILImage.open(path) as opened:
                width, height = opened.size
                if width * height > budget:
                    raise ValueError(f"{path}: declares {width}x{height} pixels, over the {budget}-pixel image budget")
                return np.asarray(opened.convert("RGB"), dtype=np.uint8).copy()
    except FileNotFoundError:
        raise
    except (PILImage.DecompressionBombError, PILImage.DecompressionBombWarning) as error:
        raise ValueError(f"{path}: over Pillow's MAX_IMAGE_PIXELS ({error})") from None
    except (OSError, SyntaxError, EOFError, zlib.error) as error:  # UnidentifiedImageError is an OSError
        raise ValueError(f"{path}: not a readable image ({error})") from None
    except ValueError as error:
        if str(error).startswith(str(path)):
            raise
        raise ValueError(f"{path}: not a readable image ({error})") from None
