"""Pictures of mistakes for the diagnoses (reports.diagnose): the scene drawn by the lab's renderer with one thing
changed — the interpolation, the texture sampled upside down, the depth test dropped or reversed, back-face
culling with the wrong winding, normals never normalised, shaded channels wrapping past 255, a fill rule that
leaves every centre on an edge uncovered (cracks along shared edges). They only name a mistake once the judge has
failed a scene; no verdict rests on them."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers.cpu import cpu_mesh, render_scene, render_scene_3d
from crosscheck.renderers.cpu_drawer import Drawer, primitive_fragments
from scenes.geometry import scene_geometry, vertex_normal_sums
from scenes.model import MeshInstance, Scene


def hypotheses(scene: Scene, knobs: RenderKnobs) -> Callable[[str], Frame | None]:
    """A function from a change's name to the picture of the scene drawn with it (None: not available here)."""
    cache: dict[str, Frame | None] = {}

    def draw(change: str) -> Frame | None:
        if change not in cache:
            cache[change] = _draw(scene, knobs, change)
        return cache[change]

    return draw


def _draw(scene: Scene, knobs: RenderKnobs, change: str) -> Frame | None:
    if change.startswith("interpolation:"):
        return render_scene(scene, dataclasses.replace(knobs, interpolation=change.split(":", 1)[1]))
    if change == "texture-v-not-flipped" and scene.is_3d and scene.texture is not None:
        return render_scene_3d(scene, knobs, flip_texture_rows=True).frame
    if change == "back-face-culling-wrong-winding" and scene.is_3d and scene.cull_back_faces:
        flipped = [
            dataclasses.replace(t, vertices=t.vertices[::-1], colors=t.colors[::-1],
                                normals=None if t.normals is None else t.normals[::-1],
                                uvs=None if t.uvs is None else t.uvs[::-1])
            for t in scene.triangles_3d
        ]  # fmt: skip
        reversed_scene = dataclasses.replace(scene, triangles_3d=tuple(flipped))
        return render_scene_3d(reversed_scene, knobs, resolve_mesh=_reversed_faces).frame
    if change in ("no-depth-test", "reversed-depth-test") and scene.is_3d:
        return _composite(scene, knobs, reverse=change == "reversed-depth-test")
    if change == "unnormalized-normals" and scene.is_3d and scene.lighting is not None:
        raw = dataclasses.replace(scene_geometry(scene, _raw_normal_mesh), normals=_given_normals(scene))
        return render_scene_3d(scene, knobs, geometry=raw, unit_normals=False, outlines=False).frame
    if change == "shading-not-clamped" and scene.is_3d and scene.lighting is not None:
        return render_scene_3d(scene, knobs, saturate=False, outlines=False).frame
    if change == "half-pixel-shift" and scene.is_3d:
        geometry = scene_geometry(scene, cpu_mesh)
        lines = geometry.line_positions.reshape(-1, 3)
        shifted = dataclasses.replace(
            geometry,
            positions=_shifted_half_a_pixel(scene, geometry.positions),
            line_positions=_shifted_half_a_pixel(scene, lines).reshape(geometry.line_positions.shape),
        )
        return render_scene_3d(scene, knobs, geometry=shifted, outlines=False).frame
    if change == "crack" and scene.is_3d:
        # The tie rule is the half-space rasterizer's (the lab's scanline has none): drawn in that raster.
        halfspace = dataclasses.replace(knobs, raster="halfspace")
        return render_scene_3d(scene, halfspace, strict_ties=True, outlines=False).frame
    return None


def _shifted_half_a_pixel(scene: Scene, positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """World points moved within their planes of constant view depth by half a pixel right and down on screen: a
    renderer that samples pixel (i, j) at its top-left corner shows there what lies half a pixel up and left of
    the centre, so that its picture is the scene shifted this way."""
    from reports.geometry_oracle import camera_frame, focal_pixels, to_view

    eye, rows = camera_frame(scene.camera)
    view = to_view(np.asarray(positions, np.float64), scene.camera)
    step = 0.5 / focal_pixels(scene.camera, scene.height)  # half a pixel, in view units at depth 1
    scale = view[:, 2] if scene.camera.projection == "perspective" else np.ones(len(view))
    view[:, 0] += step * scale
    view[:, 1] += step * scale
    frame = np.asarray(rows, np.float64)  # rows: the camera's right, down and forward in world coordinates
    return np.ascontiguousarray(np.asarray(eye, np.float64) + view @ frame, np.float64)


def _raw_normal_mesh(
    instance: MeshInstance,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    """A mesh with the normals a renderer that never normalises has: at each vertex the sum of its faces' cross
    products (twice their area-weighted normals), as they come."""
    vertices, faces, _ = cpu_mesh(instance)
    return vertices, faces, vertex_normal_sums(vertices, faces)


def _given_normals(scene: Scene) -> npt.NDArray[np.float64]:
    """Every vertex's normal unnormalised: a triangle's as the scene gives it (else its face's cross product), then
    the meshes' raw sums (_raw_normal_mesh)."""
    normals = np.array(scene_geometry(scene, _raw_normal_mesh).normals, np.float64)
    for i, triangle in enumerate(scene.triangles_3d):  # explicit triangles come first, three vertices each
        v = np.array(triangle.vertices, np.float64)
        cross = np.cross(v[1] - v[0], v[2] - v[0])
        normals[3 * i : 3 * i + 3] = np.array(triangle.normals, np.float64) if triangle.normals else cross
    return normals


def _reversed_faces(
    instance: MeshInstance,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    vertices, faces, normals = cpu_mesh(instance)
    return vertices, np.ascontiguousarray(faces[:, ::-1]), normals


def _composite(scene: Scene, knobs: RenderKnobs, *, reverse: bool) -> Frame:
    """The scene's primitives (faces, then lines) each drawn alone by the lab's renderer from its own geometry,
    composited in drawing order: the last wins (no depth test), or the farthest (GREATER, the buffer cleared to
    0 so that anything draws)."""
    color = np.empty((scene.height, scene.width, 3), np.uint8)
    color[:] = scene.background
    depth = np.zeros((scene.height, scene.width), np.float64)
    ids = np.full((scene.height, scene.width), -1, np.int32)
    for fragments in primitive_fragments(Drawer(scene, scene_geometry(scene, cpu_mesh), knobs)):
        wins = fragments.mask.copy()
        if reverse:
            window = depth[fragments.rows, fragments.cols]
            wins &= fragments.depth > window
            window[wins] = fragments.depth[wins]
        color[fragments.rows, fragments.cols][wins] = fragments.color[wins]
        ids[fragments.rows, fragments.cols][wins] = fragments.primitive
    return Frame(color=color, primitive_id=ids)
