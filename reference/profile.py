"""The driver profile: which OpenGL implementation draws the reference, what its shading language offers, and how
its rasterizer breaks ties -- measured once on a probe pattern, since the judge needs the rule actually applied
(DESIGN.md 4b), not the one a name promises.

The probe draws into a 16 x 16 framebuffer, in the harness's frame (x right, y down, pixel (i, j) centred at
(i + 1/2, j + 1/2)), triangles with one edge running exactly through a row, a column or a diagonal of pixel
centres, once with the interior on each side of that edge and in both windings. 16 is a power of two, so the clip
coordinates X / 8 - 1 and the viewport's (x + 1) * 8 are exact in float32: every probe centre lies exactly on the
edge whatever the implementation computes in float32. Which side takes the centres is the tie rule (GL 4.5
14.6.1 leaves it to the implementation as long as a shared edge goes to exactly one side):

- "gl-llvmpipe": llvmpipe's rule (lp_setup_tri.c with bottom_edge_rule 0, as GL renders into a framebuffer
  object, y up): a left edge takes its centres, and a horizontal edge with the interior *above* it in our rows
  (the triangle's bottom edge on screen) takes them; cpu_renderer's gl-exact mode and reports.geometry_oracle's
  `taken_gl` apply it.
- "d3d-top-left": Direct3D's top-left rule in our rows (y down): a left edge, or a horizontal edge with the
  interior *below* it (a top edge).
- "unknown": anything else; `ties` keeps what was seen, and `ties_legal` says whether it still gives every probe
  edge to exactly one side in either winding (softpipe's does: it takes the centres on a horizontal edge for the
  triangle above it, as llvmpipe does, but on the others for the triangle to their left -- right edges).

Subpixel precision is measured on the same pattern: a vertical edge that takes its tie is moved off the centres
by 0.75 * 2^-k pixel, away from the interior. An implementation that snaps vertices to a grid of 2^-b pixel,
rounding to nearest, still sees the offset for k <= b and snaps it back onto the centres (the tie again) for
k > b; one that keeps float positions sees every offset tried.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np
import numpy.typing as npt

TIE_RULES = ("gl-llvmpipe", "d3d-top-left", "unknown")
# The side of each probe edge that takes its centres under each known rule: the interior above or below a
# horizontal edge in our rows, right or left of the others (a left edge has the interior on its right).
_RULE_PATTERNS: dict[str, dict[str, str]] = {
    "gl-llvmpipe": {"horizontal": "above", "vertical": "right", "diagonal": "right", "antidiagonal": "right"},
    "d3d-top-left": {"horizontal": "below", "vertical": "right", "diagonal": "right", "antidiagonal": "right"},
}
# The finest offset tried is 0.75 * 2^-16 pixel: still exact in float32 at the probe's coordinates, and finer
# than any fixed-point grid an implementation is known to use (llvmpipe 8 bits, D3D 8, GL's minimum 4).
_SUBPIXEL_TRIED = 16
_SIZE = 16

_VERTEX = """
#version 330 core
in vec2 in_clip;
void main() {
    gl_Position = vec4(in_clip, 0.0, 1.0);
}
"""
_FRAGMENT = """
#version 330 core
out vec4 f_color;
void main() {
    f_color = vec4(1.0);
}
"""
# Reads gl_PrimitiveID with no geometry shader (GL 3.2 allows it): softpipe drops such draws altogether.
_FRAGMENT_PRIMITIVE_ID = """
#version 330 core
out vec4 f_color;
void main() {
    f_color = vec4(1.0, float(gl_PrimitiveID + 1) / 255.0, 0.0, 1.0);
}
"""

Point = tuple[float, float]


@dataclass(frozen=True)
class DriverProfile:
    """What the reference knows of the implementation it draws with.

    driver: "llvmpipe", "softpipe", "zink" or "other" (a GPU driver: NVIDIA, AMD, Intel...), from GL_RENDERER.
    rasterizer: whose triangle setup draws: "llvmpipe" (llvmpipe itself, and zink over lavapipe, which shares it),
        "softpipe", or "other".
    gl_version, glsl_version: as moderngl reports them (e.g. 450); GL 3.3 and later number GLSL as GL.
    tie_rule: the measured rule, one of TIE_RULES; `ties` the observed side per probe edge (see the module);
        `ties_legal`: each probe edge went to exactly one side, whatever the winding (no crack, no double hit).
    subpixel_bits: b where vertices snap to a 2^-b pixel grid (llvmpipe: 8); None where no snapping was seen down
        to 2^-16 pixel (float positions).
    fragment_primitive_id: a fragment shader may read gl_PrimitiveID without a geometry shader (softpipe: no).
    max_samples: GL_MAX_SAMPLES (softpipe: 1, no multisampled renderbuffers).
    """

    driver: str
    rasterizer: str
    renderer: str
    version: str
    gl_version: int
    glsl_version: int
    tie_rule: str
    ties: tuple[tuple[str, str], ...]
    ties_legal: bool
    subpixel_bits: int | None
    fragment_primitive_id: bool
    max_samples: int

    @property
    def snaps(self) -> bool:
        """Whether vertex positions are snapped to a fixed-point grid before coverage is decided."""
        return self.subpixel_bits is not None

    @property
    def doubles(self) -> bool:
        """GLSL 4.10: double-precision uniforms and vertex inputs (the reference's exact 3D path)."""
        return self.glsl_version >= 410

    def as_dict(self) -> dict[str, Any]:
        return {
            "driver": self.driver,
            "rasterizer": self.rasterizer,
            "renderer": self.renderer,
            "version": self.version,
            "gl_version": self.gl_version,
            "glsl_version": self.glsl_version,
            "tie_rule": self.tie_rule,
            "ties": dict(self.ties),
            "ties_legal": self.ties_legal,
            "subpixel_bits": self.subpixel_bits,
            "snaps": self.snaps,
            "fragment_primitive_id": self.fragment_primitive_id,
            "max_samples": self.max_samples,
        }


def identify(renderer: str) -> tuple[str, str]:
    """(driver, rasterizer) from GL_RENDERER: "llvmpipe (LLVM 15.0.6, 256 bits)", "softpipe",
    "zink (llvmpipe (LLVM 15.0.6, 256 bits))" or "zink Vulkan 1.3(llvmpipe ...)" (lavapipe names its device
    llvmpipe too), anything else a GPU's own driver."""
    text = renderer.lower()
    if text.startswith("zink"):
        return "zink", "llvmpipe" if "llvmpipe" in text or "lavapipe" in text else "other"
    if text.startswith("llvmpipe"):
        return "llvmpipe", "llvmpipe"
    if text.startswith("softpipe"):
        return "softpipe", "softpipe"
    return "other", "other"


def classify_ties(ties: dict[str, str]) -> str:
    """The name of the rule the observed pattern follows, or "unknown"."""
    for name, pattern in _RULE_PATTERNS.items():
        if ties == pattern:
            return name
    return "unknown"


# Each probe edge: its two ends, the third vertex on each side, and the centres on the edge that are checked
# (away from the ends, where the other edges pass). The ends and third vertices are not pixel centres.
_EDGES: dict[str, tuple[Point, Point, dict[str, Point], list[tuple[int, int]]]] = {
    "horizontal": ((2.0, 8.5), (14.0, 8.5), {"above": (8.25, 1.25), "below": (8.25, 15.75)},
                   [(x, 8) for x in range(4, 12)]),
    "vertical": ((8.5, 2.0), (8.5, 14.0), {"right": (15.75, 8.25), "left": (1.25, 8.25)},
                 [(8, y) for y in range(4, 12)]),
    "diagonal": ((2.0, 2.0), (14.0, 14.0), {"right": (14.0, 2.0), "left": (2.0, 14.0)},
                 [(k, k) for k in range(4, 12)]),
    "antidiagonal": ((2.0, 14.0), (14.0, 2.0), {"right": (14.0, 14.0), "left": (2.0, 2.0)},
                     [(k, 15 - k) for k in range(4, 12)]),
}  # fmt: skip


class _Probe:
    """One small framebuffer and program; `coverage` draws one triangle and says which pixels it covered."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT)
        self.color = ctx.renderbuffer((_SIZE, _SIZE), components=4)
        self.fbo = ctx.framebuffer(color_attachments=[self.color])

    def coverage(self, triangle: list[Point], program: moderngl.Program | None = None) -> npt.NDArray[np.uint8]:
        """The red and green channels [H, W, 2] after drawing `triangle` (our frame) on black, rows top first."""
        ctx = self.ctx
        window = np.array(triangle, np.float64)
        # Exact for a 16-pixel framebuffer: X / 8 - 1, and y flipped (GL's window y grows upwards).
        clip = np.stack([window[:, 0] / (_SIZE / 2) - 1.0, 1.0 - window[:, 1] / (_SIZE / 2)], axis=1)
        program = program or self.program
        vbo = ctx.buffer(clip.astype(np.float32).tobytes())
        vao = ctx.vertex_array(program, [(vbo, "2f", "in_clip")])
        try:
            self.fbo.use()
            ctx.viewport = (0, 0, _SIZE, _SIZE)
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
            self.fbo.clear(0.0, 0.0, 0.0, 1.0)
            vao.render(moderngl.TRIANGLES)
            data = np.frombuffer(self.fbo.read(components=4, alignment=1), np.uint8)
        finally:
            vao.release()
            vbo.release()
        return data.reshape(_SIZE, _SIZE, 4)[::-1, :, :2].copy()

    def covered(self, triangle: list[Point], centres: list[tuple[int, int]]) -> bool | None:
        """True when every centre is covered, False when none is, None when some are."""
        red = self.coverage(triangle)[..., 0]
        hits = [bool(red[y, x] > 127) for x, y in centres]
        return True if all(hits) else False if not any(hits) else None

    def release(self) -> None:
        for thing in (self.fbo, self.color, self.program):
            thing.release()


def _side_taking(probe: _Probe, edge: str) -> str:
    """Which side's triangle covers the centres on `edge`: a side name, "both", "neither", or "mixed" (some
    centres, or one winding only -- neither legal rule does that)."""
    start, end, thirds, centres = _EDGES[edge]
    taken: list[str] = []
    for side, third in thirds.items():
        windings = [probe.covered([start, end, third], centres), probe.covered([end, start, third], centres)]
        if windings[0] is None or windings[0] != windings[1]:
            return "mixed"
        if windings[0]:
            taken.append(side)
    return taken[0] if len(taken) == 1 else "both" if taken else "neither"


def _subpixel_bits(probe: _Probe, vertical_side: str) -> int | None:
    """The grid the vertices snap to, from how far the vertical edge (on the side that takes its tie) must move
    off the centres before they are left out; None where every offset tried is seen."""
    if vertical_side not in ("right", "left"):
        return None  # no tie taken by exactly one side: nothing to move off
    start, end, thirds, centres = _EDGES["vertical"]
    away = 1.0 if vertical_side == "right" else -1.0  # the interior's opposite direction
    for k in range(1, _SUBPIXEL_TRIED + 1):
        dx = away * 0.75 * 2.0**-k
        moved = [(start[0] + dx, start[1]), (end[0] + dx, end[1]), thirds[vertical_side]]
        if probe.covered(moved, centres) is not False:
            return k - 1  # snapped back onto the centres: the grid is 2^-(k-1)
    return None


def _fragment_primitive_id(probe: _Probe) -> bool:
    """Whether a fragment shader reading gl_PrimitiveID (no geometry shader) draws, with the right id."""
    program = probe.ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT_PRIMITIVE_ID)
    try:
        pixels = probe.coverage([(1.0, 1.0), (15.0, 1.0), (1.0, 15.0)], program)
    finally:
        program.release()
    return bool(pixels[4, 4, 0] == 255 and pixels[4, 4, 1] == 1)


def _max_samples(ctx: moderngl.Context) -> int:
    try:
        return int(ctx.max_samples)
    except Exception:  # not every moderngl build queries it: one sample is the safe answer
        return 1


def measure_profile(ctx: moderngl.Context) -> DriverProfile:
    """The profile of the implementation behind `ctx` (current); its probes take a few milliseconds."""
    info = ctx.info
    renderer, version = str(info["GL_RENDERER"]), str(info["GL_VERSION"])
    driver, rasterizer = identify(renderer)
    probe = _Probe(ctx)
    try:
        ties = {edge: _side_taking(probe, edge) for edge in _EDGES}
        subpixel_bits = _subpixel_bits(probe, ties["vertical"])
        primitive_id = _fragment_primitive_id(probe)
    finally:
        probe.release()
    return DriverProfile(
        driver=driver,
        rasterizer=rasterizer,
        renderer=renderer,
        version=version,
        gl_version=int(ctx.version_code),
        glsl_version=int(ctx.version_code),
        tie_rule=classify_ties(ties),
        ties=tuple(ties.items()),
        ties_legal=all(side not in ("both", "neither", "mixed") for side in ties.values()),
        subpixel_bits=subpixel_bits,
        fragment_primitive_id=primitive_id,
        max_samples=_max_samples(ctx),
    )


def main(argv: list[str] | None = None) -> int:
    """`python -m reference.profile [egl|osmesa]`: the profile of the implementation the environment selects
    (GALLIUM_DRIVER, LIBGL_ALWAYS_SOFTWARE...), as JSON."""
    from reference.context import create_context

    args = sys.argv[1:] if argv is None else argv
    ctx = create_context(args[0] if args else "egl")
    try:
        with ctx:
            profile = measure_profile(ctx)
    finally:
        ctx.release()
    print(json.dumps(profile.as_dict(), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
