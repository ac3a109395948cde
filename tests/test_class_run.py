"""A class in one run: several named candidates (`--candidate NAME=CMD` repeated, `--candidates FILE`), each
judged on every scene against references drawn once, results and pages kept per candidate; the side buffers the
pages' tooltips read."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from crosscheck.cli import main
from crosscheck.frame import Frame
from reports.metrics import silhouettes
from tests.conftest import PLATFORM

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "scenes" / "triangles" / "fan.toml"
CYCLIC = ROOT / "scenes" / "zbuffer" / "cyclic_overlap.toml"


def _zoo(entry: str) -> str:
    return f"{sys.executable} -m crosscheck.zoo {entry} {{scene}} {{out}}"


@pytest.mark.gl
def test_class_run_judges_each_named_candidate_on_every_scene(tmp_path: Path) -> None:
    out = tmp_path / "report"
    code = main(["run", "--platform", PLATFORM, "--jobs", "2", "--mode", "gl-exact", "--out", str(out),
                 "--reference", "moderngl", "--scene", str(FAN), str(CYCLIC),
                 "--candidate", f"alice={_zoo('correct-gl')}", "--candidate", f"bob={_zoo('crack')}"])  # fmt: skip
    assert code == 1  # bob's crack along the fan's shared edges
    document = json.loads((out / "results.json").read_text())
    verdicts = {(s["candidate"]["name"], s["id"]): s["status"] for s in document["scenes"]}
    assert verdicts == {
        ("alice", "triangles/fan"): "passed",
        ("alice", "zbuffer/cyclic_overlap"): "passed",
        ("bob", "triangles/fan"): "failed",
        ("bob", "zbuffer/cyclic_overlap"): "passed",  # no shared edge there: a strict rule is not seen
    }
    assert [c["name"] for c in document["candidates"]] == ["alice", "bob"]
    images = {(s["candidate"]["name"], s["id"]): s["images"]["candidate"] for s in document["scenes"]}
    assert images[("alice", "triangles/fan")] == "img/by-candidate/alice/triangles/fan-alice.png"
    assert images[("bob", "triangles/fan")] == "img/by-candidate/bob/triangles/fan-bob.png"
    index = (out / "index.html").read_text()
    assert "alice" in index and "bob" in index  # the class overview
    for name in ("alice", "bob"):
        assert (out / "by-candidate" / name / "index.html").is_file()
        assert (out / "by-candidate" / name / "triangles.html").is_file()


def test_class_run_candidates_file_errors_name_file_and_line(tmp_path: Path) -> None:
    listed = tmp_path / "class.txt"
    listed.write_text(f"# the class\nalice={_zoo('correct-gl')}\nbob=python3 bob.py {{scnee}} {{out}}\n")
    assert main(["run", "--scene", str(FAN), "--out", str(tmp_path / "r"), "--candidates", str(listed)]) == 2
    assert not (tmp_path / "r").exists()


def test_class_run_two_unnamed_candidates_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["run", "--scene", str(FAN), "--out", str(tmp_path / "r"),
                 "--candidate", _zoo("correct-gl"), "--candidate", _zoo("crack")])  # fmt: skip
    assert code == 2
    assert "name each one" in capsys.readouterr().err.replace("\n", " ")


def test_class_run_a_candidate_file_that_does_not_exist_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "--scene", str(FAN), "--candidates", str(tmp_path / "none.txt")]) == 2
    assert "none.txt: cannot read" in capsys.readouterr().err  # one line, never folded inside a path


@pytest.mark.gl
def test_class_run_lab_does_not_judge_3d_scenes_in_another_mode(tmp_path: Path) -> None:
    # The lab's 3D pipeline (screen-space interpolation, its depth) is another model than gl-exact: a renderer
    # correct for gl-exact would fail it; GL judges those scenes.
    out = tmp_path / "report"
    code = main(["run", "--platform", PLATFORM, "--jobs", "1", "--mode", "gl-exact", "--out", str(out),
                 "--scene", str(CYCLIC), "--candidate", f"alice={_zoo('correct-gl')}"])  # fmt: skip
    assert code == 0
    (scene,) = json.loads((out / "results.json").read_text())["scenes"]
    assert "not the mode judged" in scene["references"]["lab"]["skipped"]
    assert scene["references"]["moderngl"]["passed"] and scene["references"]["pyrender"]["passed"]


def test_class_run_silhouette_of_an_image_alone_is_where_it_is_not_the_background() -> None:
    color = np.full((4, 5, 3), 255, np.uint8)
    color[1:3, 1:4] = (10, 20, 30)
    candidate = Frame(color)  # an external program's image: no ids, no depth
    depth = np.full((4, 5), np.inf, np.float32)
    depth[1:3, 1:3] = 0.5
    reference = Frame(color.copy(), depth=depth)
    shapes = silhouettes(candidate, reference, (255, 255, 255))
    assert int((shapes[0].color[..., 0] == 255).sum()) == 6  # its 6 coloured pixels (covering the reference's 4)
    assert int((shapes[1].color[..., 0] == 255).sum()) == 4
    blank = Frame(np.full((4, 5, 3), 255, np.uint8))  # all background: it may have drawn white where GL drew
    assert np.array_equal(silhouettes(blank, reference, (255, 255, 255))[0].color, shapes[1].color)
    assert int((silhouettes(candidate, reference)[0].color[..., 0] == 255).sum()) == 20  # no background known


@pytest.mark.gl
def test_class_run_writes_ids_and_depth_beside_images_for_the_tooltips(tmp_path: Path) -> None:
    out = tmp_path / "report"
    assert main(["run", "--platform", PLATFORM, "--jobs", "1", "--out", str(out), "--scene", str(CYCLIC)]) == 0
    (scene,) = json.loads((out / "results.json").read_text())["scenes"]
    with np.load(out / (scene["images"]["candidate"] + ".ids.npz")) as archive:
        ids, depth = archive["primitive_id"], archive["depth"]
    width, height = scene["size"]
    assert ids.shape == depth.shape == (height, width)
    assert set(np.unique(ids)) == {-1, 0, 1, 2}  # the three triangles and the background
    assert np.isinf(depth[ids == -1]).all() and np.isfinite(depth[ids >= 0]).all()
    with np.load(out / (scene["references"]["moderngl"]["images"]["reference"] + ".ids.npz")) as archive:
        assert archive["primitive_id"].shape == (height, width)
    pixels = next((out / "img" / "zbuffer").glob("*-pixels.js")).read_text()
    assert '"primitive_id"' in pixels and '"depth"' in pixels


@pytest.mark.gl
@pytest.mark.parametrize(
    ("entry", "scenes"),
    [
        # A clipped trapezoid's horizontal edges through pixel centres: D3D's rule takes the top row, GL's the
        # bottom; the oracle does not judge a triangle behind the eye, so the outlines place those rows on edges.
        ("correct-d3d", ["extremes/near_plane_limits"]),
        # Nearest texels on a boundary, from the geometry's (u, v): the candidate reports no coordinates.
        ("correct-gl", ["texture/floor_perspective", "texture/elephant_planar"]),
    ],
)
def test_a_correct_candidate_passes_where_ties_lie_beyond_what_it_reports(
    tmp_path: Path, entry: str, scenes: list[str]
) -> None:
    code = main(["run", "--platform", PLATFORM, "--jobs", "2", "--mode", "gl-exact", "--out", str(tmp_path / "r"),
                 "--reference", "moderngl", "--scene", *(str(ROOT / "scenes" / f"{s}.toml") for s in scenes),
                 "--candidate", _zoo(entry)])  # fmt: skip
    document = json.loads((tmp_path / "r" / "results.json").read_text())
    assert code == 0, [s["references"]["moderngl"].get("verdict") for s in document["scenes"]]
