"""A run always ends in a report: whatever fails on one scene becomes that scene's verdict, and the exit code says
0 (all passed), 1 (a verdict failed) or 2 (a scene or a reference could not be judged)."""

from __future__ import annotations

import json
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from crosscheck.cli import main
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl
ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "scenes" / "triangles" / "fan.toml"
QUAD = ROOT / "scenes" / "texture" / "quad_nearest_ppm.toml"


def _run(tmp_path: Path, *scenes: Path, jobs: int = 1) -> tuple[int, dict[str, Any], ET.Element]:
    out, junit = tmp_path / "report", tmp_path / "junit.xml"
    code = main(["run", "--platform", PLATFORM, "--jobs", str(jobs), "--out", str(out), "--junit", str(junit),
                 "--scene", *map(str, scenes)])  # fmt: skip
    return code, json.loads((out / "results.json").read_text()), ET.parse(junit).getroot()


def _broken_mesh_scene(tmp_path: Path) -> Path:
    (tmp_path / "broken.off").write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n")
    scene = tmp_path / "broken_mesh.toml"
    scene.write_text(
        '[scene]\nname = "broken"\nstage = "mesh"\nsize = [40, 40]\n\n[camera]\nnear = 0.5\nfar = 20.0\n'
        '\n[[meshes]]\nfile = "broken.off"\ncolor = [200, 0, 0]\ntranslate = [0.0, 0.0, 3.0]\n'
    )
    return scene


@pytest.mark.parametrize("jobs", [1, 2])
def test_run_errors_mesh_that_does_not_parse_is_its_scenes_error_and_the_run_goes_on(tmp_path: Path, jobs: int) -> None:
    code, results, junit = _run(tmp_path, _broken_mesh_scene(tmp_path), FAN, jobs=jobs)
    assert code == 2
    broken, fan = results["scenes"]
    assert broken["status"] == "error" and "broken.off:4" in broken["error"] and not broken["passed"]
    assert fan["status"] == "passed"
    errors = [case for case in junit.iter("testcase") if case.find("error") is not None]
    assert [case.get("name") for case in errors] == ["mesh/broken_mesh"]
    assert sum(int(suite.get("errors", "0")) for suite in junit) == 1
    assert "not judged" in (tmp_path / "report" / "mesh.html").read_text()


def test_run_errors_reference_that_raises_is_an_error_not_a_crash(tmp_path: Path) -> None:
    # pyrender's textured material cannot draw lines (its shader fails to compile on uv_0): an error for that
    # reference on that scene; moderngl still judges it.
    shutil.copytree(QUAD.parent / "images", tmp_path / "images")
    scene = tmp_path / "textured_with_line.toml"
    scene.write_text(
        QUAD.read_text() + "\n[[lines]]\nfrom = [-1.0, 0.0, 2.5]\nto = [1.0, 0.0, 2.5]\ncolor = [0, 255, 0]\n"
    )
    code, results, _ = _run(tmp_path, scene, FAN)
    outcomes = results["scenes"][0]["references"]
    if outcomes["pyrender"].get("status") != "error":
        pytest.skip("this pyrender draws textured lines")
    assert code == 2
    assert outcomes["pyrender"]["verdict"].startswith("error: pyrender:")
    assert len(outcomes["pyrender"]["verdict"]) < 800  # a compiler log is cut
    assert "differing_pixels" in outcomes["moderngl"]
    assert results["scenes"][1]["status"] == "passed"


def test_run_errors_exit_codes_documented() -> None:
    from crosscheck.cli import exit_code

    passed = {"status": "passed", "passed": True}
    failed = {"status": "failed", "passed": False}
    error = {"status": "error", "passed": False}
    assert exit_code([passed, passed]) == 0
    assert exit_code([passed, failed]) == 1
    assert exit_code([failed, error]) == 2


def test_run_errors_scene_files_that_do_not_load_are_their_own_errors_and_the_rest_is_judged(
    tmp_path: Path,
) -> None:
    # A texture bomb (a 67-byte PNG declaring 100000 x 100000), a scene file that is a pipe, and a good scene.
    import os
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    (tmp_path / "bomb.png").write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 100000, 100000, 8, 2, 0, 0, 0))
        + chunk(b"IDAT", zlib.compress(b"")) + chunk(b"IEND", b"")
    )  # fmt: skip
    bomb = tmp_path / "bomb.toml"
    bomb.write_text(QUAD.read_text().replace('image = "images/', 'image = "bomb.png" # '))
    pipe = tmp_path / "pipe.toml"
    os.mkfifo(pipe)
    code, results, junit = _run(tmp_path, bomb, pipe, FAN)
    assert code == 2
    by_id = {s["id"].rsplit("/", 1)[-1]: s for s in results["scenes"]}
    assert "bomb.png" in by_id["bomb"]["error"] and "pixel" in by_id["bomb"]["error"]
    assert "not a regular file" in by_id["pipe"]["error"]
    assert by_id["fan"]["status"] == "passed"
    assert sum(int(suite.get("errors", "0")) for suite in junit) == 2
