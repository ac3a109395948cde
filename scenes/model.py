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
TOLERANCE_MODELS = ("exact", "lsb", "edge", "deviation", "silhouette", "coverage", "texel", "band")
INTERPOLATIONS = ("barycentric", "incremental", "perspective")
INTERPOLATORS = ("linear", "step", "cartoon", "posterize")
TEXTURE_FILTERS = ("nearest", "linear")
TEXTURE_WRAPS = ("repeat", "clamp")
SKIMAGE_TEXTURES = ("checkerboard", "chelsea", "astronaut", "coffee", "rocket", "camera", "brick", "grass", "gravel")

STAGES_2D = ("lines", "triangles", "interpolation")
PROJECTIONS = ("perspective", "orthographic")
CAMERA_TYPES = ("lab", "look_at")
PROCEDURAL_MESHES = ("sphere", "torus", "cube")
MESH_UV_MAPPINGS = ("spherical", "planar")

RGB = tuple[int, int, int]
Point2D = tuple[int, int]
Vec3 = tuple[float, float, float]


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
class Line3D:
    """A segment between two world points; colour (and the lab's view z) interpolated along it."""

    start: Vec3
    end: Vec3
    colors: tuple[RGB, RGB]


@dataclass(frozen=True)
class Triangle3D:
    """A world-space triangle; `normals` per vertex, or None for the face normal (when lit)."""

    vertices: tuple[Vec3, Vec3, Vec3]
    colors: tuple[RGB, RGB, RGB]
    flat: bool
    normals: tuple[Vec3, Vec3, Vec3] | None = None
    uvs: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None = None


@dataclass(frozen=True)
class MeshInstance:
    """A mesh placed in the scene: an OFF file, a CGAL mesh by name, or a procedural one, then transformed:
    auto-scaled (the lab's auto_scale: centred, largest side `auto_scale`), rotated (degrees about x, then y,
    then z) and translated."""

    source: str  # what the scene file said: "file:...", "cgal:NAME" or "procedural:NAME"
    path: Path | None = None  # the resolved OFF file, when there is one
    procedural: str | None = None
    segments: tuple[int, int] = (16, 12)
    radii: tuple[float, float] = (1.0, 0.35)  # torus: major, minor
    color: RGB = (255, 0, 0)
    patches: bool = False  # colour each face (of a procedural mesh: each quad) to show the triangulation
    uv: str | None = None  # texture coordinates: "spherical" or "planar" (of the untransformed mesh), or none
    auto_scale: float | None = None
    rotate: Vec3 = (0.0, 0.0, 0.0)
    translate: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class CameraSpec:
    """The lab's camera (origin, x right, y down, looking along +z) or a look-at camera."""

    type: str = "lab"
    projection: str = "perspective"
    fov_y: float = 60.0
    height: float = 2.0  # orthographic: the visible height in world units
    near: float = 0.1
    far: float = 100.0
    eye: Vec3 = (0.0, 0.0, 0.0)
    target: Vec3 = (0.0, 0.0, 1.0)
    up: Vec3 = (0.0, -1.0, 0.0)


@dataclass(frozen=True)
class Lighting:
    """The lab's shading_parameters and light_parameters; the light is in the camera's frame."""

    ambient: float
    diffuse: float
    specular: float
    exponent: float
    light_position: Vec3
    light_color: RGB = (255, 255, 255)


@dataclass(frozen=True)
class Programmable:
    """The programmable interpolation (lab part 6) a scene is drawn with."""

    interpolator: str = "linear"
    bands: int = 4  # cartoon, posterize
    silhouette: float = 0.0  # cartoon: the dark band where <n, to camera> < silhouette (0: none)


@dataclass(frozen=True)
class TextureSpec:
    """A texture: an image file (PNG or PPM) or one of scikit-image's bundled images, and how it is sampled.
    (u, v) = (0, 0) is the image's bottom-left corner, (1, 1) its top-right, as in OpenGL."""

    source: str  # what the scene file said: "file:..." or "skimage:NAME"
    path: Path | None = None
    skimage: str | None = None
    filter: str = "nearest"
    wrap: str = "repeat"


@dataclass(frozen=True)
class Tolerance:
    """A named tolerance model: `lsb` is the per-channel deviation allowed on pixels the model does not excuse."""

    model: str
    lsb: int = 0
    reason: str = ""
    depth: float | None = None  # relative depth error allowed; None: the default (reports.tolerance)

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
    lines_3d: tuple[Line3D, ...] = ()
    triangles_3d: tuple[Triangle3D, ...] = ()
    meshes: tuple[MeshInstance, ...] = ()
    camera: CameraSpec = CameraSpec()
    lighting: Lighting | None = None  # None: unlit, vertex colours as given
    cull_back_faces: bool = False
    tolerance: Tolerance | None = None
    path: Path | None = field(default=None, compare=False)
    programmable: Programmable | None = None
    texture: TextureSpec | None = None
    two_d: bool = False  # a programmable scene without a camera: the lab's 2D pixel primitives
    # Given by a run that draws several scene files (scenes.loader.scene_ids): unique among them by path.
    scene_id: str | None = field(default=None, compare=False)

    @property
    def interpolator(self) -> str:
        return "linear" if self.programmable is None else self.programmable.interpolator

    @property
    def id(self) -> str:
        """A stable identifier: stage/file-stem for library scenes; a run's own (unique by path) when it set one."""
        if self.scene_id is not None:
            return self.scene_id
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
        return self.is_3d

    @property
    def is_3d(self) -> bool:
        return self.stage not in STAGES_2D and not self.two_d

    @property
    def primitive_count(self) -> int:
        """Primitives named in the file (a mesh counts once; its faces are counted when resolved)."""
        return len(self.triangles) + len(self.lines) + len(self.triangles_3d) + len(self.lines_3d) + len(self.meshes)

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
        if self.is_3d:
            return self._resolved_3d()
        return {
            "scene": {
                "name": self.name,
                "stage": self.stage,
                "description": self.description,
                "size": list(self.size),
                "background": list(self.background),
                "interpolation": self.interpolation,
                "interpolator": self.interpolator,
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

    def _resolved_3d(self) -> dict[str, Any]:
        camera = self.camera
        lighting = self.lighting
        return {
            "scene": {
                "name": self.name,
                "stage": self.stage,
                "description": self.description,
                "size": list(self.size),
                "background": list(self.background),
                "interpolation": self.interpolation,
                "cull_back_faces": self.cull_back_faces,
                "source": str(self.path.resolve()) if self.path else None,
            },
            "camera": {
                "type": camera.type,
                "projection": camera.projection,
                "fov_y": camera.fov_y,
                "height": camera.height,
                "near": camera.near,
                "far": camera.far,
                "eye": list(camera.eye),
                "target": list(camera.target),
                "up": list(camera.up),
                "frame": "x right, y down, z forward (the lab's); pixel = floor(window coordinates)",
            },
            "shading": None
            if lighting is None
            else {
                "ambient": lighting.ambient,
                "diffuse": lighting.diffuse,
                "specular": lighting.specular,
                "exponent": lighting.exponent,
            },
            "light": None
            if lighting is None
            else {"position": list(lighting.light_position), "color": list(lighting.light_color)},
            "triangles": [
                {
                    "vertices": [list(v) for v in t.vertices],
                    "colors": [list(c) for c in t.colors],
                    "normals": None if t.normals is None else [list(n) for n in t.normals],
                    "uvs": None if t.uvs is None else [list(uv) for uv in t.uvs],
                }
                for t in self.triangles_3d
            ],
            "meshes": [
                {
                    "source": m.source,
                    "path": str(m.path.resolve()) if m.path else None,
                    "procedural": m.procedural,
                    "segments": list(m.segments),
                    "radii": list(m.radii),
                    "color": list(m.color),
                    "patches": m.patches,
                    "auto_scale": m.auto_scale,
                    "rotate": list(m.rotate),
                    "translate": list(m.translate),
                }
                for m in self.meshes
            ],
            "lines": [
                {"from": list(ln.start), "to": list(ln.end), "colors": [list(c) for c in ln.colors]}
                for ln in self.lines_3d
            ],
            "programmable": None
            if self.programmable is None
            else {
                "interpolator": self.programmable.interpolator,
                "bands": self.programmable.bands,
                "silhouette": self.programmable.silhouette,
            },
            "texture": None
            if self.texture is None
            else {
                "source": self.texture.source,
                "path": str(self.texture.path.resolve()) if self.texture.path else None,
                "filter": self.texture.filter,
                "wrap": self.texture.wrap,
                "uv": "(0, 0) at the image's bottom-left, (1, 1) at its top-right (OpenGL's)",
                "modulate": "texel x colour / 255",
            },
            "primitive_order": "triangles, then each mesh's faces, then lines; ids count from 0 in that order",
        }
