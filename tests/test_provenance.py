"""Provenance: the commit and tree state from git (unknown, never a crash, outside a checkout), package versions, the
GL drivers from the results, and the content hash of every scene file and of the files it loads."""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path

import numpy as np
import pytest

from crosscheck import provenance
from crosscheck.provenance import collect, drivers, git_state, inputs_digest, package_versions, scene_inputs
from reports.html import _environment


def _git(folder: Path, *args: str) -> str:
    done = subprocess.run(
        ["git", "-C", str(folder), "-c", "user.name=t", "-c", "user.email=t@t", *args],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return done.stdout.strip()


def test_git_state_of_a_checkout_clean_then_dirty(tmp_path: Path) -> None:
    _git(tmp_path, "init", "-q")
    (tmp_path / "a.txt").write_text("one\n")
    _git(tmp_path, "add", "a.txt")
    _git(tmp_path, "commit", "-q", "-m", "one")
    (tmp_path / "untracked.txt").write_text("not counted\n")
    assert git_state(tmp_path) == {"commit": _git(tmp_path, "rev-parse", "HEAD"), "dirty": False}
    (tmp_path / "a.txt").write_text("two\n")
    assert git_state(tmp_path)["dirty"] is True


def test_git_state_unknown_outside_a_checkout_or_without_git(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))  # git must not find a repository above it
    assert git_state(tmp_path) == {"commit": "unknown", "dirty": None}
    monkeypatch.setenv("PATH", str(tmp_path))  # no git at all
    assert git_state(Path(__file__).parent) == {"commit": "unknown", "dirty": None}


def test_package_versions() -> None:
    versions = package_versions()
    assert versions["numpy"] == np.__version__
    assert set(provenance.PACKAGES) | {"python", provenance.PROJECT_DISTRIBUTION} == set(versions)
    assert all(versions.values())


def test_drivers_from_the_results() -> None:
    gl = {"vendor": "Mesa", "renderer": "llvmpipe (LLVM 15)", "version": "4.5 Mesa 22.3.6", "platform": "egl", "x": 1}
    results = [
        {"references": {"moderngl": {"skipped": "2D"}}},
        {"references": {"moderngl": {"gl": gl}, "pyrender": {"gl": {**gl, "platform": "osmesa"}}}},
    ]
    strings = {"vendor": "Mesa", "renderer": "llvmpipe (LLVM 15)", "version": "4.5 Mesa 22.3.6"}
    assert drivers(results) == {
        "moderngl": {**strings, "platform": "egl"},
        "pyrender": {**strings, "platform": "osmesa"},
    }


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


OFF = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"


def test_scene_inputs_hash_the_scene_its_mesh_files_cgal_meshes_and_texture(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "tri.off").write_text(OFF)
    cgal = tmp_path / "cgal"
    cgal.mkdir()
    (cgal / "cow.off").write_text(OFF.replace("0 1 0", "0 2 0"))
    monkeypatch.setenv("CROSSCHECK_CGAL_MESHES", str(cgal))
    texture = Path("scenes/texture/images/tiny_4x4.ppm").resolve()
    scene = tmp_path / "s.toml"
    scene.write_text(
        '[scene]\nname = "s"\nstage = "texture"\nsize = [16, 16]\n\n'
        f'[texture]\nimage = "{texture}"\n\n'
        '[[meshes]]\nfile = "tri.off"\nuv = "planar"\n\n[[meshes]]\ncgal = "cow"\nuv = "planar"\n'
    )
    entry = scene_inputs(scene)
    assert entry["file"] == str(scene.resolve()) and entry["sha256"] == _sha(scene)
    assert entry["loads"] == {
        f"file:tri.off ({(tmp_path / 'tri.off').resolve()})": _sha(tmp_path / "tri.off"),
        f"cgal:cow ({(cgal / 'cow.off').resolve()})": _sha(cgal / "cow.off"),
        f"file:{texture} (scenes/texture/images/tiny_4x4.ppm)": _sha(texture),
    }
    digest = inputs_digest({"texture/s": entry})
    (tmp_path / "tri.off").write_text(OFF.replace("1 0 0", "1 0.5 0"))  # the mesh changes, the scene file not
    changed = scene_inputs(scene)
    assert changed["sha256"] == entry["sha256"] and changed["loads"] != entry["loads"]
    assert inputs_digest({"texture/s": changed}) != digest


def test_scene_inputs_of_a_skimage_texture_hash_its_pixels() -> None:
    from scenes.loader import load_scene
    from scenes.textures import texture_pixels

    path = Path("scenes/texture/sphere_astronaut.toml")
    spec = load_scene(path).texture
    assert spec is not None and spec.skimage == "astronaut"
    pixels = texture_pixels(spec)
    expected = hashlib.sha256(repr(pixels.shape).encode() + pixels.tobytes()).hexdigest()
    assert scene_inputs(path)["loads"] == {"skimage:astronaut": expected}


def test_a_scene_that_no_longer_loads_still_has_its_hash(tmp_path: Path) -> None:
    scene = tmp_path / "broken.toml"
    scene.write_text('[scene]\nname = "b"\nstage = "mesh"\nsize = [8, 8]\n\n[[meshes]]\nfile = "gone.off"\n')
    entry = scene_inputs(scene)
    assert entry["sha256"] == _sha(scene) and entry["loads"] == {} and "gone.off" in entry["error"]
    assert scene_inputs(tmp_path / "missing.toml")["sha256"] == "unknown"


def test_collect_and_the_index_section() -> None:
    path = Path("scenes/lines/axis_and_diagonal.toml")
    record = collect([path], ["lines/axis_and_diagonal"], [], knobs={"raster": "lab"}, mode="lab",
                     argv=["run", "--stage", "lines"])  # fmt: skip
    assert record["command"] == ["crosscheck", "run", "--stage", "lines"]
    assert record["scenes"]["lines/axis_and_diagonal"]["file"] == "scenes/lines/axis_and_diagonal.toml"
    assert record["inputs_sha256"] == inputs_digest(record["scenes"])
    html = _environment().get_template("_provenance.html.j2").render(provenance=record)
    assert f"<code>{record['commit']}</code>" in html
    assert "<code>crosscheck run --stage lines</code>" in html
    assert f"<code>numpy {np.__version__}</code>" in html
    assert record["scenes"]["lines/axis_and_diagonal"]["sha256"][:16] in html
