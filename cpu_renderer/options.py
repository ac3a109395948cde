"""The knobs a user trades speed for accuracy with, and their named presets (`--mode`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

RASTERS = ("lab", "halfspace")
SUBPIXEL_BITS = (4, 8, 16)


@dataclass(frozen=True)
class RenderKnobs:
    """How the CPU renderer draws, whatever the scene.

    raster: "lab" (Bresenham edges, column scanline, integer vertices) or "halfspace" (GL's pixel-centre rule,
        vertices in fixed point, llvmpipe's fill convention, primitives clipped as Mesa clips them).
    subpixel_bits: the half-space rasterizer's fixed point (llvmpipe: 8).
    """

    raster: str = "lab"
    subpixel_bits: int = 8

    def __post_init__(self) -> None:
        if self.raster not in RASTERS:
            raise ValueError(f"raster must be one of {', '.join(RASTERS)}, got {self.raster!r}")
        if self.subpixel_bits not in SUBPIXEL_BITS:
            raise ValueError(f"subpixel_bits must be one of {SUBPIXEL_BITS}, got {self.subpixel_bits}")

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def describe(self) -> str:
        if self.raster == "lab":
            return "lab raster"
        return f"half-space raster, {self.subpixel_bits} subpixel bits"


# The presets. "gl-exact" is the closest to GL: llvmpipe's coverage pixel for pixel.
MODES: dict[str, RenderKnobs] = {
    "lab": RenderKnobs(),
    "gl-exact": RenderKnobs(raster="halfspace", subpixel_bits=8),
}
DEFAULT_KNOBS = MODES["lab"]
