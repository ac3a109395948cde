"""The knobs a user trades speed for accuracy with: one table, from which the command-line options, results.json,
the bench's labels, the report's description and the mapping onto the C++ core's enums all derive; and the
named presets (`--mode`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, fields
from typing import Any


@dataclass(frozen=True)
class Knob:
    """One knob of the CPU renderer.

    name: the RenderKnobs field (the CLI option is `--name` with dashes).
    values: the legal values.
    default: the lab's value (None for interpolation: the scene's own).
    help: the CLI help.
    cpp: the C++ enum the value maps onto (the binding's name), and per value its member; empty where the core
        takes the value itself (subpixel bits) or a flag (scalar: single precision or not).
    label: the bench's short label of a value, or None where the lab's value is not shown.
    phrase: the report's words for a value, or None where the lab's value is not shown.
    """

    name: str
    values: tuple[Any, ...]
    default: Any
    help: str
    cpp: tuple[str, dict[Any, str]] | None
    label: Callable[[Any], str | None]
    phrase: Callable[[Any], str | None]

    @property
    def option(self) -> str:
        return "--" + self.name.replace("_", "-")


def _unless(default: Any, text: Callable[[Any], str]) -> Callable[[Any], str | None]:
    return lambda value: None if value == default else text(value)


KNOBS: tuple[Knob, ...] = (
    Knob(
        "raster", ("lab", "halfspace"), "lab", "lab (Bresenham + column scanline) or halfspace",
        ("RasterMode", {"lab": "LAB", "halfspace": "HALFSPACE"}),
        label=lambda v: v, phrase=lambda v: "lab raster" if v == "lab" else "half-space raster",
    ),
    Knob(
        "subpixel_bits", (4, 8, 16), 8, "half-space fixed point", None,
        label=lambda v: str(v), phrase=lambda v: f"{v} subpixel bits",
    ),
    # None: the scene's own interpolation.
    Knob(
        "interpolation", (None, "incremental", "barycentric", "perspective"), None,
        "override the scenes' colour and depth interpolation",
        ("TriangleFill", {"incremental": "INCREMENTAL", "barycentric": "BARYCENTRIC", "perspective": "PERSPECTIVE"}),
        label=_unless(None, str), phrase=_unless(None, lambda v: f"{v} interpolation"),
    ),
    Knob(
        "depth", ("view_z", "window_z"), "view_z", "view_z (the lab) or window_z (GL)",
        ("DepthMode", {"view_z": "VIEW_Z", "window_z": "WINDOW_Z"}),
        label=_unless("view_z", str), phrase=_unless("view_z", str),
    ),
    Knob(
        "depth_format", ("float", "unorm24"), "float", "float (the lab) or unorm24 (GL's usual)",
        ("DepthFormat", {"float": "FLOAT32", "unorm24": "UNORM24"}),
        label=_unless("float", str), phrase=_unless("float", str),
    ),
    Knob(
        "scalar", ("double", "float"), "double", "set-up and interpolation in double (default) or float", None,
        label=_unless("double", str), phrase=_unless("double", lambda v: f"{v} arithmetic"),
    ),
    Knob(
        "shading", ("vertex", "fragment"), "vertex", "light per vertex (Gouraud, default) or per fragment",
        ("ShadingMode", {"vertex": "PER_VERTEX", "fragment": "PER_FRAGMENT"}),
        label=_unless("vertex", lambda v: "per-fragment"), phrase=_unless("vertex", lambda v: "per-fragment shading"),
    ),
)  # fmt: skip
KNOB = {knob.name: knob for knob in KNOBS}

RASTERS: tuple[str, ...] = KNOB["raster"].values
SUBPIXEL_BITS: tuple[int, ...] = KNOB["subpixel_bits"].values
INTERPOLATIONS: tuple[str, ...] = KNOB["interpolation"].values[1:]
DEPTHS: tuple[str, ...] = KNOB["depth"].values
DEPTH_FORMATS: tuple[str, ...] = KNOB["depth_format"].values
SCALARS: tuple[str, ...] = KNOB["scalar"].values
SHADINGS: tuple[str, ...] = KNOB["shading"].values


@dataclass(frozen=True)
class RenderKnobs:
    """How the CPU renderer draws, whatever the scene (each field one knob of KNOBS).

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
        for knob in KNOBS:
            value = getattr(self, knob.name)
            if value not in knob.values:
                legal = ", ".join(str(v) for v in knob.values if v is not None)
                raise ValueError(f"{knob.name} must be one of {legal}, got {value!r}")

    def interpolation_for(self, scene_interpolation: str) -> str:
        return self.interpolation or scene_interpolation

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def describe(self) -> str:
        """The knobs in words, for the report: what differs from the lab's choices."""
        phrases = {knob.name: knob.phrase(getattr(self, knob.name)) for knob in KNOBS}
        head = str(phrases["raster"])
        if self.raster == "halfspace":
            head += f", {phrases['subpixel_bits']}"
        depth = None
        if (self.depth, self.depth_format) != (KNOB["depth"].default, KNOB["depth_format"].default):
            depth = f"{self.depth} depth ({self.depth_format})"
        rest = [phrases["interpolation"], depth, phrases["scalar"], phrases["shading"]]
        return ", ".join([head, *(p for p in rest if p)])

    def label(self) -> str:
        """The bench's short label: raster (with bits for the half-space one), interpolation, then what differs."""
        labels = {knob.name: knob.label(getattr(self, knob.name)) for knob in KNOBS}
        text = str(labels["raster"]) + (f"/{labels['subpixel_bits']}" if self.raster == "halfspace" else "")
        if labels["interpolation"]:  # None: the scenes' own
            text += f" {labels['interpolation']}"
        if labels["depth"] or labels["depth_format"]:
            text += f" {self.depth}/{self.depth_format}"
        for name in ("scalar", "shading"):
            if labels[name]:
                text += f" {labels[name]}"
        return text


def cpp_value(knob_name: str, value: Any, module: Any) -> Any:
    """The C++ enum member a knob's value maps onto, looked up in the binding module by the table's names."""
    cpp = KNOB[knob_name].cpp
    if cpp is None:
        raise ValueError(f"knob {knob_name!r} has no C++ enum")
    enum_name, members = cpp
    return getattr(getattr(module, enum_name), members[value])


def knob_fields() -> tuple[str, ...]:
    """RenderKnobs' fields, which are the table's knobs in order (a test checks they agree)."""
    return tuple(f.name for f in fields(RenderKnobs))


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
