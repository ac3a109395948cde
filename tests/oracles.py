"""Independent Python oracles: the lab's own pseudocode, written out plainly, for the C++ core to match."""

from __future__ import annotations

import math


def lab_bresenham(x0: int, y0: int, x1: int, y1: int) -> list[tuple[int, int]]:
    """The handout's Bresenham loop (Wikipedia's, all octants), verbatim."""
    dx, dy = abs(x1 - x0), abs(y1 - y0)
    sx = 1 if x0 < x1 else -1
    sy = 1 if y0 < y1 else -1
    err = dx - dy
    out = []
    while True:
        out.append((x0, y0))
        if x0 == x1 and y0 == y1:
            return out
        e2 = 2 * err
        if e2 > -dy:
            err -= dy
            x0 += sx
        if e2 < dx:
            err += dx
            y0 += sy


def canonical_bresenham(u0: tuple[int, int], u1: tuple[int, int]) -> set[tuple[int, int]]:
    """The lab's loop run from the smaller endpoint in (x, y) order, which makes the set order-independent."""
    a, b = sorted([u0, u1])
    return set(lab_bresenham(*a, *b))


def lab_triangle_pixels(
    v: tuple[tuple[int, int], tuple[int, int], tuple[int, int]], width: int, height: int
) -> set[tuple[int, int]]:
    """Brute force of the lab's column scanline: every column between the extremes of its edge pixels."""
    columns: dict[int, list[int]] = {}
    for i in range(3):
        for x, y in canonical_bresenham(v[i], v[(i + 1) % 3]):
            columns.setdefault(x, []).append(y)
    return {
        (x, y)
        for x, ys in columns.items()
        if 0 <= x < width
        for y in range(max(min(ys), 0), min(max(ys), height - 1) + 1)
    }


def lab_alpha(u: tuple[int, int], u0: tuple[int, int], u1: tuple[int, int]) -> float:
    length = math.dist(u0, u1)
    return 0.0 if length == 0 else min(1.0, math.dist(u, u0) / length)
