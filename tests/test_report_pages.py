"""The report's pages from synthetic results (no GL): encoded paths, unique anchors, the pixel sidecar, folded
scenes, failures first with diagnoses, and the class overview. tests/test_report_browser.py opens the same pages
in Chromium."""

from __future__ import annotations

import base64
import json
import re
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from reports.compare import CLASSES
from reports.html import IDS_SUFFIX, display_size, safe_id, url, write_report
from reports.images import class_mask, heat_map, ssim_image

SIZE = (12, 10)  # width, height: small enough to check pixel by pixel, shown enlarged
ODD = "odd #1?%25 name"  # a stem with every character a URL would misread


def _save(out: Path, relative: str, pixels: np.ndarray) -> str:
    path = out / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(pixels).save(path)
    return relative


def _images(width: int, height: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A candidate, a reference that differs in a known pixel block, and the class map of that block."""
    y, x = np.mgrid[0:height, 0:width]
    candidate = np.zeros((height, width, 3), np.uint8)
    candidate[..., 0] = (x * 20 + seed) % 256
    candidate[..., 1] = y * 25
    candidate[..., 2] = 128
    reference = candidate.copy()
    reference[2:4, 3:5] = (250, 10, 20)  # the differing pixels: (3..4, 2..3)
    classes = np.full((height, width), -1, np.int8)
    classes[2:4, 3:5] = CLASSES.index("shading")
    return candidate, reference, classes


def _compared(out: Path, stem: str, stage: str, name: str, passed: bool, ref_passed: bool) -> dict[str, Any]:
    """One reference's outcome, with its images written, as results.json holds it."""
    width, height = SIZE
    candidate, reference, classes = _images(width, height, 7)
    base = f"img/{stage}/{stem}-{name}"
    diff = np.abs(candidate.astype(int) - reference.astype(int)).astype(np.uint8)
    return {
        "reference": name,
        "differing_pixels": 4,
        "differing_share": 4 / (width * height),
        "max_error": int(diff.max()),
        "mean_error": float(diff.mean()),
        "psnr_db": 30.0,
        "ssim": 0.95,
        "classes": {c: (4 if c == "shading" else 0) for c in CLASSES},
        "passed": ref_passed,
        "verdict": "exact: 4 pixels differ" if not ref_passed else "exact: within",
        "timings": {"render": 0.001},
        "geometry_only": False,
        "gl": {},
        "images": {
            "reference": _save(out, f"{base}.png", reference),
            "diff": _save(out, f"{base}-diff.png", heat_map(diff)),
            "ssim": _save(out, f"{base}-ssim.png", ssim_image(None, (height, width))),
            "classes": _save(out, f"{base}-classes.png", class_mask(classes, candidate)),
        },
        "geometry": {"passed": True, "summary": "geometry: fine"},
    }


def scene_result(
    out: Path,
    stem: str,
    *,
    stage: str = "triangles",
    passed: bool = True,
    candidate_name: str = "candidate",
    diagnoses: list[dict[str, Any]] | None = None,
    ids: bool = False,
) -> dict[str, Any]:
    """A results.json-like scene with its images written under out (candidate folder per name on a class run)."""
    width, height = SIZE
    folder = stem if candidate_name == "candidate" else f"{candidate_name}-{stem}"
    candidate, _, _ = _images(width, height, 7)
    candidate_image = _save(out, f"img/{stage}/{folder}-candidate.png", candidate)
    if ids:
        primitive = np.full((height, width), -1, np.int32)
        primitive[:, : width // 2] = 3
        depth = np.full((height, width), np.inf, np.float32)
        depth[:, : width // 2] = 0.25
        weights = np.zeros((height, width, 3), np.float32)
        weights[...] = (0.5, 0.25, 0.25)
        np.savez(out / (candidate_image + IDS_SUFFIX), primitive_id=primitive, depth=depth, weights=weights)
    result = {
        "id": f"{stage}/{stem}",
        "name": f"scene {stem}",
        "stage": stage,
        "description": "a synthetic scene",
        "path": f"/nowhere/{stem}.toml",
        "size": [width, height],
        "primitives": 2,
        "tolerance": {"model": "exact", "lsb": 0, "reason": "flat colours", "depth": None},
        "interpolator": "linear",
        "texture": None,
        "candidate": {"name": candidate_name, "timings": {"render": 0.002}},
        "knobs": {},
        "geometry": {"passed": True, "summary": "geometry: every centre inside drawn"},
        "references": {
            "lab": _compared(out, folder, stage, "lab", passed, passed),
            "moderngl": _compared(out, folder, stage, "moderngl", passed, True),
        },
        "images": {"candidate": candidate_image},
        "stem": stem,
        "passed": passed,
        "status": "passed" if passed else "failed",
    }
    if diagnoses is not None:
        result["diagnoses"] = diagnoses
    return result


def failed_candidate(out: Path, stem: str) -> dict[str, Any]:
    """A candidate that wrote an image of the wrong size: the expected images and what it wrote."""
    result = scene_result(out, stem, passed=False)
    written = np.full((5, 6, 3), 200, np.uint8)
    result["images"] = {"candidate_written": _save(out, f"img/triangles/{stem}-candidate-written.png", written)}
    result["candidate"].update(error="wrote 6×5, expected 12×10", kind="size", written="6×5 PNG", written_size=[6, 5])
    for outcome in result["references"].values():
        images = outcome["images"]
        outcome.clear()
        outcome.update(
            passed=False, verdict="candidate failed", error="size", images={"reference": images["reference"]}
        )
    return result


DIAGNOSES = [
    {"bug": "flip", "sentence": "the image is flipped: read rows bottom-up", "confidence": "medium"},
    {"bug": "crack", "sentence": "pixels along shared edges are left out: use the top-left rule", "confidence": "high"},
]


def single_report(out: Path) -> Path:
    results = [
        scene_result(out, "fine"),
        scene_result(out, ODD, passed=False, diagnoses=DIAGNOSES, ids=True),
        scene_result(out, "plain_fail", passed=False),
        failed_candidate(out, "wrong_size"),
        scene_result(out, "segment", stage="lines"),
    ]
    return write_report(results, out, {"references": ["lab", "moderngl"], "candidate": "python student.py"})


def class_report(out: Path) -> Path:
    results = []
    for name, failing in (("alice", ()), ("bob", ("fan",)), ("carol #2", ("fan", "strip"))):
        for stem in ("fan", "strip"):
            diagnoses = [DIAGNOSES[1]] if stem in failing else None
            results.append(
                scene_result(out, stem, passed=stem not in failing, candidate_name=name, diagnoses=diagnoses)
            )
        results.append(scene_result(out, "segment", stage="lines", candidate_name=name))
    return write_report(results, out, {"references": ["lab", "moderngl"], "candidate": "class.txt"})


def _unpack(packed: dict[str, Any]) -> np.ndarray:
    raw = zlib.decompress(base64.b64decode(packed["data"]))
    return np.frombuffer(raw, dtype="<" + packed["dtype"]).reshape(packed["shape"])


def _sidecar(out: Path, relative: str) -> dict[str, Any]:
    text = (out / relative).read_text()
    match = re.fullmatch(r"crosscheckPixels\((\".*?\"),(.*)\);\n", text, re.DOTALL)
    assert match is not None
    assert json.loads(match.group(1)) == relative
    document: dict[str, Any] = json.loads(match.group(2))
    return document


def test_report_paths_are_percent_encoded_per_segment_triangles() -> None:
    assert url("img/triangles/a #1?%25.png") == "img/triangles/a%20%231%3F%2525.png"
    assert url("img/x.png", "../../") == "../../img/x.png"


def test_report_anchor_ids_are_safe_and_unique_triangles() -> None:
    taken: set[str] = set()
    first = safe_id("triangles/a b", taken, prefix="scene-")
    second = safe_id("triangles-a?b", taken, prefix="scene-")
    assert first == "scene-triangles-a-b"
    assert second != first
    assert all(re.fullmatch(r"[A-Za-z0-9_-]+", i) for i in taken)


def test_report_small_scenes_are_enlarged_triangles() -> None:
    assert display_size([120, 120]) == (240, 240)
    assert display_size([64, 32]) == (256, 128)
    assert display_size([500, 500]) == (500, 500)


def test_report_pages_encode_odd_file_names_and_fold_passing_scenes_triangles(tmp_path: Path) -> None:
    single_report(tmp_path)
    page = (tmp_path / "triangles.html").read_text()
    assert 'src="img/triangles/odd%20%231%3F%2525%20name-candidate.png"' in page
    assert "odd #1?%25 name-candidate.png" not in page
    ids = re.findall(r'<details class="scene[^"]*" id="([^"]+)"', page)
    assert len(ids) == len(set(ids)) == 4
    assert all(re.fullmatch(r"[A-Za-z0-9_-]+", i) for i in ids)
    folded = re.findall(r'<details class="scene ([a-z -]+)" id="[^"]+"( open)?>', page)
    assert {(classes.split()[0], bool(is_open)) for classes, is_open in folded} == {("passed", False), ("failed", True)}


def test_report_index_lists_failures_first_with_diagnoses_triangles(tmp_path: Path) -> None:
    single_report(tmp_path)
    index = (tmp_path / "index.html").read_text()
    rows = re.findall(r'<tr class="scene-row (passed|failed)[^"]*" data-scene="([^"]+)"', index)
    verdicts = [v for v, _ in rows]
    assert verdicts == sorted(verdicts, key=lambda v: v == "passed")  # failures first
    assert verdicts.count("failed") == 3
    # The surest diagnosis is the sentence shown; a scene without one shows its failing verdict.
    assert "use the top-left rule" in index
    assert "against lab: exact: 4 pixels differ" in index
    assert 'id="failures-only"' in index
    page = (tmp_path / "triangles.html").read_text()
    scene = page[page.index('id="scene-triangles-odd-1-25-name"') :]
    assert scene.index("use the top-left rule") < scene.index("read rows bottom-up") < scene.index("a synthetic scene")


def test_report_pixel_sidecar_holds_both_sides_and_the_ids_triangles(tmp_path: Path) -> None:
    single_report(tmp_path)
    page = (tmp_path / "triangles.html").read_text()
    key = "img/triangles/" + ODD + "-candidate-pixels.js"
    document = _sidecar(tmp_path, key)
    candidate_png = np.asarray(Image.open(tmp_path / f"img/triangles/{ODD}-candidate.png").convert("RGB"))
    reference_png = np.asarray(Image.open(tmp_path / f"img/triangles/{ODD}-lab.png").convert("RGB"))
    layers = document["layers"]
    assert (document["width"], document["height"]) == SIZE
    candidate = _unpack(layers["candidate"]["rgb"])
    np.testing.assert_array_equal(candidate, candidate_png)
    delta = _unpack(layers["ref:lab"]["rgb"])
    assert layers["ref:lab"]["rgb"]["delta"] == "candidate"
    np.testing.assert_array_equal((candidate.astype(int) + delta) % 256, reference_png)
    classes = _unpack(layers["ref:lab"]["classes"])
    assert classes[2, 3] == CLASSES.index("shading")
    assert classes[0, 0] == 255
    assert _unpack(layers["candidate"]["primitive_id"])[0, 0] == 3
    assert _unpack(layers["candidate"]["primitive_id"])[0, -1] == -1
    assert np.isinf(_unpack(layers["candidate"]["depth"])[0, -1])
    assert _unpack(layers["candidate"]["weights"]).shape == (SIZE[1], SIZE[0], 3)
    assert "primitive_id" not in layers["ref:lab"]  # no archive beside the reference: colours only
    assert 'data-pixels="img/triangles/odd%20%231%3F%2525%20name-candidate-pixels.js"' in page


def test_report_ignores_an_ids_archive_of_another_shape_triangles(tmp_path: Path) -> None:
    result = scene_result(tmp_path, "bad_ids", passed=False)
    np.savez(tmp_path / (result["images"]["candidate"] + IDS_SUFFIX), primitive_id=np.zeros((3, 3), np.int32))
    (tmp_path / (result["references"]["lab"]["images"]["reference"] + IDS_SUFFIX)).write_bytes(b"not a zip")
    write_report([result], tmp_path, {"references": ["lab", "moderngl"]})
    layers = _sidecar(tmp_path, "img/triangles/bad_ids-candidate-pixels.js")["layers"]
    assert set(layers["candidate"]) == {"rgb"}
    assert set(layers["ref:lab"]) == {"rgb", "classes"}


def test_report_without_images_still_writes_pages_triangles(tmp_path: Path) -> None:
    result = scene_result(tmp_path, "gone", passed=False)
    for path in tmp_path.rglob("*.png"):
        path.unlink()
    write_report([result], tmp_path, {"references": ["lab", "moderngl"]})
    assert "data-pixels" not in (tmp_path / "triangles.html").read_text()


@pytest.mark.parametrize("stage", ["triangles", "lines"])
def test_report_class_run_writes_an_overview_and_pages_per_candidate(tmp_path: Path, stage: str) -> None:
    class_report(tmp_path)
    index = (tmp_path / "index.html").read_text()
    assert '<table class="class">' in index
    for name in ("alice", "bob", "carol #2"):
        assert f'data-candidate="{name}"' in index
    assert index.count('class="cell somefail"') == 2  # bob's and carol's triangles
    assert "use the top-left rule" in index
    assert 'href="by-candidate/carol-2/index.html"' in index
    for slug in ("alice", "bob", "carol-2"):
        page = (tmp_path / "by-candidate" / slug / f"{stage}.html").read_text()
        assert 'src="../../img/' in page
        assert (tmp_path / "by-candidate" / slug / "index.html").is_file()
    bob = (tmp_path / "by-candidate/bob/triangles.html").read_text()
    assert "bob-fan-candidate.png" in bob
    assert "alice-fan" not in bob
    results = json.loads((tmp_path / "results.json").read_text())
    assert {s["candidate"]["name"] for s in results["scenes"]} == {"alice", "bob", "carol #2"}


def test_report_an_unloadable_scene_does_not_make_a_class_run_triangles(tmp_path: Path) -> None:
    fine = scene_result(tmp_path, "fine", candidate_name="cpu_renderer")
    broken = scene_result(tmp_path, "broken", passed=False)  # SceneResult.unloadable names its candidate "candidate"
    broken.update(error="scenes/triangles/broken.toml: no such file", status="error")
    write_report([fine, broken], tmp_path, {"references": ["lab", "moderngl"]})
    index = (tmp_path / "index.html").read_text()
    assert '<table class="class">' not in index
    assert "not judged: scenes/triangles/broken.toml: no such file" in index
    assert not (tmp_path / "by-candidate").exists()


def test_report_keeps_the_sidecar_its_worker_wrote_and_writes_a_missing_one_triangles(tmp_path: Path) -> None:
    """A run's workers write each scene's sidecar (results.json names it): the report links that file as it is;
    where the named file is gone (a merged folder, an older results.json) it writes the sidecar itself."""
    result = scene_result(tmp_path, "kept", passed=False)
    kept = "img/triangles/kept-candidate-pixels.js"
    (tmp_path / kept).write_text('crosscheckPixels("img/triangles/kept-candidate-pixels.js",{});\n')
    write_report([{**result, "pixels": kept}], tmp_path, {"references": ["lab", "moderngl"]})
    assert (tmp_path / kept).read_text().endswith(",{});\n")  # the worker's file, not rewritten
    assert 'data-pixels="img/triangles/kept-candidate-pixels.js"' in (tmp_path / "triangles.html").read_text()
    (tmp_path / kept).unlink()
    write_report([{**result, "pixels": kept}], tmp_path, {"references": ["lab", "moderngl"]})
    assert set(_sidecar(tmp_path, kept)["layers"]) == {"candidate", "ref:lab", "ref:moderngl"}


@pytest.mark.gl
def test_a_run_writes_each_scene_sidecar_in_its_worker_triangles(tmp_path: Path) -> None:
    from crosscheck.cli import main
    from tests.conftest import PLATFORM

    out = tmp_path / "out"
    args = ["run", "--platform", PLATFORM, "--scene", "scenes/triangles/fan.toml", "--out", str(out), "--jobs", "1"]
    assert main(args) == 0
    (scene,) = json.loads((out / "results.json").read_text())["scenes"]
    assert scene["pixels"].endswith("-pixels.js")
    assert set(_sidecar(out, scene["pixels"])["layers"]) == {"candidate", "ref:moderngl", "ref:pyrender"}
