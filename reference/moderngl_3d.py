"""The 3D stages in GLSL: the lab's Gouraud colour per vertex, its +z camera as a GL projection matrix, its
integer vertices and its screen-space depth, so that GL computes the same model as the CPU renderer.

What GL does here as the lab does, on purpose:
- vertices: the lab rasterizes integer pixels, floor(window coordinates); the vertex shader snaps each
  projected vertex to that pixel's centre (after GL's transform, in float32);
- colours: `noperspective` varyings, the lab's interpolation in screen space;
- depth: the lab's view z interpolated in screen space (`noperspective`), written as gl_FragDepth scaled to
  [0, 1] by near and far, and tested with GL_LESS; the view z itself is read back from a float32 attachment.

Two paths, chosen per context by its GLSL version (reference.profile): GLSL 4.10 transforms and snaps the
vertices in double in the vertex shader (llvmpipe, zink, GPU drivers); GLSL 3.30 has no doubles (softpipe), so
the reference transforms and snaps them in numpy float64 itself and uploads float32 clip coordinates and view
positions. Both give GL the same float32 gl_Position. The 3.30 path also passes the primitive id from the
geometry shader as a flat varying rather than through gl_PrimitiveID (softpipe's fragment stage loses it).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import moderngl
import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from scenes.geometry import scene_geometry
from scenes.model import CameraSpec, Scene

# Where the half-space modes take their vertices from: a function of (scene, knobs, world positions [V, 3])
# giving float32 clip coordinates [V, 4]. The harness hands in the CPU renderer's own (to compare rasterization
# alone); this module never computes them with the renderer under test.
ClipSource = Callable[[Scene, RenderKnobs, npt.NDArray[np.float64]], npt.NDArray[np.float32]]

# The lab's shading (question 8) in GLSL, for the vertex shader (Gouraud) and the fragment shader (per fragment):
# ambient, diffuse with <n, uL> clamped, specular <s, t>^ns clamped; a zero vector stays zero.
LAB_SHADING_GLSL = """
vec3 safe_normalize(vec3 v) {
    float n = length(v);
    return n > 0.0 ? v / n : vec3(0.0);
}

// The lab's shading (question 8): ambient, diffuse with <n, uL> clamped, specular <s, t>^ns clamped.
vec3 gouraud(vec3 p, vec3 n, vec3 c) {
    vec3 u_light = safe_normalize(light_position - p);
    vec3 s = 2.0 * dot(n, u_light) * n - u_light;
    vec3 t = orthographic ? vec3(0.0, 0.0, -1.0) : safe_normalize(-p);
    float diffuse = max(0.0, dot(n, u_light));
    float cosine = max(0.0, dot(s, t));
    float specular = cosine > 0.0 ? pow(cosine, shading.w) : (shading.w == 0.0 ? 1.0 : 0.0);
    return clamp(shading.x * c + shading.y * diffuse * c + shading.z * specular * light_color / 255.0, 0.0, 255.0);
}
"""

VERTEX_3D = """
#version 410 core
// Positions and the transform in double (GL 4.1: double uniforms and vertex inputs): the lab's integer pixel
// is floor(window coordinates), and a vertex within float32 rounding of a pixel boundary (one in 10^5 or so)
// would otherwise floor to another pixel than the C++ core's double arithmetic gives.
uniform dmat3 view_rotation;  // rows: the camera's right, down and forward (the lab's frame)
uniform dvec3 eye;
uniform dmat4 projection;     // GL's eye space is the lab's frame with y and z reversed
uniform dvec2 viewport;
uniform bool orthographic;
uniform bool lit;
uniform vec4 shading;        // ka, kd, ks, ns
uniform vec3 light_position; // in the lab's frame
uniform vec3 light_color;    // 0..255
uniform bool use_clip;       // the half-space mode: draw the CPU renderer's own float32 clip coordinates
uniform bool per_fragment;   // the lighting is evaluated in the fragment shader
in vec4 in_clip;
in dvec3 in_position;
in vec3 in_normal;
in vec3 in_color;            // 0..255
in vec2 in_uv;
out vec3 vs_color;
out vec2 vs_uv;
out float vs_rim;
out float vs_view_z;
out vec3 vs_normal;
out vec3 vs_position;

#pragma lab_shading

void main() {
    dvec3 p = view_rotation * (in_position - eye);
    vec3 color = in_color;
    vec3 normal = safe_normalize(vec3(view_rotation * dvec3(in_normal)));
    if (lit && !per_fragment) color = gouraud(vec3(p), normal, in_color);
    // The cartoon's silhouette term, 1 - <n, to camera>, where the geometry is lit (has normals).
    vec3 to_camera = orthographic ? vec3(0.0, 0.0, -1.0) : safe_normalize(-vec3(p));
    vs_rim = lit ? 1.0 - dot(normal, to_camera) : 0.0;
    vs_uv = in_uv;
    vs_normal = normal;
    vs_position = vec3(p);
    dvec4 clip = projection * dvec4(p.x, -p.y, -p.z, 1.0);
    if (use_clip) {
        // GL's rasterization of exactly the CPU's vertices, which are not snapped to the lab's pixels then.
        gl_Position = in_clip;
    } else if (clip.w > 0.0) {
        // Snap to the centre of the lab's pixel floor(w), w the window position with row 0 at the top.
        dvec2 window = (clip.xy / clip.w * 0.5 + 0.5) * viewport;
        double row = floor(viewport.y - window.y) + 0.5;
        window = dvec2(floor(window.x) + 0.5, viewport.y - row);
        clip.xy = (window / viewport * 2.0 - 1.0) * clip.w;
    }
    if (!use_clip) gl_Position = vec4(clip);
    vs_color = color / 255.0;
    vs_view_z = float(p.z);
}
"""

# GLSL 3.30 (no doubles): the reference computed the transform, the lab's snapping and the normals' rotation in
# float64 (transform_vertices); the shader gets float32 gl_Position, view position and view-space normal, as the
# 4.10 shader rounds its double results.
VERTEX_3D_330 = """
#version 330 core
uniform bool orthographic;
uniform bool lit;
uniform vec4 shading;        // ka, kd, ks, ns
uniform vec3 light_position; // in the lab's frame
uniform vec3 light_color;    // 0..255
uniform bool per_fragment;   // the lighting is evaluated in the fragment shader
in vec4 in_clip;             // the final position: the lab's snapped vertex, or the CPU renderer's own
in vec3 in_view;             // the position in the lab's camera frame
in vec3 in_normal;           // the normal rotated into the lab's camera frame
in vec3 in_color;            // 0..255
in vec2 in_uv;
out vec3 vs_color;
out vec2 vs_uv;
out float vs_rim;
out float vs_view_z;
out vec3 vs_normal;
out vec3 vs_position;

#pragma lab_shading

void main() {
    vec3 p = in_view;
    vec3 color = in_color;
    vec3 normal = safe_normalize(in_normal);
    if (lit && !per_fragment) color = gouraud(p, normal, in_color);
    vec3 to_camera = orthographic ? vec3(0.0, 0.0, -1.0) : safe_normalize(-p);
    vs_rim = lit ? 1.0 - dot(normal, to_camera) : 0.0;
    vs_uv = in_uv;
    vs_normal = normal;
    vs_position = p;
    gl_Position = in_clip;
    vs_color = color / 255.0;
    vs_view_z = p.z;
}
"""

# A primitive with a vertex behind the eye (w <= 0) has no window-space image, and GL leaves its noperspective
# varyings undefined there (Mesa's clipper gives NaN or far-off values, which would fail the depth test). Such a
# primitive takes its smooth (perspective-correct) varyings instead: the values the lab's clipping gives at its
# new vertices on the near plane. The geometry shader sees the whole primitive, so it can tell.
GEOMETRY_3D = """
#version {version} core
layout({kind}) in;
layout({strip}, max_vertices = {count}) out;
in vec3 vs_color[];
in float vs_view_z[];
in vec3 vs_normal[];
in vec3 vs_position[];
in vec2 vs_uv[];
in float vs_rim[];
noperspective out vec2 v_uv;
noperspective out float v_rim;
smooth out vec2 s_uv;
smooth out float s_rim;
flat out vec2 corner_uv[3];
flat out float corner_rim[3];
noperspective out vec3 v_color;
noperspective out float v_view_z;
noperspective out vec3 v_normal;
noperspective out vec3 v_position;
smooth out vec3 s_color;
smooth out float s_view_z;
smooth out vec3 s_normal;
smooth out vec3 s_position;
flat out int behind_eye;{primitive_out}
// The original primitive, for noperspective values computed in the fragment shader: Mesa's clipper computes
// them at new vertices with a screen-space parameter that is 0/0 (NaN) when two ends share x/w.
flat out vec2 corner_window[3];
flat out vec3 corner_color[3];
flat out float corner_view_z[3];
flat out vec3 corner_normal[3];
flat out vec3 corner_position[3];
uniform vec2 viewport_size;
uniform float eye_margin;
void main() {{
    bool behind = false;
    // Nearer the eye plane than 1/1000 of the near distance counts as behind it (as the CPU renderer counts it):
    // such a vertex projects to no usable window position.
    for (int i = 0; i < {count}; ++i) behind = behind || gl_in[i].gl_Position.w <= eye_margin;
    for (int i = 0; i < 3; ++i) {{
        int k = min(i, {count} - 1);
        vec4 clip = gl_in[k].gl_Position;
        corner_window[i] = (clip.xy / clip.w * 0.5 + 0.5) * viewport_size;
        corner_color[i] = vs_color[k];
        corner_view_z[i] = vs_view_z[k];
        corner_normal[i] = vs_normal[k];
        corner_position[i] = vs_position[k];
        corner_uv[i] = vs_uv[k];
        corner_rim[i] = vs_rim[k];
    }}
    for (int i = 0; i < {count}; ++i) {{
        gl_Position = gl_in[i].gl_Position;
        {primitive_write}
        v_color = vs_color[i];
        v_view_z = vs_view_z[i];
        s_color = vs_color[i];
        s_view_z = vs_view_z[i];
        v_normal = vs_normal[i];
        v_position = vs_position[i];
        s_normal = vs_normal[i];
        s_position = vs_position[i];
        v_uv = vs_uv[i];
        s_uv = vs_uv[i];
        v_rim = vs_rim[i];
        s_rim = vs_rim[i];
        behind_eye = behind ? 1 : 0;
        EmitVertex();
    }}
    EndPrimitive();
}}
"""
_GL_PRIMITIVE_ID = {"version": "410", "primitive_out": "", "primitive_write": "gl_PrimitiveID = gl_PrimitiveIDIn;"}
# softpipe draws nothing when the fragment shader reads gl_PrimitiveID: the id travels as a flat varying.
_FLAT_PRIMITIVE_ID = {
    "version": "330",
    "primitive_out": "\nflat out int primitive;",
    "primitive_write": "primitive = gl_PrimitiveIDIn;",
}
GEOMETRY_TRIANGLES = GEOMETRY_3D.format(kind="triangles", strip="triangle_strip", count=3, **_GL_PRIMITIVE_ID)
GEOMETRY_LINES = GEOMETRY_3D.format(kind="lines", strip="line_strip", count=2, **_GL_PRIMITIVE_ID)
GEOMETRY_TRIANGLES_330 = GEOMETRY_3D.format(kind="triangles", strip="triangle_strip", count=3, **_FLAT_PRIMITIVE_ID)
GEOMETRY_LINES_330 = GEOMETRY_3D.format(kind="lines", strip="line_strip", count=2, **_FLAT_PRIMITIVE_ID)

FRAGMENT_3D = """
#version 410 core
uniform bool per_fragment;
uniform bool orthographic;
uniform vec4 shading;        // ka, kd, ks, ns
uniform vec3 light_position; // in the lab's frame
uniform vec3 light_color;    // 0..255
noperspective in vec3 v_normal;
noperspective in vec3 v_position;
smooth in vec3 s_normal;
smooth in vec3 s_position;
uniform int primitive_offset;
uniform vec2 depth_range;  // near, far
noperspective in vec3 v_color;
noperspective in float v_view_z;
smooth in vec3 s_color;
smooth in float s_view_z;
flat in int behind_eye;
noperspective in vec2 v_uv;
noperspective in float v_rim;
smooth in vec2 s_uv;
smooth in float s_rim;
flat in vec2 corner_uv[3];
flat in float corner_rim[3];
uniform bool textured;
uniform sampler2D tex;
uniform int interpolator;  // 0 linear, 2 cartoon, 3 posterize (the CPU's interpolator_kind)
uniform int bands;
uniform float silhouette;
flat in vec2 corner_window[3];
flat in vec3 corner_color[3];
flat in float corner_view_z[3];
flat in vec3 corner_normal[3];
flat in vec3 corner_position[3];
uniform bool is_triangle;
uniform bool perspective;  // the CPU interpolates perspective-correctly: GL's smooth varyings
uniform bool window_depth; // the CPU tests GL's own window z
layout(location = 0) out vec4 f_color;
layout(location = 1) out int f_primitive;
layout(location = 2) out float f_view_z;

#pragma lab_shading

// Screen-space barycentric weights of this fragment's centre in the original triangle: the noperspective
// interpolation, independent of how the clipper cut the triangle.
vec3 screen_weights() {
    vec2 a = corner_window[0], b = corner_window[1], c = corner_window[2], p = gl_FragCoord.xy;
    float area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    float w1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / area;
    float w2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / area;
    return vec3(1.0 - w1 - w2, w1, w2);
}

void main() {
    bool smooth_varyings = perspective || behind_eye != 0;
    vec3 color = smooth_varyings ? s_color : v_color;
    float noperspective_z = v_view_z;
    vec3 noperspective_normal = v_normal;
    vec3 noperspective_position = v_position;
    vec2 uv = smooth_varyings ? s_uv : v_uv;
    float rim = smooth_varyings ? s_rim : v_rim;
    if (is_triangle && !smooth_varyings) {
        vec3 w = screen_weights();
        color = w.x * corner_color[0] + w.y * corner_color[1] + w.z * corner_color[2];
        noperspective_z = w.x * corner_view_z[0] + w.y * corner_view_z[1] + w.z * corner_view_z[2];
        noperspective_normal = w.x * corner_normal[0] + w.y * corner_normal[1] + w.z * corner_normal[2];
        noperspective_position = w.x * corner_position[0] + w.y * corner_position[1] + w.z * corner_position[2];
        uv = w.x * corner_uv[0] + w.y * corner_uv[1] + w.z * corner_uv[2];
        rim = w.x * corner_rim[0] + w.y * corner_rim[1] + w.z * corner_rim[2];
    }
    if (per_fragment) {
        // The material colour was passed through; the lab's model is evaluated here, on the CPU's rounding of
        // the interpolated material (its colour type holds integers).
        vec3 material = floor(color * 255.0 + 0.5);
        vec3 n = safe_normalize(smooth_varyings ? s_normal : noperspective_normal);
        vec3 p = smooth_varyings ? s_position : noperspective_position;
        color = gouraud(p, n, material) / 255.0;
    }
    float view_z = smooth_varyings ? s_view_z : noperspective_z;
    if (textured) color = texture(tex, uv).rgb * color;  // GL_MODULATE
    if (interpolator >= 2) {
        // The CPU's integer arithmetic on the colour it stores (cartoon_color, posterize_color).
        ivec3 c = ivec3(floor(color * 255.0 + 0.5));
        if (interpolator == 2 && silhouette > 0.0 && 1.0 - rim < silhouette) {
            c = c / 4;
        } else if (interpolator == 2) {
            int intensity = max(c.r, max(c.g, c.b));
            if (intensity > 0) {
                int band = min(bands - 1, intensity * bands / 256);
                int level = 255 * (band + 1) / bands;
                c = ivec3(floor(vec3(c) * float(level) / float(intensity) + 0.5));
            }
        } else {
            c = 255 * (c * bands / 256) / (bands - 1);
        }
        color = vec3(c) / 255.0;
    }
    f_color = vec4(color, 1.0);
    f_primitive = gl_PrimitiveID + primitive_offset + 1;
    if (window_depth) {
        f_view_z = gl_FragCoord.z;
        gl_FragDepth = gl_FragCoord.z;  // GL's own depth
    } else {
        f_view_z = view_z;
        // z / (z + far): increasing in z > 0 and never saturating, since the lab's screen-space view z may
        // pass the far plane inside a clipped triangle (the lab tests only 0 < z < zbuffer).
        gl_FragDepth = view_z / (view_z + depth_range.y);
    }
}
"""
VERTEX_3D = VERTEX_3D.replace("#pragma lab_shading\n", LAB_SHADING_GLSL)
VERTEX_3D_330 = VERTEX_3D_330.replace("#pragma lab_shading\n", LAB_SHADING_GLSL)
FRAGMENT_3D = FRAGMENT_3D.replace("#pragma lab_shading\n", LAB_SHADING_GLSL)


def _replace_once(text: str, old: str, new: str) -> str:
    # The 3.30 fragment shader is the 4.10 one with these lines changed: fail loudly if one of them moved.
    if text.count(old) != 1:
        raise AssertionError(f"the 4.10 fragment shader no longer has exactly one {old!r}")
    return text.replace(old, new)


FRAGMENT_3D_330 = _replace_once(
    _replace_once(
        _replace_once(FRAGMENT_3D, "#version 410 core", "#version 330 core"),
        "flat in int behind_eye;",
        "flat in int behind_eye;\nflat in int primitive;",
    ),
    "f_primitive = gl_PrimitiveID + primitive_offset + 1;",
    "f_primitive = primitive + primitive_offset + 1;",
)


def camera_basis(spec: CameraSpec) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The eye and the rows right, down, forward of the lab-frame camera (as the C++ camera computes them)."""
    if spec.type == "lab":
        return np.zeros(3), np.eye(3)
    eye, target, up = (np.array(v, np.float64) for v in (spec.eye, spec.target, spec.up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    return eye, np.stack([right, down, forward])


def projection_matrix(spec: CameraSpec, width: int, height: int) -> npt.NDArray[np.float64]:
    """GL's projection (row-major) of the lab's camera, GL's eye being (x, -y, -z) in the lab's frame. The last
    terms of the first two rows move the principal point half a pixel right and down, to the centre of pixel
    (W/2, H/2) as the lab's mapping puts it."""
    near, far = spec.near, spec.far
    aspect = width / height
    if spec.projection == "perspective":
        f = 1.0 / math.tan(math.radians(spec.fov_y) / 2)
        return np.array(
            [
                [f / aspect, 0, -1 / width, 0],
                [0, f, 1 / height, 0],
                [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                [0, 0, -1, 0],
            ]
        )
    half = spec.height / 2
    return np.array(
        [
            [1 / (half * aspect), 0, 0, 1 / width],
            [0, 1 / half, 0, -1 / height],
            [0, 0, -2 / (far - near), -(far + near) / (far - near)],
            [0, 0, 0, 1],
        ]
    )


def transform_vertices(
    scene: Scene, eye: npt.NDArray[np.float64], rows: npt.NDArray[np.float64], positions: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The 4.10 vertex shader's double arithmetic in numpy float64: (clip [V, 4], view [V, 3]), the clip
    coordinates snapped to the centre of the lab's pixel floor(window) where w > 0 (row 0 at the top)."""
    view = (np.asarray(positions, np.float64) - eye) @ rows.T
    gl_eye = np.hstack([view * np.array([1.0, -1.0, -1.0]), np.ones((len(view), 1))])
    clip = gl_eye @ projection_matrix(scene.camera, scene.width, scene.height).T
    viewport = np.array([scene.width, scene.height], np.float64)
    front = clip[:, 3] > 0.0
    w = clip[front, 3:4]
    # Huge or non-finite inputs overflow here as they do in the shader (to inf or NaN, which GL clips away).
    with np.errstate(over="ignore", invalid="ignore"):
        window = (clip[front, :2] / w * 0.5 + 0.5) * viewport
        row = np.floor(viewport[1] - window[:, 1]) + 0.5
        window = np.stack([np.floor(window[:, 0]) + 0.5, viewport[1] - row], axis=1)
        clip[front, :2] = (window / viewport * 2.0 - 1.0) * w
    return clip, view


@dataclass(frozen=True)
class Programs3D:
    """The programs for triangles and for lines (they differ only in the geometry shader's primitive).

    doubles: the GLSL 4.10 programs, which transform in double themselves; otherwise the 3.30 ones, fed
    positions the reference transformed in float64 (transform_vertices).
    """

    triangles: moderngl.Program
    lines: moderngl.Program
    doubles: bool

    def release(self) -> None:
        self.triangles.release()
        self.lines.release()


def compile_programs(ctx: moderngl.Context, doubles: bool = True) -> Programs3D:
    """The 3D programs in GLSL 4.10 (`doubles`) or 3.30, as the context supports (reference.profile)."""
    if doubles:
        vertex, geometry, fragment = VERTEX_3D, (GEOMETRY_TRIANGLES, GEOMETRY_LINES), FRAGMENT_3D
    else:
        vertex, geometry, fragment = VERTEX_3D_330, (GEOMETRY_TRIANGLES_330, GEOMETRY_LINES_330), FRAGMENT_3D_330
    triangles, lines = (
        ctx.program(vertex_shader=vertex, geometry_shader=shader, fragment_shader=fragment) for shader in geometry
    )
    return Programs3D(triangles, lines, doubles)


def _vertex_data(
    programs: Programs3D,
    scene: Scene,
    positions: npt.NDArray[np.float64],
    normals: npt.NDArray[np.float64],
    colors: npt.NDArray[np.uint8],
    clip: npt.NDArray[np.float32] | None,
    uvs: npt.NDArray[np.float64] | None,
) -> tuple[bytes, str, tuple[str, ...]]:
    """The vertex buffer, its moderngl format and attribute names, for the programs' path."""
    if programs.doubles:
        record = np.dtype(
            [
                ("clip", "<f4", 4),
                ("position", "<f8", 3),
                ("normal", "<f4", 3),
                ("color", "<f4", 3),
                ("uv", "<f4", 2),
            ]
        )
        data = np.empty(len(positions), record)
        data["position"], data["normal"], data["color"] = positions, normals, colors
        data["clip"] = clip if clip is not None else 0.0
        data["uv"] = uvs if uvs is not None else 0.0
        return data.tobytes(), "4f4 3f8 3f4 3f4 2f4", ("in_clip", "in_position", "in_normal", "in_color", "in_uv")
    eye, rows = camera_basis(scene.camera)
    snapped, view = transform_vertices(scene, eye, rows, positions)
    record = np.dtype(
        [("clip", "<f4", 4), ("view", "<f4", 3), ("normal", "<f4", 3), ("color", "<f4", 3), ("uv", "<f4", 2)]
    )
    data = np.empty(len(positions), record)
    # As the 4.10 shader: the float32 normal rotated in double, then rounded to float32.
    data["normal"] = np.asarray(normals, np.float32).astype(np.float64) @ rows.T
    data["clip"] = clip if clip is not None else snapped
    data["view"], data["color"] = view, colors
    data["uv"] = uvs if uvs is not None else 0.0
    return data.tobytes(), "4f4 3f4 3f4 3f4 2f4", ("in_clip", "in_view", "in_normal", "in_color", "in_uv")


def render_3d(
    ctx: moderngl.Context,
    programs: Programs3D,
    scene: Scene,
    knobs: RenderKnobs = DEFAULT_KNOBS,
    clip_source: ClipSource | None = None,
) -> Frame:
    width, height = scene.size
    geometry = scene_geometry(scene)
    clip = None
    if knobs.raster == "halfspace":
        if clip_source is None:
            raise ValueError(f"{scene.id}: the half-space modes draw given clip coordinates; none were given")
        clip = np.asarray(clip_source(scene, knobs, geometry.positions), np.float32)
    started = time.perf_counter()
    color_rb = ctx.renderbuffer((width, height), components=4)
    primitive_rb = ctx.renderbuffer((width, height), components=1, dtype="i4")
    depth_rb = ctx.renderbuffer((width, height), components=1, dtype="f4")
    depth_buffer = ctx.depth_renderbuffer((width, height))
    fbo = ctx.framebuffer(color_attachments=[color_rb, primitive_rb, depth_rb], depth_attachment=depth_buffer)
    resources: list[moderngl.Buffer | moderngl.VertexArray | moderngl.Texture] = []
    try:
        background = tuple(c / 255.0 for c in scene.background)
        for attachment, (red, green, blue) in ((color_rb, background), (primitive_rb, (0.0, 0.0, 0.0))):
            single = ctx.framebuffer(color_attachments=[attachment])
            single.clear(red, green, blue, 1.0)
            single.release()
        depth_only = ctx.framebuffer(depth_attachment=depth_buffer)
        depth_only.clear(depth=1.0)
        depth_only.release()
        fbo.use()
        ctx.viewport = (0, 0, width, height)
        ctx.disable(moderngl.BLEND)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        if scene.cull_back_faces:
            ctx.enable(moderngl.CULL_FACE)
            ctx.front_face = "ccw"
            ctx.cull_face = "back"
        else:
            ctx.disable(moderngl.CULL_FACE)
        eye, rows = camera_basis(scene.camera)
        texture = _texture(ctx, scene)
        if texture is not None:
            resources.append(texture)
            texture.use(0)
        for program in (programs.triangles, programs.lines):
            set_uniforms(program, scene, eye, rows, knobs)

        def draw(
            program: moderngl.Program,
            positions: npt.NDArray[np.float64],
            normals: npt.NDArray[np.float64],
            colors: npt.NDArray[np.uint8],
            indices: npt.NDArray[np.int32] | None,
            mode: int,
            offset: int,
            lit: bool,
            clip: npt.NDArray[np.float32] | None = None,
            uvs: npt.NDArray[np.float64] | None = None,
        ) -> None:
            if len(positions) == 0:
                return
            data, layout, names = _vertex_data(programs, scene, positions, normals, colors, clip, uvs)
            vbo = ctx.buffer(data)
            resources.append(vbo)
            ibo = None
            if indices is not None:
                ibo = ctx.buffer(indices.astype(np.int32).tobytes())
                resources.append(ibo)
            vao = ctx.vertex_array(
                program,
                [(vbo, layout, *names)],
                index_buffer=ibo,
                index_element_size=4,
            )
            resources.append(vao)
            program["primitive_offset"].value = offset  # type: ignore[union-attr]
            program["lit"].value = lit  # type: ignore[union-attr]
            for name in ("per_fragment",):  # lines are unlit
                if name in program:
                    program[name].value = lit and knobs.shading == "fragment"  # type: ignore[union-attr]
            if "use_clip" in program:  # the 4.10 path; the 3.30 one is handed its final positions
                program["use_clip"].value = clip is not None  # type: ignore[union-attr]
            program["is_triangle"].value = mode == moderngl.TRIANGLES  # type: ignore[union-attr]
            if "textured" in program:
                program["textured"].value = texture is not None and mode == moderngl.TRIANGLES  # type: ignore[union-attr]
            vao.render(mode)

        draw(
            programs.triangles,
            geometry.positions,
            geometry.normals,
            geometry.colors,
            geometry.faces,
            moderngl.TRIANGLES,
            0,
            scene.lighting is not None,
            clip,
            geometry.uvs,
        )
        lines = geometry.line_positions.reshape(-1, 3)
        draw(
            programs.lines,
            lines,
            np.zeros_like(lines),
            geometry.line_colors.reshape(-1, 3),
            None,
            moderngl.LINES,
            geometry.triangle_count,
            False,
        )
        ctx.finish()
        draw_time = time.perf_counter() - started
        color = np.frombuffer(fbo.read(components=4, attachment=0, dtype="f1", alignment=1), np.uint8)
        primitive = np.frombuffer(fbo.read(components=1, attachment=1, dtype="i4", alignment=1), np.int32)
        view_z = np.frombuffer(fbo.read(components=1, attachment=2, dtype="f4", alignment=1), np.float32)
    finally:
        for resource in resources:
            resource.release()
        for thing in (fbo, color_rb, primitive_rb, depth_rb, depth_buffer):
            thing.release()
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
    ids = primitive.reshape(height, width)[::-1] - 1
    depth = np.where(ids >= 0, view_z.reshape(height, width)[::-1], np.inf)
    return Frame(
        color=np.ascontiguousarray(color.reshape(height, width, 4)[::-1, :, :3]),
        depth=np.ascontiguousarray(depth, dtype=np.float32),
        primitive_id=np.ascontiguousarray(ids, dtype=np.int32),
        timings={"render": draw_time},
    )


def _texture(ctx: moderngl.Context, scene: Scene) -> moderngl.Texture | None:
    """The scene's texture as GL samples it: the image's bottom row first (v = 0), no mipmaps, the scene's filter
    and wrap (clamp: GL_CLAMP_TO_EDGE)."""
    if scene.texture is None:
        return None
    from scenes.textures import texture_pixels

    pixels = texture_pixels(scene.texture)
    height, width = pixels.shape[:2]
    texture = ctx.texture((width, height), 3, np.ascontiguousarray(pixels[::-1]).tobytes(), alignment=1)
    gl_filter = moderngl.LINEAR if scene.texture.filter == "linear" else moderngl.NEAREST
    texture.filter = (gl_filter, gl_filter)
    texture.repeat_x = texture.repeat_y = scene.texture.wrap == "repeat"
    return texture


def set_uniforms(
    program: moderngl.Program,
    scene: Scene,
    eye: npt.NDArray[np.float64],
    rows: npt.NDArray[np.float64],
    knobs: RenderKnobs = DEFAULT_KNOBS,
) -> None:
    values: dict[str, object] = {
        # GLSL matrices are column-major: the transpose of rows, flattened, gives mat3(rows) applied as rows.
        "view_rotation": tuple(rows.T.reshape(-1)),
        "eye": tuple(eye),
        "projection": tuple(projection_matrix(scene.camera, scene.width, scene.height).T.reshape(-1)),
        "viewport": (float(scene.width), float(scene.height)),
        "viewport_size": (float(scene.width), float(scene.height)),
        "eye_margin": 1e-3 * scene.camera.near,
        "orthographic": scene.camera.projection == "orthographic",
        "depth_range": (scene.camera.near, scene.camera.far),
        "perspective": knobs.interpolation_for(scene.interpolation) == "perspective",
        "window_depth": knobs.depth == "window_z",
        "tex": 0,
        "interpolator": {"linear": 0, "step": 1, "cartoon": 2, "posterize": 3}[scene.interpolator],
        "bands": scene.programmable.bands if scene.programmable is not None else 4,
        "silhouette": scene.programmable.silhouette if scene.programmable is not None else 0.0,
    }
    lighting = scene.lighting
    if lighting is not None:
        values["shading"] = (lighting.ambient, lighting.diffuse, lighting.specular, lighting.exponent)
        values["light_position"] = lighting.light_position
        values["light_color"] = tuple(float(c) for c in lighting.light_color)
    for name, value in values.items():
        if name in program:
            program[name].value = value  # type: ignore[union-attr]
