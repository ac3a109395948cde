"""`crosscheck` end to end: exit codes, report files, JUnit, external candidates."""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from crosscheck.cli import _checked_threads, main
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl
LAB_LINE = Path(__file__).resolve().parents[1] / "scenes" / "lines" / "lab_fig3_constant.toml"
LAB_TRIANGLE = Path(__file__).resolve().parents[1] / "scenes" / "triangles" / "lab_flat.toml"


def run(*args: str) -> int:
    return main(["run", "--platform", PLATFORM, "--jobs", "1", *args])


def test_cli_run_writes_report_results_and_junit(tmp_path: Path) -> None:
    out = tmp_path / "report"
    assert (
        run(
            "--scene",
            str(LAB_LINE),
            "--scene",
            str(LAB_TRIANGLE),
            "--out",
            str(out),
            "--junit",
            str(tmp_path / "j.xml"),
        )
        == 0
    )
    assert {"index.html", "lines.html", "triangles.html", "results.json"} <= {p.name for p in out.iterdir()}
    results = json.loads((out / "results.json").read_text())
    line = next(s for s in results["scenes"] if s["id"] == "lines/lab_fig3_constant")
    assert line["references"]["moderngl"]["differing_pixels"] == 1
    assert line["references"]["moderngl"]["classes"]["endpoint"] == 1
    assert line["references"]["moderngl"]["gl"]["renderer"]
    assert line["references"]["pyrender"]["gl"]["renderer"] == line["references"]["moderngl"]["gl"]["renderer"]
    assert line["references"]["pyrender"]["gl"]["platform"] == PLATFORM
    assert line["tolerance"]["model"] == "edge"
    for image in line["references"]["moderngl"]["images"].values():
        assert (out / image).is_file()
    suites = ET.parse(tmp_path / "j.xml").getroot()
    assert {s.get("name") for s in suites} == {"lines", "triangles"}
    assert all(s.get("failures") == "0" for s in suites)


def test_cli_run_fails_with_exit_1_under_a_stricter_tolerance(tmp_path: Path) -> None:
    strict = tmp_path / "strict.toml"
    strict.write_text(LAB_LINE.read_text() + '\n[tolerance]\nmodel = "exact"\nreason = "test"\n')
    out = tmp_path / "r"
    assert run("--scene", str(strict), "--out", str(out), "--reference", "moderngl") == 1
    result = json.loads((out / "results.json").read_text())["scenes"][0]
    assert result["passed"] is False and "exact: 1 pixels differ" in result["references"]["moderngl"]["verdict"]


def test_cli_bad_input_exits_2_with_one_message(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[scene]\nname = "x"\nstage = "lines"\nsize = [0, 4]\n')
    assert run("--scene", str(bad), "--out", str(tmp_path / "r")) == 2
    assert "scene.size[0]: expected an integer in 1..16384, got 0" in capsys.readouterr().err
    assert run("--scene", str(tmp_path / "missing.toml")) == 2
    assert run("--candidate", "echo no placeholder", "--scene", str(LAB_LINE)) == 2


CANDIDATE = """
import sys
from crosscheck.renderers.cpu import render_scene
from cpu_renderer.io import save_image
from scenes import load_scene
mode = sys.argv[3]
if mode == "hang":
    import time; time.sleep(30)
if mode == "crash":
    sys.exit("student renderer crashed")
frame = render_scene(load_scene(sys.argv[1]))
pixels = frame.color if mode != "small" else frame.color[:-1]
save_image(pixels.copy(), sys.argv[2])
"""


@pytest.mark.parametrize(
    ("mode", "code", "reason"),
    [
        ("ok", 0, ""),
        ("crash", 1, "exited with status 1: student renderer crashed"),
        ("hang", 1, "timed out after 2 s"),
        ("small", 1, "wrote a 50x49 image; the scene is 50x50"),
    ],
)
def test_cli_external_candidate(tmp_path: Path, mode: str, code: int, reason: str) -> None:
    script = tmp_path / "student.py"
    script.write_text(CANDIDATE)
    out = tmp_path / "r"
    command = f"{sys.executable} {script} {{scene}} {{out}} {mode}"
    timeout = "2" if mode == "hang" else "60"  # the others start Python and the renderer: slow on a loaded machine
    assert (
        run("--scene", str(LAB_LINE), "--out", str(out), "--candidate", command, "--candidate-timeout", timeout) == code
    )
    result = json.loads((out / "results.json").read_text())["scenes"][0]
    assert result["candidate"]["name"] == "candidate"
    if reason:
        assert reason in result["candidate"]["error"]
    else:
        assert result["references"]["moderngl"]["classes"]["endpoint"] == 1


def test_cli_candidate_gets_resolved_json(tmp_path: Path) -> None:
    script = tmp_path / "student_json.py"
    script.write_text(
        "import json, sys, shutil\n"
        "scene = json.load(open(sys.argv[1]))\n"
        "assert scene['scene']['background'] == [0, 0, 0], scene\n"
        "from crosscheck.renderers.cpu import render_scene\n"
        "from cpu_renderer.io import save_image\n"
        "from scenes import load_scene\n"
        "save_image(render_scene(load_scene(scene['scene']['source'])).color.copy(), sys.argv[2])\n"
    )
    command = f"{sys.executable} {script} {{scene_json}} {{out}}"
    assert run("--scene", str(LAB_LINE), "--out", str(tmp_path / "r"), "--candidate", command) == 0


@pytest.mark.parametrize("renderer", ["cpu", "moderngl", "pyrender"])
def test_cli_render_one_scene(tmp_path: Path, renderer: str) -> None:
    from cpu_renderer.io import load_image

    out = tmp_path / f"{renderer}.png"
    assert main(["render", str(LAB_LINE), "-o", str(out), "--renderer", renderer, "--platform", PLATFORM]) == 0
    pixels = load_image(out)
    assert pixels.shape == (50, 50, 3)
    assert int((pixels == 255).all(axis=2).sum()) == (36 if renderer == "cpu" else 35)


def test_cli_scenes_lists_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes", "--stage", "lines"]) == 0
    assert "lab_fig3_constant" in capsys.readouterr().out


@pytest.mark.gl
@pytest.mark.parametrize("renderer", ["cpu", "moderngl"])
def test_cli_render_mesh_off_as_the_labs_main(tmp_path: Path, renderer: str) -> None:
    from cpu_renderer.io import load_image

    off = tmp_path / "tetra.off"
    off.write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    out = tmp_path / "my_pic.ppm"
    assert main(["render", str(off), "-o", str(out), "--renderer", renderer, "--platform", PLATFORM]) == 0
    pixels = load_image(out)
    assert pixels.shape == (500, 500, 3) and (pixels[0, 0] == 255).all()  # 500 x 500 on white
    drawn = ~(pixels == 255).all(axis=2)
    assert 2_000 < drawn.sum() < 100_000
    red = pixels[drawn]
    assert (red[:, 0] >= red[:, 1]).all() and (red[:, 1] == red[:, 2]).all()  # red lit by a white light


def test_cli_render_missing_mesh_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", str(tmp_path / "none.off"), "-o", str(tmp_path / "x.png")]) == 2
    assert "no such mesh file" in capsys.readouterr().err


@pytest.mark.gl
def test_cli_run_gl_exact_mode_records_knobs_and_has_no_coverage_difference(tmp_path: Path) -> None:
    out = tmp_path / "report"
    code = main(["run", "--stage", "triangles", "--mode", "gl-exact", "--platform", PLATFORM, "--jobs", "1",
                 "--out", str(out), "--reference", "moderngl"])  # fmt: skip
    assert code == 0
    results = json.loads((out / "results.json").read_text())
    assert results["knobs"] == {
        "raster": "halfspace", "subpixel_bits": 8, "interpolation": None, "depth": "view_z", "depth_format": "float",
        "scalar": "double", "shading": "vertex",
    }  # fmt: skip
    assert results["mode"] == "gl-exact"
    for scene in results["scenes"]:
        outcome = scene["references"]["moderngl"]
        assert scene["knobs"]["raster"] == "halfspace" and outcome["tolerance"]["model"] == "coverage"
        assert outcome["differing_pixels"] == 0  # flat triangles: llvmpipe's coverage and colours exactly
    assert "gl-exact" in (out / "index.html").read_text()


def test_cli_bad_knob_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["run", "--subpixel-bits", "5"])
    assert exit_info.value.code == 2
    assert "invalid choice: 5" in capsys.readouterr().err


def test_cli_threads_give_the_same_picture_and_bad_counts_are_refused(tmp_path: Path) -> None:
    scene = Path(__file__).resolve().parents[1] / "scenes" / "mesh" / "procedural_torus_cube.toml"
    outputs = []
    for threads in ("1", "2", "0"):
        output = tmp_path / f"t{threads}.png"
        render = ["render", str(scene), "-o", str(output), "--platform", PLATFORM, "--mode", "gl-exact"]
        assert main([*render, "--threads", threads]) == 0
        outputs.append(output.read_bytes())
    assert outputs[0] == outputs[1] == outputs[2]
    # The platform given as every test of this module does: the CLI sets PYOPENGL_PLATFORM for this process.
    assert main(["render", str(scene), "-o", str(tmp_path / "x.png"), "--platform", PLATFORM, "--threads", "-1"]) == 2
    assert main(["run", "--scene", str(scene), "--out", str(tmp_path / "r"), "--platform", PLATFORM,
                 "--threads", "-2"]) == 2  # fmt: skip


def test_cli_threads_default_to_the_cores_shared_among_the_jobs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("os.cpu_count", lambda: 8)
    assert [_checked_threads(None, jobs) for jobs in (1, 2, 3, 8, 16)] == [8, 4, 2, 1, 1]
    assert _checked_threads(3, 4) == 3 and _checked_threads(0) == 0  # as given: 0 is every core
    monkeypatch.setattr("os.cpu_count", lambda: None)
    assert _checked_threads(None) == 1
