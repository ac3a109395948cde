"""The CPU renderer under test as the harness drives it: the adapter from the scene model to the C++ core's
lab classes (`cpu_renderer` itself knows nothing of scenes), and the renderer object of the registry."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

import cpu_renderer._core as core
from cpu_renderer._core import (
    Camera,
    ImageDrawable,
    ImageDrawableZBuffer,
    LightParameters,
    Mesh,
    Projection,
    RenderEngine,
    RenderState,
    ShadingParameters,
    Texture,
    TextureArithmetic,
    TextureFilter,
    TextureWrap,
    TriangleFill,
)
from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs, cpp_value
from crosscheck.renderers import Support
from scenes.geometry import MeshResolver, SceneGeometry, procedural_mesh, scene_geometry
from scenes.model import CameraSpec, MeshInstance, Scene


def _enum(knob: str, value: Any) -> Any:
    """The C++ enum member of a knob's value (the knob table names it)."""
    return cpp_value(knob, value, core)


@dataclass(frozen=True)
class CpuInfo:
    """What a result records about the CPU renderer."""

    def as_dict(self) -> dict[str, Any]:
        return {"renderer": "cpu_renderer", "module": core.__name__}


class CpuRenderer:
    """The lab's renderer (the C++ core) behind the Renderer contract: it draws every scene. `threads`: how many
    threads fill the triangles (1 by default, 0: every core); the pictures are the same for any number."""

    name = "cpu_renderer"
    info = CpuInfo()
    threads = 1  # a class default too, for subclasses that do not call __init__

    def __init__(self, threads: int = 1) -> None:
        if threads < 0:
            raise ValueError(f"threads must be 0 (every core) or positive, got {threads}")
        self.threads = threads

    def supports(self, scene: Scene) -> Support:
        return Support.full()

    def render(self, scene: Scene, *, knobs: RenderKnobs = DEFAULT_KNOBS, dispatch: str = "inlined") -> Frame:
        return render_scene(scene, knobs, dispatch, threads=self.threads)

    def release(self) -> None:
        pass


class LabRenderer(CpuRenderer):
    """The lab as a reference (`--reference lab`): this project's renderer in the lab's mode whatever the run's
    knobs; a candidate is judged against it by the lab's rules (reports.geometry_judge.judge_lab_lines)."""

    name = "lab"

    def render(self, scene: Scene, *, knobs: RenderKnobs = DEFAULT_KNOBS, dispatch: str = "inlined") -> Frame:
        return render_scene(scene, DEFAULT_KNOBS, dispatch, threads=self.threads)


def render_scene(
    scene: Scene, knobs: RenderKnobs = DEFAULT_KNOBS, dispatch: str = "inlined", *, threads: int = 1
) -> Frame:
    """Draw `scene` as the lab does: triangles first (ids 0..T-1), then lines (ids T..T+L-1).

    A 2D scene gets no depth buffer: the frame's depth is None. A 3D scene goes through the lab's projective
    pipeline (render_scene_3d), on `threads` threads (0: every core; the same picture for any number).
    """
    if scene.is_3d:
        return render_scene_3d(scene, knobs, dispatch, outlines=False, threads=threads).frame
    started = time.perf_counter()
    image = ImageDrawable(scene.width, scene.height)
    # The lab's step is defined by the lab's walk of its raster (Bresenham edges, columns): always drawn by it.
    raster = "lab" if scene.interpolator == "step" else knobs.raster
    state = image.state  # one render_state holds every knob
    state.raster, state.subpixel_bits = _enum("raster", raster), knobs.subpixel_bits
    state.single_precision = knobs.scalar == "float"
    image.set_state(state)
    image.fill(scene.background)
    set_program(image, scene, dispatch)
    xy, rgb = scene.triangle_arrays()
    # Flat triangles in a scene of flat triangles take the cheaper flat path; mixed scenes interpolate, which
    # gives a flat triangle its one colour exactly.
    # 2D has no depth to correct for: perspective interpolation is the barycentric one there.
    interpolation = knobs.interpolation_for(scene.interpolation).replace("perspective", "barycentric")
    fill = TriangleFill.FLAT if scene.all_flat else _enum("interpolation", interpolation)
    image.triangles(xy, rgb, fill)
    line_xy, line_rgb = scene.line_arrays()
    image.lines(line_xy, line_rgb)
    elapsed = time.perf_counter() - started
    return Frame(
        color=image.pixels,
        primitive_id=image.primitive_ids,
        timings={"render": elapsed},
    )


def set_program(image: ImageDrawable, scene: Scene, dispatch: str = "inlined") -> None:
    """The scene's programmable interpolation (linear by default), compiled into the rasterizer."""
    program = scene.programmable
    if program is not None:
        image.set_interpolator(program.interpolator, program.bands, program.silhouette, dispatch)


def scene_texture(scene: Scene, *, flip_rows: bool = False) -> Texture | None:
    """The scene's texture as the C++ core samples it (upside down with flip_rows: v = 0 at the top row)."""
    if scene.texture is None:
        return None
    from scenes.textures import texture_pixels

    pixels = texture_pixels(scene.texture)
    return Texture(
        np.ascontiguousarray(pixels[::-1] if flip_rows else pixels),
        TextureFilter.LINEAR if scene.texture.filter == "linear" else TextureFilter.NEAREST,
        TextureWrap.CLAMP_TO_EDGE if scene.texture.wrap == "clamp" else TextureWrap.REPEAT,
    )


def make_camera(spec: CameraSpec) -> Camera:
    """The C++ camera of a scene's camera section."""
    projection = Projection.PERSPECTIVE if spec.projection == "perspective" else Projection.ORTHOGRAPHIC
    if spec.type == "lab":
        return Camera(projection, spec.fov_y, spec.height, spec.near, spec.far)
    return Camera.look_at(spec.eye, spec.target, spec.up, projection, spec.fov_y, spec.height, spec.near, spec.far)


def render_state_fields(scene: Scene, knobs: RenderKnobs) -> dict[str, Any]:
    """The C++ render_state's fields for a 3D scene under the knobs (the knob table maps each value)."""
    return {
        "raster": _enum("raster", knobs.raster),
        "subpixel_bits": knobs.subpixel_bits,
        "fill": _enum("interpolation", knobs.interpolation_for(scene.interpolation)),
        "depth_mode": _enum("depth", knobs.depth),
        "depth_format": _enum("depth_format", knobs.depth_format),
        "far": scene.camera.far,
        "single_precision": knobs.scalar == "float",
        "shading": _enum("shading", knobs.shading),
        "cull_back_faces": scene.cull_back_faces,
    }


def render_state(scene: Scene, knobs: RenderKnobs = DEFAULT_KNOBS) -> RenderState:
    """The C++ render_state of a 3D scene under the knobs: every knob in one struct, for the image and the engine."""
    state = RenderState()
    for name, value in render_state_fields(scene, knobs).items():
        setattr(state, name, value)
    return state


@dataclass(frozen=True)
class Drawing3D:
    """A 3D scene drawn: the frame, and the outline of every primitive's clipped part in pixels [P, 9, 2] (empty
    [0, 9, 2] when they were not asked for)."""

    frame: Frame
    outlines: npt.NDArray[np.float64]


def cpu_mesh(
    instance: MeshInstance,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    """The renderer's own mesh stage (the lab's Mesh: load_off, auto_scale, compute_normal) on a mesh instance:
    what the CPU side draws, so that its bugs are not shared with the references (they read meshes with the
    harness's own code)."""
    mesh = Mesh()
    if instance.path is not None:
        mesh.load_off(str(instance.path))
    else:
        vertices, faces = procedural_mesh(instance)
        mesh = Mesh.from_arrays(np.ascontiguousarray(vertices), np.ascontiguousarray(faces))
    if instance.auto_scale is not None:
        mesh.auto_scale(instance.auto_scale)
    mesh.compute_normal()
    return (
        np.asarray(mesh.vertices, np.float64),
        np.asarray(mesh.faces, np.int32),
        np.asarray(mesh.normals, np.float64),
    )


def render_scene_3d(
    scene: Scene,
    knobs: RenderKnobs = DEFAULT_KNOBS,
    dispatch: str = "inlined",
    *,
    resolve_mesh: MeshResolver | None = None,
    flip_texture_rows: bool = False,
    geometry: SceneGeometry | None = None,
    unit_normals: bool = True,
    saturate: bool = True,
    strict_ties: bool = False,
    outlines: bool = True,
    threads: int = 1,
) -> Drawing3D:
    """Draw a 3D scene: triangles and mesh faces (ids 0..F-1 in that order), then lines, through the z-buffer.
    `outlines`: record each primitive's clipped outline (the comparison's; a picture alone does not need them)."""
    started = time.perf_counter()
    # resolve_mesh, flip_texture_rows, geometry (drawn instead of the scene's own), unit_normals, saturate and
    # strict_ties draw a changed scene: the diagnoses' hypotheses (crosscheck.hypotheses).
    geometry = geometry if geometry is not None else scene_geometry(scene, resolve_mesh or cpu_mesh)
    resolved = time.perf_counter()
    image = ImageDrawableZBuffer(scene.width, scene.height)
    image.fill(scene.background)
    set_program(image, scene, dispatch)
    # The half-space (gl-exact) mode samples as llvmpipe does, in 8-bit fixed point; the lab's mode by GL's formulas.
    image.set_texture(
        scene_texture(scene, flip_rows=flip_texture_rows),
        TextureArithmetic.LLVMPIPE if knobs.raster == "halfspace" else TextureArithmetic.EXACT,
    )
    # One render_state holds every knob, given to the image and to the engine alike.
    state = image.state
    for name, value in render_state_fields(scene, knobs).items():
        setattr(state, name, value)
    state.strict_ties = strict_ties
    image.set_state(state)
    engine = RenderEngine(make_camera(scene.camera), state)
    engine.record_outlines = outlines
    engine.threads = threads
    lighting = scene.lighting
    if lighting is None:
        engine.render_triangles(image, geometry.positions, geometry.colors, geometry.faces, uvs=geometry.uvs)
    else:
        engine.render_triangles(
            image,
            geometry.positions,
            geometry.colors,
            geometry.faces,
            normals=geometry.normals,
            shading=ShadingParameters(
                lighting.ambient,
                lighting.diffuse,
                lighting.specular,
                lighting.exponent,
                unit_normals=unit_normals,
                saturate=saturate,
            ),
            light=LightParameters(lighting.light_position, lighting.light_color),
            uvs=geometry.uvs,
        )
    engine.render_lines(image, geometry.line_positions, geometry.line_colors)
    finished = time.perf_counter()
    frame = Frame(
        color=image.pixels,
        depth=image.depth,
        primitive_id=image.primitive_ids,
        timings={"render": finished - resolved, "scene_geometry": resolved - started},
        texcoords=image.texcoords,
    )
    return Drawing3D(frame, np.asarray(engine.outlines, np.float64))


def clip_coordinates(scene: Scene, knobs: RenderKnobs, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float32]:
    """The CPU renderer's float32 clip coordinates of world positions [V, 3]: what the half-space modes hand GL,
    so that it rasterizes the very vertices the CPU does (the projection is checked in the lab mode, where GL
    computes it)."""
    engine = RenderEngine(make_camera(scene.camera), render_state(scene, knobs))
    return np.asarray(engine.clip_coordinates(positions, scene.width, scene.height), np.float32)
