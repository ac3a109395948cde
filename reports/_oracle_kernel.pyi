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

def shared_edges(corners: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)], usable: Annotated[NDArray[numpy.uint8], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> tuple[NDArray[numpy.uint8], NDArray[numpy.float64]]:
    """
    Edge k of each usable triangle (from corner k to k + 1) has the same endpoints, as bytes, as another usable
    triangle's edge: (shared [T, 3] as uint8, each shared edge once [S, 2, 2], endpoints in (x, y) order, in
    the order of its first row 3 t + k).
    """

def accumulate(flat: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], values: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)], count: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu')], least: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu')] | None, greatest: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu')]) -> None:
    """
    In place, per pixel over the (flat, value) pairs: count += 1, least = min (None: not wanted),
    greatest = max.
    """

def depth_order(flat: Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C', device='cpu', writable=False)], ids: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)], z: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], inside_count: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)], front: Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu')], gap: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu')]) -> None:
    """
    In place: the nearest triangle per pixel (equal z: lowest id) into `front`, and the relative depth gap to
    the next where two or more contain the centre into `gap`.
    """
