"""The knobs a user trades speed for accuracy with, and their named presets (`--mode`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

RASTERS = ("lab", "halfspace")
SUBPIXEL_BITS = (4, 8, 16)
INTERPOLATIONS = ("incremental", "barycentric", "perspective")
DEPTHS = ("view_z", "window_z")
DEPTH_FORMATS = ("float", "unorm24")
SCALARS = ("double", "float")
SHADINGS = ("vertex", "fragment")


@dataclass(frozen=True)
class RenderKnobs:
    """How the CPU renderer draws, whatever the scene.

    raster: "lab" (Bresenham edges, column scanline, integer vertices) or "halfspace" (GL's pixel-centre rule,
        vertices in fixed point, llvmpipe's fill convention, primitives clipped as Mesa clips them).
    subpixel_bits: the half-space rasterizer's fixed point (llvmpipe: 8).
    interpolation: None (the scene's own), "incremental" (the lab's two linear steps), "barycentric" (direct,
        in screen space: GL's noperspective) or "perspective" (perspective-correct: GL's smooth), for colours
        and the lab's view z; 2D stages have no perspective and treat it as barycentric.
    depth: "view_z" (the lab: view z interpolated like colour, tested 0 < z < zbuffer) or "window_z" (GL: NDC z
        mapped to [0, 1] by glDepthRange, interpolated affinely in screen space).
    depth_format: "float" (the lab's float z-buffer) or "unorm24" (GL's 24-bit integer buffer).
    scalar: "double" or "float": the arithmetic of triangle set-up and interpolation.
    shading: "vertex" (Gouraud, the lab) or "fragment" (the lab's model at every fragment, from the interpolated
        normal and position).
    """

    raster: str = "lab"
    subpixel_bits: int = 8
    interpolation: str | None = None
    depth: str = "view_z"
    depth_format: str = "float"
    scalar: str = "double"
    shading: str = "vertex"

    def __post_init__(self) -> None:
        if self.raster not in RASTERS:
            raise ValueError(f"raster must be one of {', '.join(RASTERS)}, got {self.raster!r}")
        if self.subpixel_bits not in SUBPIXEL_BITS:
            raise ValueError(f"subpixel_bits must be one of {SUBPIXEL_BITS}, got {self.subpixel_bits}")
        if self.interpolation is not None and self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {self.interpolation!r}")
        if self.depth not in DEPTHS:
            raise ValueError(f"depth must be one of {', '.join(DEPTHS)}, got {self.depth!r}")
        if self.shading not in SHADINGS:
            raise ValueError(f"shading must be one of {', '.join(SHADINGS)}, got {self.shading!r}")
        if self.scalar not in SCALARS:
            raise ValueError(f"scalar must be one of {', '.join(SCALARS)}, got {self.scalar!r}")
        if self.depth_format not in DEPTH_FORMATS:
            raise ValueError(f"depth_format must be one of {', '.join(DEPTH_FORMATS)}, got {self.depth_format!r}")

    def interpolation_for(self, scene_interpolation: str) -> str:
        return self.interpolation or scene_interpolation

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def describe(self) -> str:
        parts = ["lab raster" if self.raster == "lab" else f"half-space raster, {self.subpixel_bits} subpixel bits"]
        if self.interpolation is not None:
            parts.append(f"{self.interpolation} interpolation")
        if (self.depth, self.depth_format) != ("view_z", "float"):
            parts.append(f"{self.depth} depth ({self.depth_format})")
        if self.scalar != "double":
            parts.append(f"{self.scalar} arithmetic")
        if self.shading != "vertex":
            parts.append("per-fragment shading")
        return ", ".join(parts)


# The presets. "gl-exact" is the closest to GL: llvmpipe's coverage pixel for pixel. "fast" is the quickest
# combination measured (`crosscheck bench`, CGAL's armadillo 500x500 on the 2-core build machine: 33.9 ms
# against 37.4 ms for gl-exact and 58 ms for the lab's) that keeps every library scene within its stage's
# tolerance: the half-space rasterizer (no per-column scanline buffer), screen-space weights in float.
MODES: dict[str, RenderKnobs] = {
    "lab": RenderKnobs(),
    "gl-exact": RenderKnobs(raster="halfspace", subpixel_bits=8),
    "fast": RenderKnobs(raster="halfspace", subpixel_bits=8, interpolation="barycentric", scalar="float"),
}
DEFAULT_KNOBS = MODES["lab"]
