"""C++ core of the CPU renderer: the lab's classes and 2D stages."""

from collections.abc import Sequence
import enum
from typing import Annotated, overload

import numpy
from numpy.typing import NDArray


MAX_IMAGE_SIDE: int = 16384

class Color:
    """An (r, g, b) colour, each channel an integer in 0..255 (lab 2.2.4)."""

    def __init__(self, r: int, g: int, b: int) -> None: ...

    @property
    def r(self) -> int: ...

    @property
    def g(self) -> int: ...

    @property
    def b(self) -> int: ...

    @staticmethod
    def interpolate_linear(c0: Sequence[int], c1: Sequence[int], alpha: float) -> Color:
        """(1 - alpha) c0 + alpha c1 per channel, rounded to nearest."""

    def __len__(self) -> int: ...

    def __getitem__(self, arg: int, /) -> int: ...

    def __eq__(self, arg: object, /) -> bool: ...

    def __hash__(self) -> int: ...

    def __repr__(self) -> str: ...

class V3:
    """A 3D point or vector of doubles (lab 2.2.2)."""

    def __init__(self, x: float, y: float, z: float) -> None: ...

    @property
    def x(self) -> float: ...

    @x.setter
    def x(self, arg: float, /) -> None: ...

    @property
    def y(self) -> float: ...

    @y.setter
    def y(self, arg: float, /) -> None: ...

    @property
    def z(self) -> float: ...

    @z.setter
    def z(self, arg: float, /) -> None: ...

    def dot(self, other: V3) -> float: ...

    def cross(self, other: V3) -> V3: ...

    def norm(self) -> float: ...

    def normalized(self) -> V3:
        """The unit vector along this one; the zero vector stays zero."""

    def __add__(self, arg: V3, /) -> V3: ...

    def __sub__(self, arg: V3, /) -> V3: ...

    def __mul__(self, arg: float, /) -> V3: ...

    def __rmul__(self, arg: float, /) -> V3: ...

    def __neg__(self) -> V3: ...

    def __repr__(self) -> str: ...

class PixelInterp:
    """A pixel of a segment and its alpha along it (lab fig. 3)."""

    @property
    def u(self) -> list[int]: ...

    @property
    def alpha(self) -> float: ...

    def __repr__(self) -> str: ...

class ScanlineData:
    """One end of a scanline column: pixel, alpha, edge index."""

    @property
    def u(self) -> list[int]: ...

    @property
    def alpha(self) -> float: ...

    @property
    def line_index(self) -> int: ...

def bresenham(u0: Sequence[int], u1: Sequence[int], window: Sequence[int] | None = None) -> list[PixelInterp]:
    """
    The pixels of the segment u0-u1 from u0 to u1 with their alpha; window = (x_min, y_min, x_max, y_max)
    keeps only the pixels inside it.
    """

def scanline_buffer(u0: Sequence[int], u1: Sequence[int], u2: Sequence[int]) -> tuple[int, list[tuple[ScanlineData, ScanlineData]]]:
    """
    The lab's scanline buffer of a triangle: (x_min, [(y_min end, y_max end) per column]).
    """

def triangle_scanline(u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], x_first: int, x_last: int) -> list[tuple[ScanlineData, ScanlineData]]:
    """
    The scanline buffer for columns x_first..x_last, computed per column in closed form.
    """

class TriangleFill(enum.Enum):
    """How a triangle with per-vertex colours is filled (lab 4.2)."""

    FLAT = 0
    """one colour"""

    BARYCENTRIC = 1
    """direct barycentric coordinates (determinant ratios)"""

    INCREMENTAL = 2
    """two successive linear interpolations"""

class Image:
    """An RGB image, row 0 at the top (lab 2.2.5)."""

    @overload
    def __init__(self, width: int, height: int) -> None: ...

    @overload
    def __init__(self, side: int) -> None:
        """A square image, as the lab's image pic(500)."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    def fill(self, color: Sequence[int]) -> None: ...

    def set_pixel(self, u: Sequence[int], color: Sequence[int]) -> None: ...

    def get_pixel(self, u: Sequence[int]) -> tuple[int, int, int]: ...

    def export_ppm(self, path: str) -> None:
        """Writes the lab's ASCII PPM (P3)."""

    @staticmethod
    def import_ppm(path: str) -> Image:
        """Reads a P3 or P6 PPM file."""

    @property
    def pixels(self) -> Annotated[NDArray[numpy.uint8], dict(shape=(None, None, 3), order='C')]:
        """The colour buffer as a writable uint8 [H, W, 3] view (no copy)."""

class ImageDrawable(Image):
    """An image the lab's lines and triangles are drawn into (lab 2.2.6)."""

    @overload
    def __init__(self, width: int, height: int) -> None: ...

    @overload
    def __init__(self, side: int) -> None:
        """A square image, as the lab's image_drawable im(50)."""

    @overload
    def line(self, u0: Sequence[int], u1: Sequence[int], color: Sequence[int]) -> None:
        """A Bresenham segment of one colour, both endpoints drawn."""

    @overload
    def line(self, u0: Sequence[int], u1: Sequence[int], c0: Sequence[int], c1: Sequence[int]) -> None:
        """A Bresenham segment, colour interpolated linearly by alpha."""

    @overload
    def triangle(self, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], color: Sequence[int]) -> None:
        """A triangle filled by column scanline between its Bresenham edges."""

    @overload
    def triangle(self, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], c0: Sequence[int], c1: Sequence[int], c2: Sequence[int], fill: TriangleFill = TriangleFill.BARYCENTRIC) -> None:
        """
        A triangle with per-vertex colours, interpolated barycentrically or incrementally.
        """

    def lines(self, xy: Annotated[NDArray[numpy.int32], dict(shape=(None, 2, 2), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 2, 3), order='C', device='cpu', writable=False)]) -> None:
        """Draws n segments: xy int32 [n, 2, 2], colors uint8 [n, 2, 3]."""

    def triangles(self, xy: Annotated[NDArray[numpy.int32], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 3, 3), order='C', device='cpu', writable=False)], fill: TriangleFill) -> None:
        """Draws n triangles: xy int32 [n, 3, 2], colors uint8 [n, 3, 3]."""

    @property
    def primitive_ids(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None, None), order='C')]:
        """The primitive id of each pixel, int32 [H, W], -1 where empty."""

    @property
    def next_primitive_id(self) -> int: ...
