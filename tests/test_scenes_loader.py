"""The scene loader: the library loads, and every error names the file, the key and what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest

from scenes import STAGES, SceneError, library_paths, load_library, load_scene

VALID = """
[scene]
name = "t"
stage = "lines"
size = [10, 8]
[[lines]]
from = [1, 1]
to = [8, 6]
color = [0, 0, 0]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_scenes_library_loads_for_every_2d_stage() -> None:
    scenes = load_library()
    stages = {s.stage for s in scenes}
    assert {"lines", "triangles", "interpolation"} <= stages
    assert len({s.id for s in scenes}) == len(scenes)
    for scene in scenes:
        assert scene.description, f"{scene.id} has no description"
        assert scene.stage in STAGES


def test_scenes_valid_defaults(tmp_path: Path) -> None:
    scene = load_scene(write(tmp_path, VALID))
    assert scene.size == (10, 8) and scene.background == (255, 255, 255)
    assert scene.lines[0].colors == ((0, 0, 0), (0, 0, 0))
    assert scene.interpolation == "barycentric" and scene.tolerance is None
    resolved = scene.resolved()
    assert resolved["scene"]["background"] == [255, 255, 255]
    assert resolved["scene"]["source"] == str((tmp_path / "s.toml").resolve())


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda t: t.replace('stage = "lines"', 'stage = "voxels"'),
            r"scene.stage: expected one of lines, .*got 'voxels'",
        ),
        (lambda t: t.replace('name = "t"\n', ""), r"scene.name: missing required key"),
        (
            lambda t: t.replace("size = [10, 8]", "size = [0, 8]"),
            r"scene.size\[0\]: expected an integer in 1..16384, got 0",
        ),
        (
            lambda t: t.replace("size = [10, 8]", "size = [1000000, 8]"),
            r"scene.size\[0\]: expected an integer in 1..16384",
        ),
        (
            lambda t: t.replace("size = [10, 8]", "size = [10]"),
            r"scene.size: expected \[width, height\] .*got 1 values",
        ),
        (lambda t: t.replace("size = [10, 8]", 'size = "big"'), r"scene.size: expected .* got a string"),
        (
            lambda t: t.replace("color = [0, 0, 0]", "color = [0, 300, 0]"),
            r"lines\[0\].color\[1\]: expected an integer in 0..255, got 300",
        ),
        (
            lambda t: t.replace("color = [0, 0, 0]", "colors = [[0, 0, 0]]"),
            r"lines\[0\].colors: expected 2 colours, got 1",
        ),
        (lambda t: t.replace("color = [0, 0, 0]", ""), r"lines\[0\]: expected exactly one of 'color'"),
        (
            lambda t: t.replace("from = [1, 1]", "from = [1.5, 1]"),
            r"lines\[0\].from\[0\]: expected an integer .* got a float 1.5",
        ),
        (
            lambda t: t.replace("from = [1, 1]", "from = [nan, 1]"),
            r"lines\[0\].from\[0\]: expected an integer .* got nan",
        ),
        (
            lambda t: t.replace("to = [8, 6]", "to = [8, 6]\nwidth = 3"),
            r"lines\[0\].width: unknown key; expected one of from, to, color, colors",
        ),
        (
            lambda t: t + "\n[camera]\nfov = 3\n",
            r"camera: unknown key; expected one of scene, lines, triangles, tolerance",
        ),
        (lambda t: t.replace('name = "t"', 'name = "t"\nsize2 = 1'), r"scene.size2: unknown key"),
        (
            lambda t: t.replace("[[lines]]\nfrom = [1, 1]\nto = [8, 6]\ncolor = [0, 0, 0]\n", ""),
            r"scene: the scene draws nothing",
        ),
        (
            lambda t: t + '\n[tolerance]\nmodel = "close"\nreason = "x"\n',
            r"tolerance.model: expected one of exact, lsb, edge, deviation",
        ),
        (lambda t: t + '\n[tolerance]\nmodel = "lsb"\n', r"tolerance.reason: missing required key"),
        (
            lambda t: t + '\n[tolerance]\nmodel = "lsb"\nlsb = -1\nreason = "x"\n',
            r"tolerance.lsb: expected an integer in 0..255, got -1",
        ),
        (
            lambda t: t + "\n[[triangles]]\nvertices = [[0, 0], [1, 1]]\ncolor = [0, 0, 0]\n",
            r"triangles\[0\].vertices: expected 3 vertices \[x, y\], got 2",
        ),
        (
            lambda t: t.replace('name = "t"', 'name = "t"\ninterpolation = "cubic"'),
            r"scene.interpolation: expected one of barycentric, incremental, perspective, got 'cubic'",
        ),
        (
            lambda t: t.replace("from = [1, 1]", "from = [1, 99999999999]"),
            r"lines\[0\].from\[1\]: expected an integer in -2147483647..2147483647",
        ),
        (lambda t: "scene = 3\n" + t[t.index("[[lines]]") :], r"scene: expected a table, got an integer"),
        (lambda t: "[scene\n", r"s.toml: invalid TOML: .*line 1"),
    ],
)
def test_scenes_errors_name_file_and_key(tmp_path: Path, edit: object, message: str) -> None:
    path = write(tmp_path, edit(VALID))  # type: ignore[operator]
    with pytest.raises(SceneError, match=message) as info:
        load_scene(path)
    assert str(info.value).startswith(str(path))


def test_scenes_missing_file_and_binary_garbage(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match=r"nope.toml: no such scene file"):
        load_scene(tmp_path / "nope.toml")
    garbage = tmp_path / "g.toml"
    garbage.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(SceneError, match=r"g.toml: not UTF-8 text"):
        load_scene(garbage)


def test_scenes_unknown_stage_selection() -> None:
    with pytest.raises(SceneError, match="unknown stage 'voxel'"):
        library_paths(["voxel"])
