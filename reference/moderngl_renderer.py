"""The OpenGL reference drawn with moderngl: GLSL computing the same model as the CPU renderer.

The implementation is profiled once when the renderer starts (reference.profile), and the shaders follow what it
supports: GLSL 4.10 doubles for the 3D transform where it has them (reference.moderngl_3d), and gl_PrimitiveID in
the fragment shader where reading it there draws (softpipe's fragment stage drops such draws: the 2D id then
travels as a flat vertex attribute).
"""

from __future__ import annotations

import time

import moderngl
import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from crosscheck.renderers import Support
from reference.context import GLInfo, create_context, gl_info
from reference.moderngl_3d import ClipSource, compile_programs, render_3d
from reference.profile import DriverProfile, measure_profile
from scenes.model import Scene

# 2D stages: the lab's integer pixel (x, y), x right and y down, is the centre of pixel (x, y), i.e. window
# coordinates (x + 1/2, H - y - 1/2) in GL's bottom-up convention; rows are flipped on read.
_VERTEX_2D = """
#version 330 core
uniform vec2 viewport;
in vec2 in_position;
in vec3 in_color;
{qualifier} out vec3 v_color;
void main() {{
    vec2 window = vec2(in_position.x + 0.5, viewport.y - in_position.y - 0.5);
    gl_Position = vec4(window / viewport * 2.0 - 1.0, 0.0, 1.0);
    v_color = in_color;
}}
"""
# The primitive id is written plus one, so that the cleared value 0 reads back as -1 (empty).
_FRAGMENT_2D = """
#version 330 core
uniform int primitive_offset;
{qualifier} in vec3 v_color;
layout(location = 0) out vec4 f_color;
layout(location = 1) out int f_primitive;
void main() {{
    f_color = vec4(v_color, 1.0);
    f_primitive = gl_PrimitiveID + primitive_offset + 1;
}}
"""
# The same with the primitive's index (0, 1, ... within the draw) as a flat attribute of each of its vertices.
_VERTEX_2D_FLAT_ID = _VERTEX_2D.replace(
    "in vec3 in_color;\n", "in vec3 in_color;\nin int in_primitive;\nflat out int v_primitive;\n"
).replace("    v_color = in_color;\n", "    v_color = in_color;\n    v_primitive = in_primitive;\n")
_FRAGMENT_2D_FLAT_ID = _FRAGMENT_2D.replace(
    "{qualifier} in vec3 v_color;\n", "{qualifier} in vec3 v_color;\nflat in int v_primitive;\n"
).replace("gl_PrimitiveID + primitive_offset", "v_primitive + primitive_offset")


class ModernGLRenderer:
    """Draws scenes on one headless context (EGL or OSMesa)."""

    name = "moderngl"

    def __init__(self, platform: str = "egl", clip_source: ClipSource | None = None) -> None:
        self.platform = platform
        self.clip_source = clip_source
        self.ctx = create_context(platform)
        # The new context is current; the probe's and the programs' GL calls need it so (leaving `with ctx`
        # would make no context current on EGL).
        self.profile: DriverProfile = measure_profile(self.ctx)
        self.info: GLInfo = gl_info(self.ctx, platform, self.profile)
        # Where the fragment shader cannot read gl_PrimitiveID, each vertex carries its primitive's index.
        self._flat_ids = not self.profile.fragment_primitive_id
        self._programs: dict[str, moderngl.Program] = {}
        for qualifier in ("flat", "noperspective"):  # compiled now, so that timings measure drawing only
            self._program(qualifier)
        self._programs_3d = compile_programs(self.ctx, doubles=self.profile.doubles)

    def _program(self, qualifier: str) -> moderngl.Program:
        if qualifier not in self._programs:
            vertex, fragment = (
                (_VERTEX_2D_FLAT_ID, _FRAGMENT_2D_FLAT_ID) if self._flat_ids else (_VERTEX_2D, _FRAGMENT_2D)
            )
            self._programs[qualifier] = self.ctx.program(
                vertex_shader=vertex.format(qualifier=qualifier),
                fragment_shader=fragment.format(qualifier=qualifier),
            )
        return self._programs[qualifier]

    @staticmethod
    def supports(scene: Scene) -> Support:
        if scene.interpolator == "step":
            return Support.not_drawn(
                "the lab's step (alpha > 0.5 ? c1 : c0) follows the order the CPU walks the primitive (its edges, "
                "then each column): no fragment shader sees that order, so GL has no equivalent; judged against "
                "the numpy oracle instead"
            )
        return Support.full()

    def render(self, scene: Scene, knobs: RenderKnobs = DEFAULT_KNOBS) -> Frame:
        """GL's image of the scene; `knobs` says which CPU model it is compared with (the half-space mode hands
        GL the CPU renderer's clip coordinates instead of snapping vertices to the lab's pixels)."""
        with self.ctx:
            if scene.is_3d:
                return render_3d(self.ctx, self._programs_3d, scene, knobs, self.clip_source)
            return self._render_2d(scene)

    def _render_2d(self, scene: Scene) -> Frame:
        ctx = self.ctx
        width, height = scene.size
        started = time.perf_counter()
        color_rb = ctx.renderbuffer((width, height), components=4)
        primitive_rb = ctx.renderbuffer((width, height), components=1, dtype="i4")
        fbo = ctx.framebuffer(color_attachments=[color_rb, primitive_rb])
        try:
            _clear(ctx, color_rb, tuple(c / 255.0 for c in scene.background))
            # moderngl clears an integer attachment with the float's bit pattern: 0.0 gives the integer 0.
            _clear(ctx, primitive_rb, (0.0, 0.0, 0.0))
            fbo.use()
            ctx.viewport = (0, 0, width, height)
            ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
            # Flat triangles use `flat` varyings (all vertices carry the one colour, so the provoking vertex
            # does not matter); interpolated ones use `noperspective`, the lab's screen-space interpolation.
            xy, rgb = scene.triangle_arrays()
            qualifier = "flat" if scene.all_flat else "noperspective"
            self._draw(self._program(qualifier), xy.reshape(-1, 2), rgb.reshape(-1, 3), moderngl.TRIANGLES, 0, scene)
            line_xy, line_rgb = scene.line_arrays()
            self._draw(
                self._program("noperspective"),
                line_xy.reshape(-1, 2),
                line_rgb.reshape(-1, 3),
                moderngl.LINES,
                len(scene.triangles),
                scene,
            )
            ctx.finish()
            draw_time = time.perf_counter() - started
            color = _read(fbo, 0, 4, "f1").reshape(height, width, 4)[::-1, :, :3]
            primitive = _read(fbo, 1, 1, "i4").reshape(height, width)[::-1] - 1
        finally:
            fbo.release()
            color_rb.release()
            primitive_rb.release()
        return Frame(
            color=np.ascontiguousarray(color, dtype=np.uint8),
            primitive_id=np.ascontiguousarray(primitive, dtype=np.int32),
            timings={"render": draw_time},
        )

    def _draw(
        self,
        program: moderngl.Program,
        positions: npt.NDArray[np.int32],
        colors: npt.NDArray[np.uint8],
        mode: int,
        primitive_offset: int,
        scene: Scene,
    ) -> None:
        if len(positions) == 0:
            return
        vertices = np.hstack([positions.astype(np.float32), colors.astype(np.float32) / 255.0]).astype(np.float32)
        if self._flat_ids:
            per_primitive = 3 if mode == moderngl.TRIANGLES else 2
            record = np.dtype([("vertex", "<f4", 5), ("primitive", "<i4")])
            data = np.empty(len(vertices), record)
            data["vertex"], data["primitive"] = vertices, np.arange(len(vertices)) // per_primitive
            vbo = self.ctx.buffer(data.tobytes())
            vao = self.ctx.vertex_array(program, [(vbo, "2f 3f 1i", "in_position", "in_color", "in_primitive")])
        else:
            vbo = self.ctx.buffer(vertices.tobytes())
            vao = self.ctx.vertex_array(program, [(vbo, "2f 3f", "in_position", "in_color")])
        try:
            _uniform(program, "viewport").value = (float(scene.width), float(scene.height))
            _uniform(program, "primitive_offset").value = primitive_offset
            vao.render(mode)
        finally:
            vao.release()
            vbo.release()

    def vertex_clip_coordinates(self, scene: Scene, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float32]:
        """GL's own float32 clip coordinates of world positions [V, 3] (reference.vertex_check)."""
        from reference.vertex_check import gl_clip_coordinates

        with self.ctx:
            return np.asarray(gl_clip_coordinates(self.ctx, scene, positions), np.float32)

    def release(self) -> None:
        for program in self._programs.values():
            program.release()
        self._programs.clear()
        self._programs_3d.release()
        self.ctx.release()


def _uniform(program: moderngl.Program, name: str) -> moderngl.Uniform:
    member = program[name]
    if not isinstance(member, moderngl.Uniform):
        raise TypeError(f"{name} is not a uniform of the program")
    return member


def _clear(ctx: moderngl.Context, attachment: moderngl.Renderbuffer, rgb: tuple[float, ...]) -> None:
    single = ctx.framebuffer(color_attachments=[attachment])
    try:
        single.clear(rgb[0], rgb[1], rgb[2], 1.0)
    finally:
        single.release()


def _read(fbo: moderngl.Framebuffer, attachment: int, components: int, dtype: str) -> npt.NDArray[np.generic]:
    data = fbo.read(components=components, attachment=attachment, dtype=dtype, alignment=1)
    return np.frombuffer(data, dtype=np.uint8 if dtype == "f1" else np.int32)
