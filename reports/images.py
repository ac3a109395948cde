"""Images for the report: the difference heat map, the SSIM map and the class mask, as RGB uint8 arrays, and
the PNG writer of the report's images."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

from reports.compare import CLASSES
from reports.reductions import channel_max, channel_mean

# One colour per class of differing pixel; chosen to stay distinct for colour-blind readers.
CLASS_COLORS: dict[str, tuple[int, int, int]] = {
    "coverage": (230, 25, 75),
    "tie": (70, 240, 240),
    "endpoint": (245, 130, 48),
    "edge": (0, 130, 200),
    "depth_order": (145, 30, 180),
    "shading": (255, 225, 25),
}
# zlib level of the report's PNGs: level 1 encodes in two thirds of the time of Pillow's 6 for files about 10 %
# larger (a 500 x 500 render: 76 ms and 106 kB against 114 ms and 94 kB); a report holds hundreds of them.
PNG_COMPRESS_LEVEL = 1


def save_png(pixels: npt.NDArray[np.uint8], path: Path) -> None:
    """Write uint8 [H, W, 3] pixels as a PNG; a write that does not reach the disk raises OSError naming it."""
    from PIL import Image

    picture = Image.fromarray(np.ascontiguousarray(pixels), mode="RGB")
    try:
        with open(path, "wb") as file:  # a full disk shows at flush or close, both inside this `with`
            picture.save(file, format="PNG", compress_level=PNG_COMPRESS_LEVEL)
            file.flush()
    except OSError as error:
        raise OSError(error.errno, f"cannot write '{path}': {error.strerror or error}") from error


# Heat-map ramp: 1 LSB is already dark red, 255 LSB is white, logarithmic in between so small errors show.
_RAMP = np.array([(0, 0, 0), (110, 0, 0), (230, 30, 0), (255, 170, 0), (255, 255, 140), (255, 255, 255)], float)


def _ramp(t: npt.NDArray[np.float64]) -> npt.NDArray[np.uint8]:
    """Colours of ramp positions t in [0, len(_RAMP) - 1], linear between the ramp's stops."""
    t = np.clip(t, 0, len(_RAMP) - 1)
    low = np.floor(t).astype(int)
    high = np.minimum(low + 1, len(_RAMP) - 1)
    frac = (t - low)[..., None]
    return np.asarray((_RAMP[low] * (1 - frac) + _RAMP[high] * frac).round(), dtype=np.uint8)


def _heat_colours() -> npt.NDArray[np.uint8]:
    error = np.arange(256, dtype=np.float64)
    return _ramp(np.where(error > 0, 1 + np.log2(np.maximum(error, 1)) / 8 * (len(_RAMP) - 2), 0.0))


# The heat map's colour of each difference 0..255 (a difference is a whole number of LSB: a table, not a ramp per
# pixel).
_HEAT_COLOURS = _heat_colours()


def heat_map(diff: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """The largest channel difference of each pixel, amplified: black where equal."""
    return np.asarray(_HEAT_COLOURS[channel_max(diff)], np.uint8)


def ssim_image(ssim_map: npt.NDArray[np.float64] | None, shape: tuple[int, int]) -> npt.NDArray[np.uint8]:
    """Local dissimilarity (1 - SSIM) in grey: white where the two images differ in structure."""
    if ssim_map is None:
        return np.zeros((*shape, 3), dtype=np.uint8)
    grey = (np.clip(1.0 - ssim_map, 0.0, 1.0) * 255).round().astype(np.uint8)
    return np.repeat(grey[..., None], 3, axis=2)


def class_mask(class_map: npt.NDArray[np.int8], context: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """Differing pixels in their class colour over a faded grey copy of the image for context."""
    grey = channel_mean(context)
    out = np.repeat((170 + grey / 255 * 70)[..., None], 3, axis=2).round().astype(np.uint8)
    for index, name in enumerate(CLASSES):
        out[class_map == index] = CLASS_COLORS[name]
    return out


def depth_error_image(relative: npt.NDArray[np.float32] | None, shape: tuple[int, int]) -> npt.NDArray[np.uint8]:
    """The relative depth difference where both sides drew the same primitive, on the same logarithmic ramp
    from 1e-7 (dark red) to 1e-1 (white); black where equal, dark blue where not compared."""
    out = np.zeros((*shape, 3), dtype=np.uint8)
    if relative is None:
        return out
    compared = np.isfinite(relative)
    out[~compared] = (20, 24, 48)
    with np.errstate(invalid="ignore"):
        differs = compared & (relative > 0)  # equal depths stay black (the ramp's first stop)
    value = np.asarray(relative[differs], np.float64)
    out[differs] = _ramp(1 + (np.log10(np.maximum(value, 1e-7)) + 7) / 6 * (len(_RAMP) - 2))
    return out
