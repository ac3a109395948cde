"""The CPU renderer driven from a scene's geometry (possibly changed by its caller): the whole draw as
`crosscheck.renderers.cpu.render_scene_3d` does it, or one primitive at a time into an empty buffer, for pictures
that composite primitives themselves (a depth test missing or reversed: the diagnoses' hypotheses, the zoo's
candidates)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from cpu_renderer._core import (
    ImageDrawableZBuffer,
    LightParameters,
    RenderEngine,
    ShadingParameters,
    TextureArithmetic,
)
from crosscheck.knobs import MODES, RenderKnobs
from crosscheck.renderers.cpu import _enum, make_camera, render_state, scene_texture, set_program
from scenes.model import Scene

if TYPE_CHECKING:
    from scenes.geometry import SceneGeometry

GL_EXACT = MODES["gl-exact"]
"""The default knobs: llvmpipe's rasterization."""

Pixels = npt.NDArray[np.uint8]


def _image(scene: Scene, knobs: RenderKnobs) -> ImageDrawableZBuffer:
    image = ImageDrawableZBuffer(scene.width, scene.height)
    image.fill(scene.background)
    image.set_single_precision(knobs.scalar == "float")
    set_program(image, scene)
    image.set_texture(
        scene_texture(scene),
        TextureArithmetic.LLVMPIPE if knobs.raster == "halfspace" else TextureArithmetic.EXACT,
    )
    image.set_depth_model(_enum("depth", knobs.depth), _enum("depth_format", knobs.depth_format), scene.camera.far)
    return image


@dataclass
class Drawer:
    """Draws a 3D scene's geometry (possibly changed by a candidate) with the CPU renderer, as render_scene_3d
    does; `lit=False` draws the geometry's colours as they are (a candidate that shaded them itself)."""

    scene: Scene
    geometry: SceneGeometry
    knobs: RenderKnobs = GL_EXACT
    lit: bool = True

    def engine(self) -> RenderEngine:
        return RenderEngine(make_camera(self.scene.camera), render_state(self.scene, self.knobs))

    def new_image(self) -> ImageDrawableZBuffer:
        return _image(self.scene, self.knobs)

    def draw_faces(self, image: ImageDrawableZBuffer, faces: npt.NDArray[np.int32]) -> None:
        g = self.geometry
        lighting = self.scene.lighting
        engine = self.engine()
        faces = np.ascontiguousarray(faces, np.int32).reshape(-1, 3)
        # Only the vertices these faces use (each vertex is transformed and lit on its own, so the same bits):
        # a face drawn alone must not transform a whole mesh.
        used, corners = np.unique(faces, return_inverse=True)
        faces = np.ascontiguousarray(corners.reshape(-1, 3), np.int32)
        positions, colors = np.ascontiguousarray(g.positions[used]), np.ascontiguousarray(g.colors[used])
        uvs = None if g.uvs is None else np.ascontiguousarray(g.uvs[used])
        if lighting is None or not self.lit:
            engine.render_triangles(image, positions, colors, faces, uvs=uvs)
        else:
            engine.render_triangles(
                image,
                positions,
                colors,
                faces,
                normals=np.ascontiguousarray(g.normals[used]),
                shading=ShadingParameters(lighting.ambient, lighting.diffuse, lighting.specular, lighting.exponent),
                light=LightParameters(lighting.light_position, lighting.light_color),
                uvs=uvs,
            )

    def draw_lines(self, image: ImageDrawableZBuffer, which: slice | None = None) -> None:
        g = self.geometry
        positions, colors = g.line_positions, g.line_colors
        if which is not None:
            positions, colors = positions[which], colors[which]
        self.engine().render_lines(image, np.ascontiguousarray(positions), np.ascontiguousarray(colors))

    def image(self) -> Pixels:
        image = self.new_image()
        self.draw_faces(image, self.geometry.faces)
        self.draw_lines(image)
        return np.array(image.pixels, np.uint8)


def geometry_of(scene: Scene) -> SceneGeometry:
    """A private copy of the scene's geometry (scene_geometry caches per process: never change its arrays)."""
    from scenes.geometry import scene_geometry  # trimesh: imported only for 3D scenes

    g = scene_geometry(scene)
    return dataclasses.replace(
        g,
        positions=g.positions.copy(),
        normals=g.normals.copy(),
        colors=g.colors.copy(),
        faces=g.faces.copy(),
        line_positions=g.line_positions.copy(),
        line_colors=g.line_colors.copy(),
        uvs=None if g.uvs is None else g.uvs.copy(),
    )


@dataclass(frozen=True)
class Fragments:
    """What one primitive draws alone: where (a mask inside the window rows, cols), its colours and depths."""

    primitive: int
    rows: slice
    cols: slice
    mask: npt.NDArray[np.bool_]
    color: Pixels
    depth: npt.NDArray[np.float32]


def _primitive_columns(drawer: Drawer) -> list[tuple[int, int]]:
    """Per primitive (faces, then lines), a range of image columns [first, last) that holds whatever it draws:
    its corners' projected columns widened by two pixels, or every column where a corner is not in front of the
    eye (clipping only shrinks a primitive's projection, the hull of its corners'). Scanning a draw's few columns
    instead of the whole image takes a 52,000-face mesh from minutes to seconds."""
    from crosscheck.renderers.cpu import clip_coordinates

    scene, g = drawer.scene, drawer.geometry
    corners = [g.positions[g.faces].reshape(-1, 3, 3), g.line_positions.reshape(-1, 2, 3)]
    out: list[tuple[int, int]] = []
    for points in corners:
        if not len(points):
            continue
        clip = clip_coordinates(scene, drawer.knobs, points.reshape(-1, 3)).astype(np.float64)
        w = clip[:, 3].reshape(len(points), -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = ((clip[:, 0] / clip[:, 3]) * 0.5 + 0.5).reshape(len(points), -1) * scene.width
        whole = ~(w > 0).all(axis=1) | ~np.isfinite(x).all(axis=1)
        low = np.where(whole, 0, np.clip(np.floor(np.nan_to_num(x.min(axis=1))) - 2, 0, scene.width))
        high = np.where(whole, scene.width, np.clip(np.ceil(np.nan_to_num(x.max(axis=1))) + 3, 0, scene.width))
        out += list(zip(low.astype(int).tolist(), high.astype(int).tolist(), strict=True))
    return out


def primitive_fragments(drawer: Drawer) -> Iterator[Fragments]:
    """Every primitive of the scene (faces in order, then lines) drawn alone through the CPU renderer: its
    fragments as it would write them into an empty buffer. One image is reused, cleared only where the primitive
    drew (its outline's bounding box, as the full render reports it)."""
    scene = drawer.scene
    image = drawer.new_image()
    depth, ids, pixels = image.depth, image.primitive_ids, image.pixels
    background = np.array(scene.background, np.uint8)
    full = (slice(0, scene.height), slice(0, scene.width))
    g = drawer.geometry
    count = len(g.faces) + len(g.line_positions)
    columns = _primitive_columns(drawer)
    for k in range(count):
        if k < len(g.faces):
            drawer.draw_faces(image, g.faces[k : k + 1])
        else:
            drawer.draw_lines(image, slice(k - len(g.faces), k - len(g.faces) + 1))
        first, last = columns[k]
        drawn = ids[full[0], first:last] != -1
        if drawn.any():
            rows_any, cols_any = np.flatnonzero(drawn.any(axis=1)), np.flatnonzero(drawn.any(axis=0))
            rows = slice(int(rows_any[0]), int(rows_any[-1]) + 1)
            cols = slice(first + int(cols_any[0]), first + int(cols_any[-1]) + 1)
            mask = drawn[rows, cols_any[0] : cols_any[-1] + 1]
            yield Fragments(k, rows, cols, mask, pixels[rows, cols].copy(), depth[rows, cols].copy())
            pixels[rows, cols] = background
            depth[rows, cols] = np.inf
            ids[rows, cols] = -1
