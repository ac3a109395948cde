"""A 3D scene resolved into the arrays both renderers draw: the same world-space vertices on every side."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from cpu_renderer._core import Mesh
from scenes import meshes
from scenes.model import MeshInstance, Scene, Vec3


@dataclass(frozen=True)
class SceneGeometry:
    """Indexed triangles (scene triangles first, then each mesh's faces) and segments, in world coordinates."""

    positions: npt.NDArray[np.float64]  # [V, 3]
    normals: npt.NDArray[np.float64]  # [V, 3], unit (zero where undefined)
    colors: npt.NDArray[np.uint8]  # [V, 3]
    faces: npt.NDArray[np.int32]  # [F, 3]
    line_positions: npt.NDArray[np.float64]  # [L, 2, 3]
    line_colors: npt.NDArray[np.uint8]  # [L, 2, 3]
    uvs: npt.NDArray[np.float64] | None = None  # [V, 2] texture coordinates, when the scene has any

    @property
    def triangle_count(self) -> int:
        return len(self.faces)

    @property
    def primitive_count(self) -> int:
        return len(self.faces) + len(self.line_positions)


def rotation(degrees: Vec3) -> npt.NDArray[np.float64]:
    """Rotation about x, then y, then z (angles in degrees)."""
    ax, ay, az = (math.radians(d) for d in degrees)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return np.asarray(rz @ ry @ rx, dtype=np.float64)


def _unit(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.asarray(np.where(n > 0, v / np.where(n > 0, n, 1), 0.0), dtype=np.float64)


def mesh_uvs(vertices: npt.NDArray[np.float64], mapping: str) -> npt.NDArray[np.float64]:
    """Texture coordinates of a mesh's (untransformed) vertices. spherical: longitude and latitude about the
    bounding box's centre, u = 1/2 facing the lab's camera (-z) and the seam behind; planar: x and y across the
    bounding box, v = 1 at the top (the lab's y points down)."""
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    if mapping == "planar":
        span = np.where(high - low > 0, high - low, 1.0)
        u = (vertices[:, 0] - low[0]) / span[0]
        v = 1.0 - (vertices[:, 1] - low[1]) / span[1]
    else:
        d = vertices - (low + high) / 2
        r = np.linalg.norm(d, axis=1)
        u = 0.5 + np.arctan2(d[:, 0], -d[:, 2]) / (2 * math.pi)
        v = 0.5 - np.arcsin(np.clip(-d[:, 1] / np.where(r > 0, r, 1.0), -1.0, 1.0)) / math.pi
        v = 1.0 - v
    return np.ascontiguousarray(np.stack([u, v], axis=1), np.float64)


def _mesh_arrays(
    instance: MeshInstance,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.uint8],
    npt.NDArray[np.int32],
    npt.NDArray[np.float64] | None,
]:
    """Vertices, normals, colours and faces of one placed mesh (the lab's load_off, compute_normal,
    fill_color and auto_scale, then the scene's rotation and translation)."""
    patches: npt.NDArray[np.int32] | None = None
    if instance.path is not None:
        mesh = Mesh()
        mesh.load_off(str(instance.path))
        patches = np.arange(len(mesh.faces), dtype=np.int32)
    else:
        if instance.procedural == "sphere":
            v, f, patches = meshes.sphere(instance.segments)
        elif instance.procedural == "torus":
            v, f, patches = meshes.torus(instance.segments, instance.radii)
        else:
            v, f, patches = meshes.cube()
        mesh = Mesh.from_arrays(np.ascontiguousarray(v), np.ascontiguousarray(f))
    if instance.auto_scale is not None:
        mesh.auto_scale(instance.auto_scale)
    mesh.compute_normal()
    uvs = None if instance.uv is None else mesh_uvs(np.asarray(mesh.vertices, np.float64), instance.uv)
    r = rotation(instance.rotate)
    positions: npt.NDArray[np.float64] = np.asarray(mesh.vertices @ r.T + np.array(instance.translate), np.float64)
    normals: npt.NDArray[np.float64] = np.asarray(mesh.normals @ r.T, np.float64)
    faces: npt.NDArray[np.int32] = np.asarray(mesh.faces, np.int32)
    colors: npt.NDArray[np.uint8] = np.tile(np.array(instance.color, np.uint8), (len(positions), 1))
    if instance.patches:
        # One colour per patch: every face gets its own three vertices (normals kept from the shared ones).
        corners = faces.reshape(-1)
        positions, normals = positions[corners], normals[corners]
        uvs = None if uvs is None else uvs[corners]
        colors = np.repeat(meshes.patch_colors(patches), 3, axis=0)
        faces = np.arange(len(corners), dtype=np.int32).reshape(-1, 3)
    return positions, normals, colors, faces, uvs


@functools.lru_cache(maxsize=8)
def scene_geometry(scene: Scene) -> SceneGeometry:
    """Resolve a 3D scene once per process (renderers on both sides call this with the same scene)."""
    positions: list[npt.NDArray[np.float64]] = []
    normals: list[npt.NDArray[np.float64]] = []
    colors: list[npt.NDArray[np.uint8]] = []
    faces: list[npt.NDArray[np.int32]] = []
    uvs: list[npt.NDArray[np.float64]] = []
    count = 0
    if scene.triangles_3d:
        v = np.array([t.vertices for t in scene.triangles_3d], np.float64)  # [T, 3, 3]
        face_normal = _unit(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]))
        n = np.array(
            [t.normals if t.normals is not None else (face_normal[i],) * 3 for i, t in enumerate(scene.triangles_3d)],
            np.float64,
        )
        positions.append(v.reshape(-1, 3))
        normals.append(_unit(n.reshape(-1, 3)))
        colors.append(np.array([t.colors for t in scene.triangles_3d], np.uint8).reshape(-1, 3))
        faces.append(np.arange(3 * len(v), dtype=np.int32).reshape(-1, 3))
        uvs.append(
            np.array(
                [t.uvs if t.uvs is not None else ((0.0, 0.0),) * 3 for t in scene.triangles_3d], np.float64
            ).reshape(-1, 2)
        )
        count = 3 * len(v)
    for instance in scene.meshes:
        p, n, c, f, uv = _mesh_arrays(instance)
        uvs.append(uv if uv is not None else np.zeros((len(p), 2)))
        positions.append(p)
        normals.append(n)
        colors.append(c)
        faces.append(f + count)
        count += len(p)
    lines = scene.lines_3d
    return SceneGeometry(
        positions=np.ascontiguousarray(np.concatenate(positions) if positions else np.zeros((0, 3)), np.float64),
        normals=np.ascontiguousarray(np.concatenate(normals) if normals else np.zeros((0, 3)), np.float64),
        colors=np.ascontiguousarray(np.concatenate(colors) if colors else np.zeros((0, 3)), np.uint8),
        faces=np.ascontiguousarray(np.concatenate(faces) if faces else np.zeros((0, 3)), np.int32),
        line_positions=np.ascontiguousarray(
            np.array([(ln.start, ln.end) for ln in lines], np.float64).reshape(-1, 2, 3)
        ),
        line_colors=np.ascontiguousarray(np.array([ln.colors for ln in lines], np.uint8).reshape(-1, 2, 3)),
        uvs=np.ascontiguousarray(np.concatenate(uvs), np.float64) if scene.texture is not None and uvs else None,
    )
