"""
The geometric oracle's per-sample passes (coverage and edge distances), in C++.
"""

from typing import Annotated

import numpy
from numpy.typing import NDArray


def exact_orientation_sign(ax: float, ay: float, bx: float, by: float, px: float, py: float) -> int:
    """The exact sign of (b - a) x (p - a): 1, 0 or -1."""

def coverage(corners: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)], lo: Annotated[NDArray[numpy.int32], dict(shape=(None, 2), order='C', device='cpu', writable=False)], hi: Annotated[NDArray[numpy.int32], dict(shape=(None, 2), order='C', device='cpu', writable=False)], ids: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], exact_float: Annotated[NDArray[numpy.uint8], dict(shape=(None,), order='C', device='cpu', writable=False)], orientation: Annotated[NDArray[numpy.int8], dict(shape=(None,), order='C', device='cpu', writable=False)], width: int, height: int) -> tuple[NDArray[numpy.int64], NDArray[numpy.int32], NDArray[numpy.float64], NDArray[numpy.int32], NDArray[numpy.int32], NDArray[numpy.int32], NDArray[numpy.uint8]]:
    """
    Samples inside triangles `ids` and on their boundaries, over their boxes lo..hi: (inside_flat,
    inside_primitive, inside_values [N, 3], tie_x, tie_y, tie_primitive, tie_on [M, 3] as uint8).
    """

def nearest_edges(corners: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)], lo: Annotated[NDArray[numpy.int32], dict(shape=(None, 2), order='C', device='cpu', writable=False)], hi: Annotated[NDArray[numpy.int32], dict(shape=(None, 2), order='C', device='cpu', writable=False)], ids: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], radius: float, large_box: int, width: int, height: int, tie_flat: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], tie_primitive: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> tuple[NDArray[numpy.float64], NDArray[numpy.int32]]:
    """
    Per sample (flat, H*W) the least distance within `radius` to an edge of triangles `ids` over their boxes
    (+inf beyond) and the highest id at it (-1); ties count at distance 0.
    """
