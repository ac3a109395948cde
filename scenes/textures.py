"""The pixels of a scene's texture: a PNG or PPM file (its header checked against a pixel budget before decoding,
scenes.image_files) or one of scikit-image's bundled images by name. Both renderers sample these very bytes."""

from __future__ import annotations

import functools

import numpy as np
import numpy.typing as npt

from scenes.model import TextureSpec


class TextureError(ValueError):
    """A texture that cannot be used, with the file or name in the message."""


@functools.lru_cache(maxsize=16)
def texture_pixels(spec: TextureSpec) -> npt.NDArray[np.uint8]:
    """uint8 [H, W, 3], row 0 the image's top (v = 1). Grey images are repeated into the three channels and an
    alpha channel is dropped (textures here are opaque)."""
    if spec.skimage is not None:
        import skimage.data

        pixels = np.asarray(getattr(skimage.data, spec.skimage)())
        where = f"skimage:{spec.skimage}"
    else:
        from scenes.image_files import read_image_file

        assert spec.path is not None
        where = str(spec.path)
        try:
            pixels = read_image_file(spec.path)
        except FileNotFoundError as error:
            raise TextureError(f"{where}: no such texture file") from error
        except (ValueError, OSError) as error:
            message = str(error)
            raise TextureError(message if message.startswith(where) else f"{where}: {message}") from error
    if pixels.ndim == 2:
        pixels = np.repeat(pixels[:, :, None], 3, axis=2)
    if pixels.ndim != 3 or pixels.shape[2] not in (3, 4) or pixels.dtype != np.uint8:
        raise TextureError(f"{where}: expected an 8-bit RGB image, got {pixels.dtype} {pixels.shape}")
    if pixels.shape[0] == 0 or pixels.shape[1] == 0:
        raise TextureError(f"{where}: the image is empty ({pixels.shape[1]}x{pixels.shape[0]})")
    result = np.ascontiguousarray(pixels[:, :, :3])
    result.setflags(write=False)
    return result
