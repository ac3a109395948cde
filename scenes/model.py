"""The scene model: what a scene asks the renderers to draw, and nothing more."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

STAGES = (
    "lines",
    "triangles",
    "interpolation",
    "zbuffer",
    "projection",
    "shading",
    "mesh",
    "programmable",
    "texture",
    "extremes",
)
TOLERANCE_MODELS = ("exact", "lsb", "edge", "deviation")
INTERPOLATIONS = ("barycentric", "incremental")

RGB = tuple[int, int, int]
Point2D = tuple[int, int]


@dataclass(frozen=True)
class Line2D:
    """A segment between two pixel centres, its colour interpolated from `colors[0]` to `colors[1]`."""

    start: Point2D
    end: Point2D
    colors: tuple[RGB, RGB]


@dataclass(frozen=True)
class Triangle2D:
    """A triangle with pixel-centre vertices; `flat` when it has one colour for all three vertices."""

    vertices: tuple[Point2D, Point2D, Point2D]
    colors: tuple[RGB, RGB, RGB]
    flat: bool


@dataclass(frozen=True)
class Tolerance:
    """A named tolerance model: `lsb` is the per-channel deviation allowed on pixels the model does not excuse."""

    model: str
    lsb: int = 0
    reason: str = ""

    def describe(self) -> str:
        text = self.model if self.lsb == 0 else f"{self.model} (±{self.lsb} LSB)"
        return text


@dataclass(frozen=True)
class Scene:
    """A validated scene. Primitive ids are assigned in drawing order: triangles first, then lines."""

    name: str
    stage: str
    size: tuple[int, int]  # (width, height)
    background: RGB = (255, 255, 255)
    description: str = ""
    interpolation: str = "barycentric"
    lines: tuple[Line2D, ...] = ()
    triangles: tuple[Triangle2D, ...] = ()
    tolerance: Tolerance | None = None
    path: Path | None = field(default=None, compare=False)

    @property
    def id(self) -> str:
        """A stable identifier: stage/file-stem for library scenes."""
        if self.path is not None:
            return f"{self.stage}/{self.path.stem}"
        return f"{self.stage}/{self.name}"

    @property
    def width(self) -> int:
        return self.size[0]

    @property
    def height(self) -> int:
        return self.size[1]

    @property
    def needs_depth(self) -> bool:
        """2D stages have no depth buffer on either side."""
        return self.stage not in ("lines", "triangles", "interpolation")

    @property
    def primitive_count(self) -> int:
        return len(self.triangles) + len(self.lines)

    def triangle_arrays(self) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.uint8]]:
        """Vertices int32 [T, 3, 2] and colours uint8 [T, 3, 3]."""
        xy = np.array([t.vertices for t in self.triangles], dtype=np.int32).reshape(-1, 3, 2)
        rgb = np.array([t.colors for t in self.triangles], dtype=np.uint8).reshape(-1, 3, 3)
        return xy, rgb

    def line_arrays(self) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.uint8]]:
        """Endpoints int32 [L, 2, 2] and colours uint8 [L, 2, 3]."""
        xy = np.array([(ln.start, ln.end) for ln in self.lines], dtype=np.int32).reshape(-1, 2, 2)
        rgb = np.array([ln.colors for ln in self.lines], dtype=np.uint8).reshape(-1, 2, 3)
        return xy, rgb

    @property
    def all_flat(self) -> bool:
        return all(t.flat for t in self.triangles)

    def resolved(self) -> dict[str, Any]:
        """The scene with every default filled in, as handed to external candidates as JSON."""
        return {
            "scene": {
                "name": self.name,
                "stage": self.stage,
                "description": self.description,
                "size": list(self.size),
                "background": list(self.background),
                "interpolation": self.interpolation,
                "source": str(self.path.resolve()) if self.path else None,
            },
            "triangles": [
                {
                    "vertices": [list(v) for v in t.vertices],
                    "colors": [list(c) for c in t.colors],
                    "flat": t.flat,
                }
                for t in self.triangles
            ],
            "lines": [
                {"from": list(ln.start), "to": list(ln.end), "colors": [list(c) for c in ln.colors]}
                for ln in self.lines
            ],
            "primitive_order": "triangles first, then lines; ids count from 0 in that order",
        }
