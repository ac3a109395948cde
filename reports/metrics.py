"""The numbers of a comparison: SSIM, the depth buffers' difference, and the silhouettes of two frames."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from reports.classify import UNKNOWN_PRIMITIVE, drawn_by_flagged
from reports.reductions import any_of, channel_mean


@dataclass
class DepthComparison:
    """The two depth buffers (the lab's view z) where both sides drew the same primitive."""

    compared: int  # pixels where both drew the same primitive
    max_error: float  # view-space units
    max_relative: float  # |dz| / z
    median_relative: float
    tolerance: float  # the relative error allowed (inf: reported, not judged)
    error_map: npt.NDArray[np.float32] = field(repr=False)  # relative error, NaN where not compared

    @property
    def passed(self) -> bool:
        return self.max_relative <= self.tolerance

    def metrics(self) -> dict[str, Any]:
        return {
            "compared_pixels": self.compared,
            "max_error": self.max_error,
            "max_relative_error": self.max_relative,
            "median_relative_error": self.median_relative,
            "relative_tolerance": None if math.isinf(self.tolerance) else self.tolerance,  # None: not judged
            "passed": self.passed,
        }


def compare_depth(
    candidate: Frame,
    reference: Frame,
    tolerance: float,
    depth_floor: float = 1.0,
    degenerate: npt.NDArray[np.bool_] | None = None,
) -> DepthComparison | None:
    """The depths where both drew the same primitive, relative to the depth (or absolute below `depth_floor`:
    window z lies in [0, 1] and reaches 0 at the near plane). `degenerate` [P]: primitives of no area on screen,
    whose depth is not compared: interpolation over a zero (or, after a driver's own transform of the snapped
    vertices, a rounding-sized) area is undefined, and softpipe extrapolates it by 0.2% on the chinese dragon."""
    if candidate.depth is None or reference.depth is None:
        return None
    a_ids, b_ids = candidate.primitive_id, reference.primitive_id
    both = np.isfinite(candidate.depth) & np.isfinite(reference.depth)
    if degenerate is not None and degenerate.any():
        for ids in (a_ids, b_ids):
            if ids is not None:
                both &= ~drawn_by_flagged(ids, degenerate)
    if a_ids is not None and b_ids is not None:
        # A side that drew a primitive it does not name (-2: pyrender's mesh node) matches the other side.
        same = (
            (a_ids == b_ids)
            | ((a_ids == UNKNOWN_PRIMITIVE) & (b_ids >= 0))
            | ((b_ids == UNKNOWN_PRIMITIVE) & (a_ids >= 0))
        )
        both &= same & ((a_ids >= 0) | (b_ids >= 0))
    a = candidate.depth.astype(np.float64)
    b = reference.depth.astype(np.float64)
    error = np.full(a.shape, np.nan)
    error[both] = np.abs(a[both] - b[both])
    relative = np.where(both, error / np.maximum(np.abs(b), depth_floor), np.nan)
    count = int(both.sum())
    return DepthComparison(
        compared=count,
        max_error=float(np.nanmax(error)) if count else 0.0,
        max_relative=float(np.nanmax(relative)) if count else 0.0,
        median_relative=float(np.nanmedian(relative)) if count else 0.0,
        tolerance=tolerance,
        error_map=relative.astype(np.float32),
    )


def ssim(a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8]) -> tuple[float | None, npt.NDArray[np.float64] | None]:
    """SSIM over RGB with an explicit data range; the window shrinks (odd, >= 3) to fit small images."""
    if a.shape != b.shape:
        raise ValueError(f"SSIM needs images of the same shape, got {a.shape} and {b.shape}")
    side = min(a.shape[0], a.shape[1])
    if side < 3:
        return None, None
    win_size = min(7, side if side % 2 == 1 else side - 1)
    # Imported here: scikit-image and SciPy take 0.6 s, and the run's main process (which never compares) loads
    # this module.
    from skimage.metrics import structural_similarity

    # Where both images' windows are equal the local SSIM is exactly 1 (its numerator's terms equal its
    # denominator's), so only the box around the differing pixels is computed, widened so that no window reaching
    # past the box holds a difference; the rest of the map is 1.
    height, width = a.shape[:2]
    rows, cols = np.nonzero(any_of(a != b))
    if not len(rows):
        return 1.0, np.ones((height, width))
    margin = 2 * win_size
    y0, y1 = max(0, int(rows.min()) - margin), min(height, int(rows.max()) + 1 + margin)
    x0, x1 = max(0, int(cols.min()) - margin), min(width, int(cols.max()) + 1 + margin)
    # In float32 (scikit-image computes in the input's float type): SSIM is information here, never a verdict,
    # and float32 halves its cost for a value within 1e-7 of float64's (its map within 2e-4).
    _, part = structural_similarity(  # type: ignore[no-untyped-call]
        a[y0:y1, x0:x1].astype(np.float32),
        b[y0:y1, x0:x1].astype(np.float32),
        data_range=255,
        channel_axis=-1,
        win_size=win_size,
        full=True,
    )
    full = np.ones(a.shape, np.float64)
    full[y0:y1, x0:x1] = part
    pad = (win_size - 1) // 2  # scikit-image's mean leaves out the windows that reach past the image
    value = float(full[pad : height - pad, pad : width - pad].mean())
    return value, channel_mean(full)


def silhouettes(
    candidate: Frame, reference: Frame, background: tuple[int, int, int] | None = None
) -> tuple[Frame, Frame]:
    """Both frames as coverage images: white where drawn, black where empty, and on the reference grey where
    the two sides drew different known primitives (a visible-surface difference). Depth and ids are kept. A
    candidate with neither ids nor depth (an external program's image) is drawn where its colour is not the
    scene's `background`, and where it shows the background colour over the reference's coverage (a white texel,
    an unlit face: it may have drawn there), so only what it drew outside the reference's coverage counts;
    without a background, everywhere."""

    def drawn(frame: Frame) -> npt.NDArray[np.bool_] | None:
        if frame.primitive_id is not None:
            return np.asarray(frame.primitive_id != -1)
        if frame.depth is not None:
            return np.asarray(np.isfinite(frame.depth))
        return None

    b = drawn(reference)
    if b is None:
        b = np.ones(reference.color.shape[:2], bool)
    a = drawn(candidate)
    if a is None:
        if background is None:
            a = np.ones(candidate.color.shape[:2], bool)
        else:
            a = np.asarray(np.any(candidate.color != np.array(background, np.uint8), axis=2) | b)

    def image(mask: npt.NDArray[np.bool_], other: npt.NDArray[np.bool_] | None = None) -> npt.NDArray[np.uint8]:
        out = np.where(mask[..., None], np.uint8(255), np.uint8(0)).repeat(3, axis=2).astype(np.uint8)
        if other is not None:
            out[other] = 160
        return out

    other = None
    if candidate.primitive_id is not None and reference.primitive_id is not None:
        ids_a, ids_b = candidate.primitive_id, reference.primitive_id
        other = a & b & (ids_a >= 0) & (ids_b >= 0) & (ids_a != ids_b)
    return (
        Frame(image(a), candidate.depth, candidate.primitive_id, candidate.timings),
        Frame(image(b, other), reference.depth, reference.primitive_id, reference.timings),
    )
