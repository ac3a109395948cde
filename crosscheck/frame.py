"""Frame: what every renderer returns, the CPU renderer and the OpenGL references alike."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt


@dataclass
class Frame:
    """One rendered image and its side buffers.

    color: uint8 [H, W, 3], row 0 at the top.
    depth: float32 [H, W], +inf where nothing was drawn; None when the scene has no depth stage (a 2D scene
        gets no depth buffer on either side).
    primitive_id: int32 [H, W], the index of the primitive that wrote each pixel, -1 where empty; None when
        the renderer cannot report it (an external candidate program).
    timings: seconds per named step (e.g. "raster").
    texcoords: float64 [H, W, 2], the (u, v) each pixel sampled, NaN where none; only from the CPU renderer,
        for textured scenes (the comparison tells texel boundaries by them).
    """

    color: npt.NDArray[np.uint8]
    depth: npt.NDArray[np.float32] | None = None
    primitive_id: npt.NDArray[np.int32] | None = None
    timings: dict[str, float] = field(default_factory=dict)
    texcoords: npt.NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        if self.color.dtype != np.uint8 or self.color.ndim != 3 or self.color.shape[2] != 3:
            raise ValueError(f"Frame.color must be uint8 [H, W, 3], got {self.color.dtype} {self.color.shape}")
        hw = self.color.shape[:2]
        if self.depth is not None and (self.depth.dtype != np.float32 or self.depth.shape != hw):
            raise ValueError(f"Frame.depth must be float32 {hw}, got {self.depth.dtype} {self.depth.shape}")
        if self.primitive_id is not None and (self.primitive_id.dtype != np.int32 or self.primitive_id.shape != hw):
            raise ValueError(
                f"Frame.primitive_id must be int32 {hw}, got {self.primitive_id.dtype} {self.primitive_id.shape}"
            )

    @property
    def size(self) -> tuple[int, int]:
        """(width, height)."""
        return self.color.shape[1], self.color.shape[0]
