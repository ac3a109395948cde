"""The scene a zoo candidate is handed: a scene file (`{scene}`, TOML, read by the project's loader) or the
resolved JSON (`{scene_json}`, `Scene.resolved()`), turned back into a `Scene`.

The resolved JSON does not say everything the TOML says: a mesh's texture mapping (`uv`) and a 2D programmable
scene's `bands` and `silhouette` are not in it (they are read when present, the loader's defaults otherwise), nor
is the tolerance (a candidate has no use for it). So `{scene}` is the template's placeholder of choice: the
harness gives the scene file there when the scene has one, and the JSON otherwise.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from scenes.loader import SceneError, load_scene
from scenes.model import (
    CameraSpec,
    Lighting,
    Line2D,
    Line3D,
    MeshInstance,
    Programmable,
    Scene,
    TextureSpec,
    Triangle2D,
    Triangle3D,
)


def load_candidate_scene(path: str | Path) -> Scene:
    """The scene at `path`: resolved JSON when it is a JSON object, else a scene file for the loader."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise SceneError(f"{path}: invalid JSON: {error}") from None
        return scene_from_resolved(data)
    return load_scene(path)


def _rgb(value: Any) -> tuple[int, int, int]:
    return (int(value[0]), int(value[1]), int(value[2]))


def _vec3(value: Any) -> tuple[float, float, float]:
    return (float(value[0]), float(value[1]), float(value[2]))


def _point(value: Any) -> tuple[int, int]:
    return (int(value[0]), int(value[1]))


def scene_from_resolved(data: dict[str, Any]) -> Scene:
    """The `Scene` whose `resolved()` is `data` (KeyError or TypeError on a document of another shape)."""
    head = data["scene"]
    source = head.get("source")
    common: dict[str, Any] = {
        "name": head["name"],
        "stage": head["stage"],
        "size": (int(head["size"][0]), int(head["size"][1])),
        "background": _rgb(head["background"]),
        "description": head.get("description", ""),
        "interpolation": head["interpolation"],
        "path": Path(source) if source else None,
    }
    if "camera" not in data:
        return _scene_2d(data, head, common)
    return _scene_3d(data, head, common)


def _scene_2d(data: dict[str, Any], head: dict[str, Any], common: dict[str, Any]) -> Scene:
    triangles = tuple(
        Triangle2D(
            (_point(t["vertices"][0]), _point(t["vertices"][1]), _point(t["vertices"][2])),
            (_rgb(t["colors"][0]), _rgb(t["colors"][1]), _rgb(t["colors"][2])),
            bool(t["flat"]),
        )
        for t in data["triangles"]
    )
    lines = tuple(
        Line2D(_point(ln["from"]), _point(ln["to"]), (_rgb(ln["colors"][0]), _rgb(ln["colors"][1])))
        for ln in data["lines"]
    )
    two_d = common["stage"] == "programmable"
    programmable = None
    if two_d:
        programmable = Programmable(
            interpolator=head.get("interpolator", "linear"),
            bands=int(head.get("bands", 4)),
            silhouette=float(head.get("silhouette", 0.0)),
        )
    return Scene(**common, triangles=triangles, lines=lines, programmable=programmable, two_d=two_d)


def _scene_3d(data: dict[str, Any], head: dict[str, Any], common: dict[str, Any]) -> Scene:
    cam = data["camera"]
    camera = CameraSpec(
        type=cam["type"],
        projection=cam["projection"],
        fov_y=float(cam["fov_y"]),
        height=float(cam["height"]),
        near=float(cam["near"]),
        far=float(cam["far"]),
        eye=_vec3(cam["eye"]),
        target=_vec3(cam["target"]),
        up=_vec3(cam["up"]),
    )
    lighting = None
    if data.get("shading") is not None and data.get("light") is not None:
        sha, light = data["shading"], data["light"]
        lighting = Lighting(
            ambient=float(sha["ambient"]),
            diffuse=float(sha["diffuse"]),
            specular=float(sha["specular"]),
            exponent=float(sha["exponent"]),
            light_position=_vec3(light["position"]),
            light_color=_rgb(light["color"]),
        )
    triangles = []
    for t in data["triangles"]:
        colors = (_rgb(t["colors"][0]), _rgb(t["colors"][1]), _rgb(t["colors"][2]))
        normals = t.get("normals")
        uvs = t.get("uvs")
        triangles.append(
            Triangle3D(
                (_vec3(t["vertices"][0]), _vec3(t["vertices"][1]), _vec3(t["vertices"][2])),
                colors,
                colors[0] == colors[1] == colors[2],
                None if normals is None else (_vec3(normals[0]), _vec3(normals[1]), _vec3(normals[2])),
                None if uvs is None else tuple((float(u), float(v)) for u, v in uvs),  # type: ignore[arg-type]
            )
        )
    meshes = tuple(
        MeshInstance(
            source=m["source"],
            path=Path(m["path"]) if m.get("path") else None,
            procedural=m.get("procedural"),
            segments=(int(m["segments"][0]), int(m["segments"][1])),
            radii=(float(m["radii"][0]), float(m["radii"][1])),
            color=_rgb(m["color"]),
            patches=bool(m["patches"]),
            uv=m.get("uv"),
            auto_scale=None if m.get("auto_scale") is None else float(m["auto_scale"]),
            rotate=_vec3(m["rotate"]),
            translate=_vec3(m["translate"]),
        )
        for m in data["meshes"]
    )
    lines = tuple(
        Line3D(_vec3(ln["from"]), _vec3(ln["to"]), (_rgb(ln["colors"][0]), _rgb(ln["colors"][1])))
        for ln in data["lines"]
    )
    program = data.get("programmable")
    programmable = (
        None
        if program is None
        else Programmable(program["interpolator"], int(program["bands"]), float(program["silhouette"]))
    )
    texture = None
    tex = data.get("texture")
    if tex is not None:
        skimage = tex["source"].removeprefix("skimage:") if tex["source"].startswith("skimage:") else None
        texture = TextureSpec(
            source=tex["source"],
            path=Path(tex["path"]) if tex.get("path") else None,
            skimage=skimage,
            filter=tex["filter"],
            wrap=tex["wrap"],
        )
    return Scene(
        **common,
        triangles_3d=tuple(triangles),
        meshes=meshes,
        lines_3d=lines,
        camera=camera,
        lighting=lighting,
        cull_back_faces=bool(head["cull_back_faces"]),
        programmable=programmable,
        texture=texture,
    )
