"""Where a report comes from, so that two reports can be compared honestly: the project's commit (and whether the
tree had uncommitted changes), the versions of the packages that draw and judge, the GL driver, the knobs, the
command line, and a content hash of every scene file and of every file it loads (meshes, textures).

Nothing here raises: what cannot be found out is "unknown" (no git, not a checkout, a file gone since).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import platform
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from scenes.model import Scene

PROJECT_ROOT = Path(__file__).resolve().parent.parent
PROJECT_DISTRIBUTION = "cpu-renderer-crosscheck"
# What draws (the references and their GL bindings) and what reads the scenes' files.
PACKAGES = ("numpy", "moderngl", "glcontext", "pyrender", "PyOpenGL", "trimesh", "Pillow", "scikit-image")
UNKNOWN = "unknown"
_GIT_TIMEOUT = 10.0
_CHUNK = 1 << 20


def git_state(root: Path = PROJECT_ROOT) -> dict[str, Any]:
    """{"commit": sha or "unknown", "dirty": bool or None}: dirty when a tracked file differs from the commit
    (untracked files are not counted: the scene hashes cover the inputs that matter)."""
    environment = {**os.environ, "GIT_OPTIONAL_LOCKS": "0", "LC_ALL": "C"}  # read only: no index refresh

    def git(*args: str) -> str | None:
        try:
            done = subprocess.run(
                # safe.directory: a CI container's root reading a checkout another user owns (read only).
                ["git", "-c", "safe.directory=*", "-C", str(root), *args], capture_output=True, text=True,
                timeout=_GIT_TIMEOUT, env=environment, stdin=subprocess.DEVNULL, check=False,
            )  # fmt: skip
        except (OSError, subprocess.SubprocessError):
            return None
        return done.stdout if done.returncode == 0 else None

    commit = git("rev-parse", "--verify", "HEAD")
    if commit is None or not commit.strip():
        return {"commit": UNKNOWN, "dirty": None}
    status = git("status", "--porcelain", "--untracked-files=no")
    return {"commit": commit.strip(), "dirty": None if status is None else bool(status.strip())}


def package_versions() -> dict[str, str]:
    """The installed version of each package that draws or judges, the project's own and Python's."""
    versions = {"python": platform.python_version()}
    for name in (PROJECT_DISTRIBUTION, *PACKAGES):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def drivers(results: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each reference's GL driver strings, as its first result that drew recorded them (Mesa's version is in
    `version`, e.g. "4.5 (Core Profile) Mesa 22.3.6")."""
    out: dict[str, dict[str, Any]] = {}
    for result in results:
        for name, outcome in (result.get("references") or {}).items():
            gl = (outcome or {}).get("gl") or {}
            if name not in out and gl.get("renderer"):
                out[name] = {k: gl[k] for k in ("vendor", "renderer", "version", "platform") if k in gl}
    return out


def display_path(path: Path) -> str:
    """A path as the report names it: relative to the project (the same on every checkout) where it lies inside,
    else absolute."""
    resolved = path.resolve()
    return resolved.relative_to(PROJECT_ROOT).as_posix() if resolved.is_relative_to(PROJECT_ROOT) else str(resolved)


def file_sha256(path: Path, cache: dict[Path, str] | None = None) -> str:
    """The file's sha256, or "unknown" when it cannot be read."""
    resolved = path.resolve()
    if cache is not None and resolved in cache:
        return cache[resolved]
    digest = hashlib.sha256()
    try:
        if not resolved.is_file():  # a FIFO would block, a device never end: not a file to hash
            raise OSError(f"{resolved}: not a regular file")
        with resolved.open("rb") as file:
            while chunk := file.read(_CHUNK):
                digest.update(chunk)
        value = digest.hexdigest()
    except OSError:
        value = UNKNOWN
    if cache is not None:
        cache[resolved] = value
    return value


def scene_inputs(path: Path, cache: dict[Path, str] | None = None) -> dict[str, Any]:
    """{"file", "sha256", "loads": {what: sha256}}: the scene file and every file it loads (mesh OFF files, a CGAL
    mesh from the cache, texture images; a scikit-image texture by the hash of its pixels)."""
    from scenes.loader import load_scene

    entry: dict[str, Any] = {"file": display_path(path), "sha256": file_sha256(path, cache), "loads": {}}
    try:
        scene = load_scene(path)
    except Exception as error:  # the run reports the scene as an error; provenance still names the file
        entry["error"] = f"{type(error).__name__}: {error}"[:300]
        return entry
    loads: dict[str, str] = {}
    for mesh in scene.meshes:
        if mesh.path is not None:
            loads[f"{mesh.source} ({display_path(mesh.path)})"] = file_sha256(mesh.path, cache)
    if scene.texture is not None:
        if scene.texture.path is not None:
            loads[f"{scene.texture.source} ({display_path(scene.texture.path)})"] = file_sha256(
                scene.texture.path, cache
            )
        else:
            loads[scene.texture.source] = _texture_sha256(scene)
    entry["loads"] = loads
    return entry


def _texture_sha256(scene: Scene) -> str:
    from scenes.textures import texture_pixels

    assert scene.texture is not None
    try:
        pixels = texture_pixels(scene.texture)
    except Exception:
        return UNKNOWN
    return hashlib.sha256(repr(pixels.shape).encode() + pixels.tobytes()).hexdigest()


def inputs_digest(scenes: dict[str, dict[str, Any]]) -> str:
    """One hash of every scene's inputs (the scene ids, their files' and their loads' hashes)."""
    digest = hashlib.sha256()
    for scene_id in sorted(scenes):
        entry = scenes[scene_id]
        digest.update(f"{scene_id}\0{entry.get('sha256')}\0".encode())
        for what, value in sorted((entry.get("loads") or {}).items()):
            digest.update(f"{what}\0{value}\0".encode())
    return digest.hexdigest()


def scenes_inputs(scene_paths: Sequence[Path], scene_ids: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Every scene's `scene_inputs`, by id (a file loaded by several scenes is hashed once)."""
    cache: dict[Path, str] = {}
    return {scene_id: scene_inputs(path, cache) for path, scene_id in zip(scene_paths, scene_ids, strict=True)}


def collect(
    scene_paths: Sequence[Path],
    scene_ids: Sequence[str],
    results: Sequence[dict[str, Any]],
    *,
    knobs: dict[str, Any],
    mode: str | None,
    argv: Sequence[str] | None = None,
    scenes: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """The provenance of a run over `scene_paths` (with their ids) that gave `results`; `argv`: the command's
    arguments (default: this process's); `scenes`: the scenes' inputs (`scenes_inputs`) if taken already."""
    if scenes is None:
        scenes = scenes_inputs(scene_paths, scene_ids)
    return {
        **git_state(),
        "packages": package_versions(),
        "drivers": drivers(results),
        "knobs": dict(knobs),
        "mode": mode,
        "command": ["crosscheck", *(sys.argv[1:] if argv is None else argv)],
        "machine": {"platform": platform.platform(), "processor": platform.machine(), "cpus": os.cpu_count()},
        "scenes": scenes,
        "inputs_sha256": inputs_digest(scenes),
    }
