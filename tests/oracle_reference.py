"""The geometric oracle's per-sample passes in numpy: the formulation reports/_oracle_kernel (C++) reproduces bit
for bit, kept here as the second implementation the tests compare it with (tests/test_oracle_kernel.py).

Every fact is a count, a minimum or a maximum over (triangle, sample) pairs, so the pairs may be visited in any
order: triangles are taken in blocks of boxes of one size class, each block one dense array [rows, columns, n] over
which the edge functions and distances are evaluated by broadcasting (a sample's column and row enter separately),
with the float64 operations of the definitions (`reports.geometry_oracle._orient`, `_segment_offsets` and np.hypot).
Coverage is evaluated over each triangle's own box. Distances are evaluated over the same boxes first, which bounds
each sample's least distance, then over the rest of the boxes widened by the radius only where a triangle may come
within that bound (`_ring_distances`); a large box's distances only along each edge's band (`_band_distances`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from reports.geometry_oracle import (
    _CLOSE,
    _LARGE_BOX,
    _ORIENT_BOUND,
    _TINY,
    BoolArray,
    FloatArray,
    IntArray,
    _band_distances,
    _Coverage,
    undirected_edge_keys,
)

# Samples of one block of small boxes evaluated at once (a block's arrays stay within the caches).
_BLOCK = 1 << 15


def _size_class(span: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """Box sides rounded up to a few sizes (every size up to 8, then four an octave), so that blocks are few."""
    s = np.maximum(span, 1)
    octave = np.floor(np.log2(np.maximum(s - 1, 1))).astype(np.int64)
    step = np.where(s > 8, np.left_shift(np.int64(1), np.maximum(octave - 2, 0)), 1)
    return np.asarray(-(-s // step) * step, np.int64)


@dataclass(frozen=True)
class _Block:
    """Triangles whose boxes share a size class, as arrays [rows, columns, n] over the class's size (the triangles
    last, so that numpy's inner loops run over them): triangle i's samples are columns x0[i] + c and rows
    y0[i] + r; `valid` masks the samples beyond the box's own size (None: no triangle of the block has any)."""

    ids: npt.NDArray[np.int64]  # [n] triangle ids
    x0: npt.NDArray[np.int64]  # [n]
    y0: npt.NDArray[np.int64]  # [n]
    px: FloatArray  # [1, columns, n] sample columns
    py: FloatArray  # [rows, 1, n] sample rows
    valid: BoolArray | None  # [rows, columns, n]
    exact: bool  # the block's edge functions are exact in float64
    ox: npt.NDArray[np.int64]  # [1, columns, 1] the class's columns
    oy: npt.NDArray[np.int64]  # [rows, 1, 1] and rows

    def edges(self, triangles: FloatArray) -> list[tuple[FloatArray, FloatArray, FloatArray, FloatArray]]:
        """Per edge k, its start (ax, ay) and direction (abx, aby), each [n]."""
        corners = triangles[self.ids]
        out = []
        for k in range(3):
            ax, ay = corners[:, k, 0], corners[:, k, 1]
            out.append((ax, ay, corners[:, (k + 1) % 3, 0] - ax, corners[:, (k + 1) % 3, 1] - ay))
        return out

    def where(self, mask: BoolArray) -> tuple[npt.NDArray[np.int64], ...]:
        """The samples of `mask` [rows, columns, n] within the boxes: flat indices into the block's arrays, their
        triangle (position in the block), column and row."""
        if self.valid is not None:
            mask &= self.valid
        _, columns, n = mask.shape
        at = np.flatnonzero(mask)
        sample, box = np.divmod(at, n)
        r, c = np.divmod(sample, columns)
        return at, box, self.x0[box] + c, self.y0[box] + r


def _blocks(ids: npt.NDArray[np.int64], lo: IntArray, hi: IntArray, exact: BoolArray) -> Iterator[_Block]:
    span = (hi[ids] - lo[ids] + 1).astype(np.int64)
    keep = (span > 0).all(axis=1)
    ids, span = ids[keep], span[keep]
    if not len(ids):
        return
    columns, rows = _size_class(span[:, 0]), _size_class(span[:, 1])
    key = (rows * (int(columns.max()) + 1) + columns) * 2 + exact[ids]
    order = np.argsort(key)  # any order within a class: every reduction is a count, a minimum or a maximum
    ids, span, columns, rows, key = ids[order], span[order], columns[order], rows[order], key[order]
    starts = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    ends = np.concatenate([starts[1:], [len(ids)]])
    for start, end in zip(starts.tolist(), ends.tolist(), strict=True):
        w, h = int(columns[start]), int(rows[start])
        per = max(1, _BLOCK // (w * h))
        ox = np.arange(w, dtype=np.int64)[None, :, None]
        oy = np.arange(h, dtype=np.int64)[:, None, None]
        for i in range(start, end, per):
            j = min(i + per, end)
            chosen = ids[i:j]
            x0 = lo[chosen, 0].astype(np.int64)
            y0 = lo[chosen, 1].astype(np.int64)
            bw, bh = span[i:j, 0], span[i:j, 1]
            valid = (ox < bw) & (oy < bh) if bool((bw != w).any() or (bh != h).any()) else None
            px = (x0 + ox).astype(np.float64)
            py = (y0 + oy).astype(np.float64)
            yield _Block(chosen, x0, y0, px, py, valid, bool(exact[chosen[0]]), ox, oy)


def _exact_sign(a: FloatArray, b: FloatArray, px: float, py: float) -> int:
    ax, ay, bx, by, x, y = (Fraction(float(v)) for v in (a[0], a[1], b[0], b[1], px, py))
    exact = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
    return (exact > 0) - (exact < 0)


def _coverage(
    triangles: FloatArray,
    ids: npt.NDArray[np.int64],
    lo: IntArray,
    hi: IntArray,
    exact: BoolArray,
    orientation: npt.NDArray[np.int8],
    width: int,
) -> _Coverage:
    """The samples inside or on the boundary of the triangles `ids` (the counted ones: finite, oriented), within
    their boxes lo..hi."""
    inside_rows: list[tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], FloatArray]] = []
    tie_rows: list[tuple[npt.NDArray[np.int64], ...]] = []
    for block in _blocks(ids, lo, hi, exact):
        o = orientation[block.ids].astype(np.float64)
        values: list[FloatArray] = []
        signed: list[FloatArray] = []
        for k, (ax, ay, abx, aby) in enumerate(block.edges(triangles)):
            left = abx * (block.py - ay)
            right = aby * (block.px - ax)
            value = left - right
            sign = value * o  # the sign of the edge function with the triangle turned counter-clockwise
            if not block.exact:
                unsure = np.abs(value) <= _ORIENT_BOUND * (np.abs(left) + np.abs(right))
                if block.valid is not None:
                    unsure &= block.valid
                for r, c, t in zip(*np.nonzero(unsure), strict=True):
                    a = triangles[block.ids[t], k]
                    b = triangles[block.ids[t], (k + 1) % 3]
                    sign[r, c, t] = _exact_sign(a, b, block.px[0, c, t], block.py[r, 0, t]) * o[t]
            values.append(value.reshape(-1))
            signed.append(sign)
        least = np.minimum(np.minimum(signed[0], signed[1]), signed[2])
        at, box, x, y = block.where(least > 0)
        inside_rows.append((y * width + x, block.ids[box], np.stack([v[at] for v in values], axis=1)))
        at, box, x, y = block.where(least == 0)  # nowhere outside, somewhere on the boundary
        on = np.stack([s.reshape(-1)[at] == 0 for s in signed], axis=1)
        tie_rows.append((x, y, block.ids[box], on))
    if not inside_rows:
        none = np.zeros(0, np.int32)
        return _Coverage(none.astype(np.int64), none, np.zeros((0, 3)), none, none, none, np.zeros((0, 3), bool))
    flat = np.concatenate([row[0] for row in inside_rows])
    primitive = np.concatenate([row[1] for row in inside_rows]).astype(np.int32)
    values_at = np.concatenate([row[2] for row in inside_rows])
    tx, ty, tp, on = (np.concatenate(column) for column in zip(*tie_rows, strict=True))
    order = np.argsort((tp * (int(ty.max(initial=0)) + 1) + ty) * width + tx)  # by triangle, row, column
    return _Coverage(
        flat,
        primitive,
        values_at,
        tx[order].astype(np.int32),
        ty[order].astype(np.int32),
        tp[order].astype(np.int32),
        on[order],
    )


def _near_limit(radius: float) -> float:
    """A squared distance beyond which float64 distances exceed `radius` for certain (see `_closest`)."""
    return radius * radius * (1.0 + _CLOSE) + _TINY


def _closest(offsets: list[tuple[FloatArray, FloatArray, FloatArray]], radius: float) -> tuple[FloatArray, BoolArray]:
    """The least np.hypot over edges k of their offsets (dx_k, dy_k) from the sample, given with the squares
    s_k = dx_k^2 + dy_k^2 in float64, and where it is within `radius`. hypot is costly, so it is computed only for
    the edges whose square is within a relative 1e-12 of the least: float64's squares and hypot are both within
    1e-15 of the exact values, so the others have larger hypots, and the least is the same bits."""
    least = offsets[0][2]
    for _, _, square in offsets[1:]:
        least = np.minimum(least, square)
    bound = least * (1.0 + _CLOSE) + _TINY
    best = np.full(len(least), np.inf)
    for dx, dy, square in offsets:
        candidate = np.flatnonzero(square <= bound)
        best[candidate] = np.minimum(best[candidate], np.hypot(dx[candidate], dy[candidate]))
    return best, best <= radius


def _block_distances(
    triangles: FloatArray, block: _Block, radius: float, width: int
) -> tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64]]:
    """(sample, distance, triangle) where the distance to the triangle's edges is within `radius`: the float64
    operations of `_segment_offsets` and np.hypot, broadcast over the block."""
    offsets: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    least: FloatArray | None = None
    for ax, ay, abx, aby in block.edges(triangles):
        length2 = abx * abx + aby * aby
        t = (block.px - ax) * abx + (block.py - ay) * aby
        t /= np.where(length2 > 0, length2, 1.0)
        if not (length2 > 0).all():
            t = np.where(length2 > 0, t, 0.0)
        np.maximum(t, 0.0, out=t)
        np.minimum(t, 1.0, out=t)
        dx = block.px - (ax + t * abx)
        dy = block.py - (ay + t * aby)
        square = dx * dx
        square += dy * dy
        offsets.append((dx, dy, square))
        least = square if least is None else np.minimum(least, square)
    assert least is not None
    at, box, x, y = block.where(least <= _near_limit(radius))
    distance, near = _closest(
        [(dx.reshape(-1)[at], dy.reshape(-1)[at], q.reshape(-1)[at]) for dx, dy, q in offsets], radius
    )
    return (y * width + x)[near], distance[near], block.ids[box[near]]


def _ring_distances(
    triangles: FloatArray,
    block: _Block,
    least: FloatArray,
    greatest: FloatArray,
    bound: FloatArray,
    slack: float,
    radius: float,
    width: int,
) -> tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64]]:
    """`_block_distances` for the samples of the block's boxes outside the triangles' own boxes (corners
    least..greatest [T, 2]) that may come within `bound` [pixels] of them: a sample whose distance to a box
    exceeds its bound + slack (float64's error on distances) is farther than the bound from the triangle's
    edges, so the triangle neither is nor ties the nearest there. The others are evaluated one by one, by the
    same float64 operations."""
    low, high = least[block.ids], greatest[block.ids]
    gap = np.maximum(
        np.maximum(low[:, 0] - block.px, block.px - high[:, 0]), np.maximum(low[:, 1] - block.py, block.py - high[:, 1])
    )  # Chebyshev distance to the box; > 0 exactly outside it
    flat = np.minimum((block.y0 + block.oy) * width + (block.x0 + block.ox), len(bound) - 1)  # padding: any
    at, box, x, y = block.where((gap > 0) & (gap <= bound[flat] + slack))
    if not len(at):
        none = np.zeros(0, np.int64)
        return none, np.zeros(0), none
    corners = triangles[block.ids[box]]
    px, py = x.astype(np.float64), y.astype(np.float64)
    offsets: list[tuple[FloatArray, FloatArray, FloatArray]] = []
    for k in range(3):
        ax, ay = corners[:, k, 0], corners[:, k, 1]
        abx, aby = corners[:, (k + 1) % 3, 0] - ax, corners[:, (k + 1) % 3, 1] - ay
        length2 = abx * abx + aby * aby
        t = (px - ax) * abx + (py - ay) * aby
        t /= np.where(length2 > 0, length2, 1.0)
        t = np.where(length2 > 0, t, 0.0)
        np.maximum(t, 0.0, out=t)
        np.minimum(t, 1.0, out=t)
        dx = px - (ax + t * abx)
        dy = py - (ay + t * aby)
        offsets.append((dx, dy, dx * dx + dy * dy))
    square = np.minimum(np.minimum(offsets[0][2], offsets[1][2]), offsets[2][2])
    close = np.flatnonzero(square <= _near_limit(radius))
    distance, near = _closest([(dx[close], dy[close], q[close]) for dx, dy, q in offsets], radius)
    keep = close[near]
    return (y * width + x)[keep], distance[near], block.ids[box[keep]]


def nearest_edges(
    triangles: FloatArray,
    lo: IntArray,
    hi: IntArray,
    wide_lo: IntArray,
    wide_hi: IntArray,
    exact: BoolArray,
    radius: float,
    width: int,
    height: int,
    tie_flat: npt.NDArray[np.int64],
    tie_primitive: IntArray,
) -> tuple[FloatArray, IntArray]:
    """`reports._oracle_kernel.nearest_edges` in numpy: per sample the least distance within `radius` to a
    triangle edge (+inf beyond) and the highest id at it (-1); lo..hi the triangles' own boxes, wide_lo..wide_hi
    the ones widened by the radius."""
    pixels = width * height
    finite: BoolArray = np.asarray(np.isfinite(triangles).all(axis=(1, 2)), bool)
    safe = np.where(finite[:, None, None], triangles, 0.0)
    least, greatest = safe.min(axis=1), safe.max(axis=1)
    area_of_box = np.maximum(wide_hi - wide_lo + 1, 0).astype(np.int64).prod(axis=1)
    small = np.flatnonzero(finite & (area_of_box > 0) & (area_of_box <= _LARGE_BOX))
    large = np.flatnonzero(finite & (area_of_box > _LARGE_BOX))
    found = [_block_distances(triangles, block, radius, width) for block in _blocks(small, lo, hi, exact)]
    bound = np.full(pixels, radius)
    for flat, d, _ in found:
        np.minimum.at(bound, flat, d)
    bound[tie_flat] = 0.0
    magnitude = float(np.abs(least).max(initial=0.0)) + float(np.abs(greatest).max(initial=0.0))
    slack = 1e-9 * (1.0 + magnitude + width + height)
    found += [
        _ring_distances(triangles, block, least, greatest, bound, slack, radius, width)
        for block in _blocks(small, wide_lo, wide_hi, exact)
    ]
    if len(large):
        starts = triangles[large].reshape(-1, 2)
        stops = np.roll(triangles[large], -1, axis=1).reshape(-1, 2)
        owner = np.repeat(large, 3)
        found.append(_band_distances(starts, stops, owner, wide_lo[owner], wide_hi[owner], radius, width))
    found.append((tie_flat, np.zeros(len(tie_flat)), tie_primitive.astype(np.int64)))  # ties: distance 0
    near_flat = np.concatenate([f[0] for f in found])
    near_distance = np.concatenate([f[1] for f in found])
    near_id = np.concatenate([f[2] for f in found]).astype(np.int32)
    best = np.full(pixels, np.inf)
    nearest = np.full(pixels, -1, np.int32)
    np.minimum.at(best, near_flat, near_distance)
    winner = near_distance == best[near_flat]
    np.maximum.at(nearest, near_flat[winner], near_id[winner])  # equal distances: the highest id
    return best, nearest


# --- per-pixel bookkeeping (reports.geometry_oracle's _shared_edges, _accumulate and _depth_order in C++) ---------


def accumulate(
    flat: npt.NDArray[np.int64], values: IntArray, count: IntArray, least: IntArray, greatest: IntArray
) -> None:
    """In place, per pixel over the (flat, value) pairs: count += 1, least = min, greatest = max."""
    if len(flat):
        count += np.bincount(flat, minlength=len(count)).astype(np.int32)
    np.minimum.at(least, flat, values)
    np.maximum.at(greatest, flat, values)


def shared_edges(triangles: FloatArray, usable: BoolArray) -> tuple[BoolArray, FloatArray]:
    """[T, 3]: edge k of each usable triangle has the same two endpoints as an edge of another one; and those
    edges [S, 2, 2], each once, in the order of their first appearance, endpoints in (x, y) order."""
    count = len(triangles)
    if count == 0:
        return np.zeros((0, 3), bool), np.zeros((0, 2, 2))
    keys = undirected_edge_keys(triangles)
    valid = np.flatnonzero(np.repeat(usable, 3))
    inverse, counts, first_row = _equal_rows(keys[valid])
    shared = np.zeros(3 * count, bool)
    shared[valid] = counts[inverse] >= 2
    edges = keys[valid[np.sort(first_row[counts >= 2])]].reshape(-1, 2, 2)
    return shared.reshape(count, 3), np.asarray(edges, np.float64)


def depth_order(
    rows: tuple[npt.NDArray[np.int64], IntArray, FloatArray] | None,
    last_inside: IntArray,
    inside_count: IntArray,
) -> tuple[IntArray, FloatArray]:
    """Per pixel, the triangle nearest the camera among those strictly containing the centre (in 2D the last
    drawn, which overwrites the others) and the relative gap (z2 - z1) / |z1| to the next one; equal depths go
    by id."""
    pixels = len(last_inside)
    front = np.where(inside_count > 0, last_inside, -1).astype(np.int32)
    gap = np.full(pixels, np.inf)
    if rows is None or not len(rows[0]):
        return front, gap
    flat, ids, z = rows
    nearest_z = np.full(pixels, np.inf)
    np.minimum.at(nearest_z, flat, z)
    level = z == nearest_z[flat]
    first = np.full(pixels, np.iinfo(np.int32).max, np.int32)
    np.minimum.at(first, flat[level], ids[level])
    seen = np.bincount(flat, minlength=pixels) > 0
    front[seen] = first[seen]
    rest = ids != first[flat]
    next_z = np.full(pixels, np.inf)
    np.minimum.at(next_z, flat[rest], z[rest])
    two = np.flatnonzero(seen & (inside_count > 1))
    gap[two] = (next_z[two] - nearest_z[two]) / np.maximum(np.abs(nearest_z[two]), 1e-300)
    return front, gap


def _mix(word: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """SplitMix64's finaliser: every bit of the word reaches every bit of the hash."""
    word = (word ^ (word >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    word = (word ^ (word >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return np.asarray(word ^ (word >> np.uint64(31)), np.uint64)


def _equal_rows(rows: FloatArray) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Groups of rows [N, 4] equal as bytes: each row's group, each group's size and its first row (the groups in
    no particular order). Rows are sorted by a hash of their bytes, then neighbours compared; a collision between
    different rows (never seen) falls back to np.unique."""
    bits = np.ascontiguousarray(rows, np.float64).view(np.uint64)
    if not len(bits):
        none = np.zeros(0, np.int64)
        return none, none, none
    code = _mix(bits[:, 0])
    for column in range(1, 4):
        code = _mix(code ^ bits[:, column])
    order = np.argsort(code)
    code, bits = code[order], bits[order]
    new = np.ones(len(code), bool)
    new[1:] = code[1:] != code[:-1]
    if not (new[1:] | (bits[1:] == bits[:-1]).all(axis=1)).all():
        void = np.ascontiguousarray(rows, np.float64).view(np.dtype((np.void, 32))).reshape(-1)
        _, first, inverse, counts = np.unique(void, return_index=True, return_inverse=True, return_counts=True)
        return inverse.astype(np.int64), counts.astype(np.int64), first.astype(np.int64)
    group = np.cumsum(new) - 1
    inverse = np.empty(len(code), np.int64)
    inverse[order] = group
    starts = np.flatnonzero(new)
    counts = np.diff(np.append(starts, len(code)))
    return inverse, counts, np.minimum.reduceat(order, starts)
