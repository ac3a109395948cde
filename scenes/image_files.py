"""Reading the image an untrusted program wrote, without trusting anything about it.

A candidate's `{out}` may be missing, a FIFO (opening it would block), a symbolic link to a device (reading it
would never end), a file of gigabytes, or a 74-byte PNG declaring 100000 x 100000 pixels (decoding it would
allocate 30 GB). So the path is checked with `lstat` before it is opened, the bytes are read under a cap, the
PNG or PPM header is parsed by hand and its declared size checked against the scene before a single pixel is
decoded. Only then is the raster decoded: PNG through Pillow (its `Image.MAX_IMAGE_PIXELS` respected), PPM
(P3 or P6, comments allowed, maxval up to 65535) by the numpy reader below.

Every refusal is an `ImageRefused` whose message says what was found and what was expected; it carries the
bytes read (for the report's copy of "what it wrote") and, for a readable image of another size, its pixels.
"""

from __future__ import annotations

import io
import os
import re
import stat
import struct
import warnings
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt
from PIL import Image

MAX_IMAGE_BYTES = 64 << 20
"""The most bytes read from `{out}`: an uncompressed 16-bit P6 of 2900 x 2900 fits, a runaway writer does not."""

WRONG_SIZE_PIXEL_BUDGET = 2048 * 2048
"""An image of the wrong size is still decoded (the report shows what was written) up to this many pixels."""

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PPM_WHITESPACE = b" \t\n\r\v\f"
_END_OF_LINE = re.compile(rb"[\r\n]")
_PPM_NUMBER = re.compile(rb"[0-9]{1,10}")
_P3_CHUNK_BYTES = 1 << 20  # a P3 raster is split and parsed a megabyte at a time, so its token list stays small

RefusalKind = Literal["no-image", "bad-image", "wrong-size"]


class ImageRefused(ValueError):
    """What was at `{out}` is not the image the scene asks for; the message says what it was and why not.

    kind: "no-image" (nothing written), "bad-image" (not a regular file, too big, not a readable PNG/PPM) or
        "wrong-size" (a well-formed header declaring another size).
    described: what was written, in words ("nothing written", "a FIFO", "a 10x8 PPM (P6, 257 bytes)").
    data: the file's bytes when it was a regular file under the cap, else None.
    pixels: uint8 [H, W, 3] of a readable image of the wrong size within the pixel budget, else None.
    """

    def __init__(
        self,
        message: str,
        *,
        kind: RefusalKind,
        described: str,
        data: bytes | None = None,
        pixels: npt.NDArray[np.uint8] | None = None,
    ) -> None:
        super().__init__(message)
        self.kind: RefusalKind = kind
        self.described = described
        self.data = data
        self.pixels = pixels


@dataclass(frozen=True)
class ImageHeader:
    """What an image file declares before its raster."""

    format: Literal["PNG", "PPM"]
    width: int
    height: int
    magic: str = ""  # "P3" or "P6" for a PPM
    maxval: int = 255  # a PPM's largest sample value
    raster_offset: int = 0  # where a PPM's raster starts

    def describe(self, size_in_bytes: int) -> str:
        kind = self.format if not self.magic else f"{self.format} ({self.magic})"
        return f"a {self.width}x{self.height} {kind} ({size_in_bytes} bytes)"


def read_written_image(
    path: Path,
    width: int,
    height: int,
    *,
    max_bytes: int = MAX_IMAGE_BYTES,
    wrong_size_pixel_budget: int = WRONG_SIZE_PIXEL_BUDGET,
) -> tuple[npt.NDArray[np.uint8], bytes]:
    """The uint8 [height, width, 3] pixels at `path` and the file's bytes, or `ImageRefused` saying why not."""
    data = read_regular_file(path, max_bytes=max_bytes)
    try:
        header = parse_header(data)
    except ValueError as error:
        raise ImageRefused(
            f"wrote an unreadable image: {error}", kind="bad-image", described=_describe_bytes(data), data=data
        ) from None
    described = header.describe(len(data))
    if (header.width, header.height) != (width, height):
        pixels = None
        note = ""
        if header.width * header.height <= wrong_size_pixel_budget:
            try:
                pixels = decode(data, header)
            except ValueError as error:
                note = f" (and its raster is unreadable: {error})"
        else:
            note = f" (not decoded: over the {wrong_size_pixel_budget}-pixel budget for a wrong-size image)"
        raise ImageRefused(
            f"wrote a {header.width}x{header.height} image; the scene is {width}x{height}{note}",
            kind="wrong-size",
            described=described,
            data=data,
            pixels=pixels,
        )
    try:
        return decode(data, header), data
    except ValueError as error:
        raise ImageRefused(
            f"wrote an unreadable image: {error}", kind="bad-image", described=described, data=data
        ) from None


def read_regular_file(path: Path, *, max_bytes: int = MAX_IMAGE_BYTES) -> bytes:
    """The bytes of `path` if it is a regular file (not a link, FIFO, device or folder) of at most `max_bytes`."""
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        raise ImageRefused(
            f"wrote no image at {{out}} ({path.name}): nothing written", kind="no-image", described="nothing written"
        ) from None
    if stat.S_ISLNK(info.st_mode):
        target = os.readlink(path)
        raise ImageRefused(
            f"{{out}} is a symbolic link (to {target}), not a regular file: write the image itself",
            kind="bad-image",
            described=f"a symbolic link to {target}",
        )
    if not stat.S_ISREG(info.st_mode):
        what = _file_type(info.st_mode)
        raise ImageRefused(
            f"{{out}} is {what}, not a regular file: write a PNG or PPM file", kind="bad-image", described=what
        )
    if info.st_size > max_bytes:
        raise ImageRefused(
            f"{{out}} is {info.st_size} bytes, more than the {max_bytes} an image may take; not read",
            kind="bad-image",
            described=f"a file of {info.st_size} bytes",
        )
    # O_NOFOLLOW and O_NONBLOCK: should the path have been swapped for a link or a FIFO since lstat, the open
    # fails or returns at once instead of following it or blocking; fstat then checks what was really opened.
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        descriptor = os.open(path, flags)
    except OSError as error:
        raise ImageRefused(
            f"{{out}} could not be opened: {error.strerror}", kind="bad-image", described="an unopenable file"
        ) from None
    with os.fdopen(descriptor, "rb") as file:
        opened = os.fstat(file.fileno())
        if not stat.S_ISREG(opened.st_mode) or (opened.st_dev, opened.st_ino) != (info.st_dev, info.st_ino):
            raise ImageRefused(
                "{out} changed while it was being opened: write the image once, then exit",
                kind="bad-image",
                described="a file that changed",
            )
        # Sized from fstat, not from the cap: read(n) allocates n bytes before it reads any.
        data = file.read(opened.st_size + 1)
        if len(data) > opened.st_size:  # it grew since: read on, up to the cap
            data += file.read(max_bytes + 1 - len(data))
    if len(data) > max_bytes:
        raise ImageRefused(
            f"{{out}} grew past the {max_bytes} bytes an image may take; not read",
            kind="bad-image",
            described=f"a file of more than {max_bytes} bytes",
        )
    if not data:
        raise ImageRefused(
            "wrote an empty file at {out}: write a PNG or PPM image", kind="bad-image", described="an empty file"
        )
    return data


def parse_header(data: bytes) -> ImageHeader:
    """The declared format and size of a PNG or PPM, from its first bytes only; ValueError if it is neither."""
    if data.startswith(PNG_SIGNATURE):
        return _parse_png_header(data)
    if data[:2] in (b"P3", b"P6"):
        return _parse_ppm_header(data)
    if data[:2] in (b"P1", b"P2", b"P4", b"P5"):
        raise ValueError(f"a {data[:2].decode()} Netpbm file; write a colour PPM (P3 or P6) or a PNG")
    raise ValueError(f"neither a PNG nor a PPM (it starts with {data[:8]!r})")


def decode(data: bytes, header: ImageHeader) -> npt.NDArray[np.uint8]:
    """uint8 [H, W, 3] from a file whose header has been checked; ValueError if the raster is corrupt."""
    if header.format == "PNG":
        return _decode_png(data, header)
    if header.magic == "P6":
        return _decode_p6(data, header)
    return _decode_p3(data, header)


def _parse_png_header(data: bytes) -> ImageHeader:
    # The PNG specification puts IHDR first: length 13, type, then width and height as big-endian uint32.
    if len(data) < 24:
        raise ValueError(f"a PNG cut short in its header ({len(data)} bytes)")
    length, chunk_type = struct.unpack(">I4s", data[8:16])
    if chunk_type != b"IHDR" or length != 13:
        raise ValueError("a PNG whose first chunk is not IHDR")
    width, height = struct.unpack(">II", data[16:24])
    if width == 0 or height == 0:
        raise ValueError(f"a PNG declaring {width}x{height} pixels")
    return ImageHeader("PNG", width, height)


def _parse_ppm_header(data: bytes) -> ImageHeader:
    """Magic, width, height and maxval, each after whitespace and `#` comments (Netpbm's PPM format)."""
    magic = data[:2].decode()
    position = 2
    fields: list[int] = []
    while len(fields) < 3:
        start = position
        while position < len(data) and (data[position] in _PPM_WHITESPACE or data[position] == ord("#")):
            if data[position] == ord("#"):
                end_of_line = _END_OF_LINE.search(data, position)
                position = len(data) if end_of_line is None else end_of_line.end()
            else:
                position += 1
        if position == start:
            raise ValueError(f"a {magic} PPM header without whitespace before its {_PPM_FIELDS[len(fields)]}")
        token = _PPM_NUMBER.match(data, position)
        if token is None:
            got = data[position : position + 10]
            raise ValueError(f"a {magic} PPM header whose {_PPM_FIELDS[len(fields)]} is not a number ({got!r})")
        fields.append(int(token.group()))
        position = token.end()
    width, height, maxval = fields
    if width == 0 or height == 0:
        raise ValueError(f"a {magic} PPM declaring {width}x{height} pixels")
    if not 1 <= maxval <= 65535:
        raise ValueError(f"a {magic} PPM with maxval {maxval}; it must be in 1..65535")
    # Exactly one whitespace byte separates maxval from the raster.
    if position >= len(data) or data[position] not in _PPM_WHITESPACE:
        raise ValueError(f"a {magic} PPM header not followed by whitespace and a raster")
    return ImageHeader("PPM", width, height, magic, maxval, position + 1)


_PPM_FIELDS = ("width", "height", "maxval")


def _decode_png(data: bytes, header: ImageHeader) -> npt.NDArray[np.uint8]:
    limit = Image.MAX_IMAGE_PIXELS
    if limit is not None and header.width * header.height > limit:
        raise ValueError(f"a PNG of {header.width * header.height} pixels, over Pillow's MAX_IMAGE_PIXELS {limit}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(data), formats=["PNG"]) as opened:
                if opened.size != (header.width, header.height):
                    raise ValueError(f"a PNG whose header and decoder disagree on its size ({opened.size})")
                opened.load()
                pixels = np.asarray(opened.convert("RGB"), dtype=np.uint8).copy()
    except (
        OSError,
        SyntaxError,
        EOFError,
        zlib.error,
        struct.error,
        Image.DecompressionBombError,
        Image.DecompressionBombWarning,
    ) as error:  # what Pillow raises for truncated, corrupt or oversized PNG data
        raise ValueError(f"a corrupt PNG ({type(error).__name__}: {error})") from None
    return pixels


def _decode_p6(data: bytes, header: ImageHeader) -> npt.NDArray[np.uint8]:
    sample_bytes = 1 if header.maxval < 256 else 2
    expected = header.width * header.height * 3 * sample_bytes
    raster = data[header.raster_offset : header.raster_offset + expected]
    if len(raster) < expected:
        raise ValueError(f"a P6 PPM cut short: {len(raster)} of its {expected} raster bytes")
    samples = np.frombuffer(raster, dtype=np.uint8 if sample_bytes == 1 else np.dtype(">u2"))
    return _scale_samples(samples, header)


def _decode_p3(data: bytes, header: ImageHeader) -> npt.NDArray[np.uint8]:
    expected = header.width * header.height * 3
    samples = np.empty(expected, dtype=np.int64)
    filled = 0
    body = data[header.raster_offset :]
    if b"#" in body:  # Netpbm allows comments in a plain raster too
        body = re.sub(rb"#[^\r\n]*", b" ", body)
    position = 0
    while filled < expected and position < len(body):
        end = min(position + _P3_CHUNK_BYTES, len(body))
        while end < len(body) and body[end] not in _PPM_WHITESPACE:  # never split a number in two
            end += 1
        chunk = body[position:end]
        position = end
        stray = chunk.translate(None, b"0123456789" + _PPM_WHITESPACE)
        if stray:
            raise ValueError(f"a P3 PPM raster with a byte that is not a digit or whitespace ({stray[:1]!r})")
        tokens = chunk.split()[: expected - filled]
        if any(len(token) > 5 for token in tokens):
            raise ValueError(f"a P3 PPM raster with a sample over maxval {header.maxval}")
        samples[filled : filled + len(tokens)] = np.fromiter(map(int, tokens), dtype=np.int64, count=len(tokens))
        filled += len(tokens)
    if filled < expected:
        raise ValueError(f"a P3 PPM cut short: {filled} of its {expected} samples")
    return _scale_samples(samples, header)


def _scale_samples(samples: npt.NDArray[np.generic], header: ImageHeader) -> npt.NDArray[np.uint8]:
    """Samples in 0..maxval as uint8 [H, W, 3] in 0..255, rounded to nearest."""
    values = samples.astype(np.int64)
    if int(values.max(initial=0)) > header.maxval:
        raise ValueError(f"a {header.magic} PPM raster with a sample over maxval {header.maxval}")
    if header.maxval != 255:
        values = (values * 255 + header.maxval // 2) // header.maxval
    return values.astype(np.uint8).reshape(header.height, header.width, 3)


def _describe_bytes(data: bytes) -> str:
    return f"a file of {len(data)} bytes starting with {data[:8]!r}"


def _file_type(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "a special file"


MAX_TEXTURE_PIXELS = 4096 * 4096
"""The largest texture a scene may load (64 MiB of RGB): a header declaring more is refused before decoding."""


def read_image_file(path: Path, *, max_pixels: int = MAX_TEXTURE_PIXELS) -> npt.NDArray[np.uint8]:
    """A PNG or PPM file's uint8 [H, W, 3] pixels, its header checked before decoding: `ValueError` naming the file
    when it is not a regular readable file, too large on disk, malformed, or declares more than `max_pixels`."""
    max_bytes = max(MAX_IMAGE_BYTES, 6 * max_pixels + 4096)  # a 16-bit P6 at the budget
    try:
        info = os.stat(path)  # a scene's own file: a link to it is fine, a FIFO or a folder is not
    except FileNotFoundError:
        raise
    except OSError as error:
        raise ValueError(f"{path}: {error.strerror}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ValueError(f"{path}: {_file_type(info.st_mode)}, not an image file")
    if info.st_size > max_bytes:
        raise ValueError(f"{path}: {info.st_size} bytes, more than the {max_bytes} a texture file may take")
    with open(path, "rb") as file:
        data = file.read(max_bytes + 1)
    try:
        header = parse_header(data)
    except ValueError as error:
        raise ValueError(f"{path}: not a readable image: {error}") from None
    if header.width * header.height > max_pixels:
        raise ValueError(
            f"{path}: declares {header.width}x{header.height} pixels, over the {max_pixels}-pixel texture budget"
        )
    try:
        return decode(data, header)
    except ValueError as error:
        # Pillow names the in-memory file it was handed: no use to the reader.
        message = re.sub(r" <_io\.BytesIO object at 0x[0-9a-f]+>", "", str(error))
        raise ValueError(f"{path}: not a readable image: {message}") from None
