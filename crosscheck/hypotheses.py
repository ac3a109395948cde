"""Pictures of mistakes for the diagnoses (reports.diagnose): the scene drawn by the lab's renderer with one thing
changed — the interpolation, the texture sampled upside down, the depth test dropped or reversed, back-face
culling with the wrong winding. They only name a mistake once the judge has failed a scene; no verdict rests on
them."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers.cpu import cpu_mesh, render_scene, render_scene_3d
from scenes.model import MeshInstance, Scene

# Drawing each primitive alone to composite it without (or with a reversed) depth test: scenes of at most this
# many triangles (the zbuffer and projection stages').
COMPOSITE_LIMIT = 64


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
    return None


def _reversed_faces(
    instance: MeshInstance,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    vertices, faces, normals = cpu_mesh(instance)
    return vertices, np.ascontiguousarray(faces[:, ::-1]), normals


def _composite(scene: Scene, knobs: RenderKnobs, *, reverse: bool) -> Frame | None:
    """The scene's triangles each drawn alone, composited in drawing order: the last wins (no depth test) or
    the farthest (the test reversed)."""
    if scene.meshes or scene.lines_3d or not 0 < len(scene.triangles_3d) <= COMPOSITE_LIMIT:
        return None
    color = np.empty((scene.height, scene.width, 3), np.uint8)
    color[:] = scene.background
    depth = np.full((scene.height, scene.width), np.inf if not reverse else -np.inf, np.float32)
    ids = np.full((scene.height, scene.width), -1, np.int32)
    for index, triangle in enumerate(scene.triangles_3d):
        alone = render_scene(dataclasses.replace(scene, triangles_3d=(triangle,)), knobs)
        assert alone.primitive_id is not None and alone.depth is not None
        drawn = alone.primitive_id >= 0
        if reverse:
            drawn &= alone.depth > depth
            depth[drawn] = alone.depth[drawn]
        color[drawn] = alone.color[drawn]
        ids[drawn] = index
    return Frame(color=color, primitive_id=ids)
