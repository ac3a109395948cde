"""The zoo's candidates: each draws a scene with the real CPU renderer (gl-exact) and makes one classic mistake,
by changing the scene's geometry before drawing, the knobs, or the image after it. Each `draw_*` takes a Scene
and returns uint8 [H, W, 3] pixels (row 0 at the top)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

import cpu_renderer._core as core
from crosscheck.renderers.cpu import make_camera, render_scene
from crosscheck.renderers.cpu_drawer import GL_EXACT, Drawer, Pixels, geometry_of, primitive_fragments
from crosscheck.zoo import ties
from crosscheck.zoo.render import correct_frame, correct_image
from scenes.model import Scene

if TYPE_CHECKING:
    from scenes.geometry import SceneGeometry

Array = npt.NDArray[np.float64]


def draw_correct(scene: Scene) -> Pixels:
    """The correct candidate: the CPU renderer in gl-exact mode."""
    return correct_image(scene)


# --- the image after drawing --------------------------------------------------------------------------------


def draw_swapped_channels(scene: Scene) -> Pixels:
    """Red and blue swapped (an RGB/BGR mix-up on write)."""
    return np.ascontiguousarray(correct_image(scene)[:, :, ::-1])


def draw_rows_flipped(scene: Scene) -> Pixels:
    """Rows written bottom-up (GL's row order not flipped on read)."""
    return np.ascontiguousarray(correct_image(scene)[::-1])


def has_red_blue_difference(scene: Scene) -> bool:
    image = correct_image(scene)
    return bool((image[:, :, 0] != image[:, :, 2]).any())


def is_not_upside_down_symmetric(scene: Scene) -> bool:
    image = correct_image(scene)
    return bool((image != image[::-1]).any())


# --- the tie rule -----------------------------------------------------------------------------------------------


def draw_d3d(scene: Scene) -> Pixels:
    return ties.retie(scene, "d3d")


def draw_crack(scene: Scene) -> Pixels:
    return ties.retie(scene, "strict")


def _tie_rule_matters(scene: Scene, rule: str) -> bool:
    if not scene.is_3d and scene.interpolator == "step":
        return False
    pixels, _ = ties.changed_pixels(scene, rule)
    return len(pixels) > 0


def d3d_differs(scene: Scene) -> bool:
    """Some pixel centre lies on a horizontal edge (where the two legal rules disagree)."""
    return _tie_rule_matters(scene, "d3d")


def has_covered_ties(scene: Scene) -> bool:
    """Some pixel centre lies exactly on an edge shared by two triangles (a tie of both), which GL's rule gives to
    one of them and the strict rule to neither: a crack shows there (a tie on an unshared edge is no crack)."""
    if not _tie_rule_matters(scene, "strict"):
        return False
    from crosscheck.zoo.ties import BITS, boxed_triangles, coverage

    ties = np.zeros((scene.height, scene.width), np.int32)
    for tri, px, py in boxed_triangles(scene):
        _, tie = coverage(tri, "gl", px, py)
        one = 1 << BITS
        corner = np.zeros(px.shape, bool)
        for vx, vy in zip(tri.fx, tri.fy, strict=True):  # a shared edge's end on the rim is no crack
            corner |= (px * one == vx) & (py * one == vy)
        edge_tie = tie & ~corner
        ties[scene.height - 1 - py[edge_tie], px[edge_tie]] += 1
    return bool((ties >= 2).any())


# --- line end pixels --------------------------------------------------------------------------------------------


def _line_end_pixels(scene: Scene, end: int) -> list[tuple[int, int] | None]:
    """Per line, the (row, col) of its first (end=0) or last (end=1) pixel, None where that end is off-image."""
    out: list[tuple[int, int] | None] = []
    if not scene.is_3d:
        for line2d in scene.lines:
            x, y = (line2d.start, line2d.end)[end]
            out.append((y, x) if 0 <= x < scene.width and 0 <= y < scene.height else None)
        return out
    camera = make_camera(scene.camera)
    for line in scene.lines_3d:
        view = camera.to_view(list((line.start, line.end)[end]))
        if scene.camera.projection == "perspective" and not view[2] > 0:
            out.append(None)
            continue
        wx, wy, _ = camera.project(view, scene.width, scene.height)
        if not (np.isfinite(wx) and np.isfinite(wy)):
            out.append(None)
            continue
        col, row = int(np.floor(wx)), int(np.floor(wy))
        out.append((row, col) if 0 <= col < scene.width and 0 <= row < scene.height else None)
    return out


def _without_line(scene: Scene, index: int) -> Pixels:
    """The gl-exact image of the scene with one line left out."""
    if not scene.is_3d:
        lines = scene.lines[:index] + scene.lines[index + 1 :]
        return np.array(render_scene(dataclasses.replace(scene, lines=lines), GL_EXACT).color, np.uint8)
    geometry = geometry_of(scene)
    keep = np.arange(len(geometry.line_positions)) != index
    geometry = dataclasses.replace(
        geometry,
        line_positions=np.ascontiguousarray(geometry.line_positions[keep]),
        line_colors=np.ascontiguousarray(geometry.line_colors[keep]),
    )
    return Drawer(scene, geometry).image()


def _drop_line_ends(scene: Scene, end: int) -> Pixels:
    """Each line drawn without its first or last pixel: where the line itself wrote that pixel last, it shows
    what lies beneath (the scene drawn without that line)."""
    frame = correct_frame(scene)
    image = np.array(frame.color, np.uint8)
    ids = np.asarray(frame.primitive_id)
    first_line = len(geometry_of(scene).faces) if scene.is_3d else len(scene.triangles)
    for index, at in enumerate(_line_end_pixels(scene, end)):
        if at is not None and ids[at] == first_line + index:
            image[at] = _without_line(scene, index)[at]
    return image


def draw_missing_line_endpoint(scene: Scene) -> Pixels:
    return _drop_line_ends(scene, 1)


def draw_missing_first_pixel(scene: Scene) -> Pixels:
    return _drop_line_ends(scene, 0)


def _visible_line_ends(scene: Scene, end: int) -> bool:
    """Some line wrote its end pixel last, and what lies beneath differs from it."""
    frame = correct_frame(scene)
    ids = np.asarray(frame.primitive_id)
    first_line = len(geometry_of(scene).faces) if scene.is_3d else len(scene.triangles)
    for index, at in enumerate(_line_end_pixels(scene, end)):
        beneath = at is not None and ids[at] == first_line + index
        if beneath and (_without_line(scene, index)[at] != np.asarray(frame.color)[at]).any():
            return True
    return False


def has_visible_last_pixel(scene: Scene) -> bool:
    return _visible_line_ends(scene, 1)


def has_visible_first_pixel(scene: Scene) -> bool:
    return _visible_line_ends(scene, 0)


# --- the depth test ---------------------------------------------------------------------------------------------


def draw_no_depth_test(scene: Scene) -> Pixels:
    """Every primitive drawn in order over the ones before, whatever their depth (the painter's order)."""
    if not scene.is_3d:
        return correct_image(scene)  # 2D scenes have no depth test: they are drawn in order anyway
    image = np.empty((scene.height, scene.width, 3), np.uint8)
    image[:] = scene.background
    for fragments in primitive_fragments(Drawer(scene, geometry_of(scene))):
        window = image[fragments.rows, fragments.cols]
        window[fragments.mask] = fragments.color[fragments.mask]
    return image


def draw_reversed_depth_test(scene: Scene) -> Pixels:
    """GREATER instead of LESS, the buffer cleared to 0 (so that anything draws): the farthest fragment wins."""
    if not scene.is_3d:
        return correct_image(scene)
    image = np.empty((scene.height, scene.width, 3), np.uint8)
    image[:] = scene.background
    best = np.zeros((scene.height, scene.width), np.float64)
    for fragments in primitive_fragments(Drawer(scene, geometry_of(scene))):
        depth = best[fragments.rows, fragments.cols]
        wins = fragments.mask & (fragments.depth > depth)
        depth[wins] = fragments.depth[wins]
        image[fragments.rows, fragments.cols][wins] = fragments.color[wins]
    return image


def has_overlaps(scene: Scene) -> bool:
    """Two primitives draw the same pixel (else the order of the depth test cannot show)."""
    if not scene.is_3d:
        return False
    seen = np.zeros((scene.height, scene.width), bool)
    for fragments in primitive_fragments(Drawer(scene, geometry_of(scene))):
        window = seen[fragments.rows, fragments.cols]
        if (window & fragments.mask).any():
            return True
        window |= fragments.mask
    return False


# --- changed geometry -------------------------------------------------------------------------------------------


def _view_frame(scene: Scene) -> tuple[Array, Array]:
    """The camera's eye and rotation R (rows: right, down, forward): view = R (world - eye)."""
    camera = make_camera(scene.camera)
    rotation = np.array([camera.right, camera.down, camera.forward], np.float64)
    return np.array(camera.eye, np.float64), rotation


def _in_view(scene: Scene, world: Array) -> Array:
    eye, rotation = _view_frame(scene)
    return np.asarray((world - eye) @ rotation.T, np.float64)


def _to_world(scene: Scene, view: Array) -> Array:
    eye, rotation = _view_frame(scene)
    return np.asarray(view @ rotation + eye, np.float64)


def _focal(scene: Scene) -> float:
    return float(make_camera(scene.camera).focal_pixels(scene.height))


def _shift_half_pixel(scene: Scene, world: Array) -> Array:
    """World points moved so that they project half a pixel right and down: what a renderer sampling the pixel's
    top-left corner instead of its centre sees."""
    if len(world) == 0:
        return world
    view = _in_view(scene, world)
    scale = (
        view[:, 2] / _focal(scene)
        if scene.camera.projection == "perspective"
        else np.full(len(view), 1 / _focal(scene))
    )
    view[:, 0] += 0.5 * scale
    view[:, 1] += 0.5 * scale
    return _to_world(scene, view)


def draw_half_pixel_shift(scene: Scene) -> Pixels:
    """Coverage and colour sampled at pixel corners (i, j) instead of centres (i + 1/2, j + 1/2)."""
    if not scene.is_3d:
        if scene.interpolator == "step" or not scene.triangles:
            return correct_image(scene)
        image = core.ImageDrawable(scene.width, scene.height)
        image.fill(scene.background)
        for t in scene.triangles:
            window = [[x + 1.0, y + 1.0] for x, y in t.vertices]  # the centre (x + 1/2) seen from a corner
            image.triangle_window(window, *t.colors, subpixel_bits=GL_EXACT.subpixel_bits)
        xy, rgb = scene.line_arrays()
        image.lines(xy, rgb)
        return np.array(image.pixels, np.uint8)
    geometry = geometry_of(scene)
    lines = geometry.line_positions.reshape(-1, 3)
    geometry = dataclasses.replace(
        geometry,
        positions=np.ascontiguousarray(_shift_half_pixel(scene, geometry.positions)),
        line_positions=np.ascontiguousarray(_shift_half_pixel(scene, lines).reshape(-1, 2, 3)),
    )
    return Drawer(scene, geometry).image()


def has_triangles(scene: Scene) -> bool:
    if not scene.is_3d:
        return bool(scene.triangles) and scene.interpolator != "step"
    return True


NEAR_MARGIN = 1.001


def _unclip_near(scene: Scene, world: Array) -> Array:
    """Points before the near plane (or behind the eye) moved along their line through the eye to where the
    division by z puts them on the screen, in front of the near plane: the renderer, which clips, then draws the
    triangle a renderer without near clipping draws (a vertex behind the eye lands mirrored through the centre)."""
    if len(world) == 0:
        return world
    view = _in_view(scene, world)
    near = scene.camera.near * NEAR_MARGIN
    z = view[:, 2]
    moved = z < near
    if not moved.any():
        return world
    z_eff = np.where(z == 0, -1e-9 * near, z)
    factor = np.maximum(np.abs(z_eff), near) / z_eff
    out = world.copy()
    out[moved] = _to_world(scene, view[moved] * factor[moved, None])
    return out


def draw_no_near_clipping(scene: Scene) -> Pixels:
    if not scene.is_3d or scene.camera.projection != "perspective":
        return correct_image(scene)
    geometry = geometry_of(scene)
    lines = geometry.line_positions.reshape(-1, 3)
    geometry = dataclasses.replace(
        geometry,
        positions=np.ascontiguousarray(_unclip_near(scene, geometry.positions)),
        line_positions=np.ascontiguousarray(_unclip_near(scene, lines).reshape(-1, 2, 3)),
    )
    return Drawer(scene, geometry).image()


def crosses_near_plane(scene: Scene) -> bool:
    """Some vertex lies before the near plane of a perspective camera."""
    if not scene.is_3d or scene.camera.projection != "perspective":
        return False
    geometry = geometry_of(scene)
    used = geometry.positions[np.unique(geometry.faces)] if len(geometry.faces) else np.zeros((0, 3))
    points = np.concatenate([used, geometry.line_positions.reshape(-1, 3)])
    return bool(len(points)) and bool((_in_view(scene, points)[:, 2] < scene.camera.near).any())


def draw_texture_v_not_flipped(scene: Scene) -> Pixels:
    """Texture rows read with v = 0 at the image's top row (OpenGL's v = 0 is its bottom)."""
    geometry = geometry_of(scene)
    if not scene.is_3d or geometry.uvs is None:
        return correct_image(scene)
    uvs = geometry.uvs.copy()
    uvs[:, 1] = 1.0 - uvs[:, 1]
    return Drawer(scene, dataclasses.replace(geometry, uvs=np.ascontiguousarray(uvs))).image()


def is_textured(scene: Scene) -> bool:
    if not scene.is_3d or scene.texture is None:
        return False
    from scenes.textures import texture_pixels

    pixels = texture_pixels(scene.texture)
    return bool((pixels != pixels[::-1]).any())


def draw_wrong_winding(scene: Scene) -> Pixels:
    """Back-face culling with the winding reversed: the front faces are culled, the back faces drawn."""
    geometry = geometry_of(scene)
    if not scene.is_3d or not scene.cull_back_faces:
        return correct_image(scene)
    faces = np.ascontiguousarray(geometry.faces[:, [0, 2, 1]])
    return Drawer(scene, dataclasses.replace(geometry, faces=faces)).image()


def culls_back_faces(scene: Scene) -> bool:
    return scene.is_3d and scene.cull_back_faces and len(geometry_of(scene).faces) > 0


# --- the knobs --------------------------------------------------------------------------------------------------

_SWAPPED = {"barycentric": "incremental", "incremental": "barycentric"}


def draw_wrong_interpolation(scene: Scene) -> Pixels:
    """Incremental (the lab's two linear steps) where the scene asks for barycentric, or the other way round."""
    wrong = _SWAPPED.get(scene.interpolation)
    if wrong is None:
        return correct_image(scene)
    return np.array(render_scene(scene, dataclasses.replace(GL_EXACT, interpolation=wrong)).color, np.uint8)


def draw_affine_interpolation(scene: Scene) -> Pixels:
    """Screen-space (affine) interpolation where the scene asks for perspective-correct."""
    if scene.interpolation != "perspective":
        return correct_image(scene)
    knobs = dataclasses.replace(GL_EXACT, interpolation="barycentric")
    return np.array(render_scene(scene, knobs).color, np.uint8)


def _varies(scene: Scene) -> bool:
    """Some primitive has attributes that vary over it (colours, lighting or texture)."""
    if not scene.is_3d:
        return (
            scene.interpolator != "step" and any(len(set(t.colors)) > 1 for t in scene.triangles) and not scene.all_flat
        )
    if scene.lighting is not None or scene.texture is not None:
        return True
    return any(len(set(t.colors)) > 1 for t in scene.triangles_3d)


def asks_interpolation(scene: Scene) -> bool:
    return scene.interpolation in _SWAPPED and _varies(scene)


def asks_perspective(scene: Scene) -> bool:
    return scene.interpolation == "perspective" and _varies(scene)


# --- shading in the candidate ---------------------------------------------------------------------------------


def _lab_shading(scene: Scene, view: Array, normals: Array, colors: npt.NDArray[np.uint8]) -> Array:
    """The lab's per-vertex model (fragment.cpp's shading) in numpy, unclamped: [V, 3] float channels."""
    lighting = scene.lighting
    assert lighting is not None
    to_light = np.array(lighting.light_position, np.float64) - view
    to_light /= np.maximum(np.linalg.norm(to_light, axis=1, keepdims=True), 1e-300)
    dot = np.sum(normals * to_light, axis=1)
    mirrored = normals * (2.0 * dot)[:, None] - to_light
    if scene.camera.projection == "orthographic":
        to_camera = np.tile(np.array([0.0, 0.0, -1.0]), (len(view), 1))
    else:
        to_camera = -view / np.maximum(np.linalg.norm(view, axis=1, keepdims=True), 1e-300)
    diffuse = np.maximum(0.0, dot)
    specular = np.power(np.maximum(0.0, np.sum(mirrored * to_camera, axis=1)), lighting.exponent)
    material = colors.astype(np.float64)
    light = np.array(lighting.light_color, np.float64) / 255.0
    value = (
        lighting.ambient * material
        + lighting.diffuse * diffuse[:, None] * material
        + lighting.specular * specular[:, None] * light[None, :]
    )
    return np.asarray(np.nan_to_num(value, nan=0.0), np.float64)


def _draw_shaded(scene: Scene, geometry: SceneGeometry, colors: npt.NDArray[np.uint8]) -> Pixels:
    """The geometry drawn with the candidate's own vertex colours (its shading), unlit."""
    return Drawer(scene, dataclasses.replace(geometry, colors=np.ascontiguousarray(colors)), lit=False).image()


def _raw_normals(scene: Scene, geometry: SceneGeometry) -> Array:
    """The normals as a renderer that never normalises has them: a triangle's given normals as given, otherwise
    the sum of the (area-weighted) cross products of the faces around a vertex."""
    positions, faces = geometry.positions, geometry.faces
    raw = np.zeros_like(positions)
    cross = np.cross(positions[faces[:, 1]] - positions[faces[:, 0]], positions[faces[:, 2]] - positions[faces[:, 0]])
    for k in range(3):
        np.add.at(raw, faces[:, k], cross)
    for i, t in enumerate(scene.triangles_3d):  # explicit triangles come first, three vertices each
        for k in range(3):
            raw[3 * i + k] = t.normals[k] if t.normals is not None else cross[i]
    return raw


def draw_unnormalized_normals(scene: Scene) -> Pixels:
    """The lab's shading with normals that were never normalised (nor after the transform)."""
    if not scene.is_3d or scene.lighting is None:
        return correct_image(scene)
    geometry = geometry_of(scene)
    _, rotation = _view_frame(scene)
    view = _in_view(scene, geometry.positions)
    normals = _raw_normals(scene, geometry) @ rotation.T
    value = _lab_shading(scene, view, normals, geometry.colors)
    return _draw_shaded(scene, geometry, np.clip(np.rint(value), 0, 255).astype(np.uint8))


def has_unnormalized_normals(scene: Scene) -> bool:
    if not scene.is_3d or scene.lighting is None:
        return False
    geometry = geometry_of(scene)
    length = np.linalg.norm(_raw_normals(scene, geometry)[np.unique(geometry.faces)], axis=1)
    return bool((np.abs(length - 1.0) > 1e-3).any())


def _overflow(scene: Scene) -> tuple[SceneGeometry, Array]:
    geometry = geometry_of(scene)
    _, rotation = _view_frame(scene)
    view = _in_view(scene, geometry.positions)
    normals = geometry.normals @ rotation.T
    return geometry, _lab_shading(scene, view, normals, geometry.colors)


def draw_shading_not_clamped(scene: Scene) -> Pixels:
    """The lab's shading with each channel's sum stored in 8 bits: past 255 it wraps (modulo 256) instead of
    saturating. Faces whose vertices stay in range are drawn by the renderer's own lit path."""
    if not scene.is_3d or scene.lighting is None:
        return correct_image(scene)
    geometry, value = _overflow(scene)
    wraps: npt.NDArray[np.bool_] = np.asarray((np.rint(value) > 255).any(axis=1), bool)
    if not wraps.any():
        return correct_image(scene)
    colors = (np.rint(value).astype(np.int64) % 256).astype(np.uint8)
    face_wraps: npt.NDArray[np.bool_] = np.asarray(wraps[geometry.faces].any(axis=1), bool)
    drawer = Drawer(scene, geometry)
    unlit = Drawer(scene, dataclasses.replace(geometry, colors=np.ascontiguousarray(colors)), lit=False)
    image = drawer.new_image()
    # Runs of faces in drawing order, each drawn by the lit path or with the wrapped colours.
    start = 0
    for end in range(1, len(face_wraps) + 1):
        if end == len(face_wraps) or face_wraps[end] != face_wraps[start]:
            (unlit if face_wraps[start] else drawer).draw_faces(image, geometry.faces[start:end])
            start = end
    drawer.draw_lines(image)
    return np.array(image.pixels, np.uint8)


def overflows(scene: Scene) -> bool:
    """Some vertex's shaded channel passes 255."""
    if not scene.is_3d or scene.lighting is None:
        return False
    geometry, value = _overflow(scene)
    used = np.unique(geometry.faces)
    return bool((np.rint(value[used]) > 255).any())


def drawn_beyond_tolerance(
    draw: Callable[[Scene], Pixels], structural: Callable[[Scene], bool]
) -> Callable[[Scene], bool]:
    """Whether a scene shows a colour mistake beyond the stage's own tolerance (gl-exact, as the selftest judges):
    a difference no larger than the rounding the stage allows, or a nearest texel on a texel boundary (either
    texel is right), is one no judge may fail."""

    def shows(scene: Scene) -> bool:
        from crosscheck.knobs import MODES
        from reports.classify import texel_ties
        from reports.tolerance import tolerance_for

        if not structural(scene):
            return False
        correct = correct_frame(scene)
        error = np.abs(draw(scene).astype(np.int16) - np.asarray(correct.color, np.int16)).max(axis=2)
        boundary = texel_ties(correct, scene)
        if boundary is not None:
            error[boundary] = 0
        return bool(error.max() > tolerance_for(scene, MODES["gl-exact"]).lsb)

    return shows


def drawn_differently(draw: Callable[[Scene], Pixels], structural: Callable[[Scene], bool]) -> Callable[[Scene], bool]:
    """Whether a scene shows a mistake whose visibility only drawing decides (rounding, constant attributes, a
    quad seen face-on): the structural condition, then the image compared with the correct one."""

    def shows(scene: Scene) -> bool:
        return structural(scene) and bool((draw(scene) != correct_image(scene)).any())

    return shows
