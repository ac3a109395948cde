"""crosscheck diff OLD NEW: verdicts flipped, pixels and max error per reference and class, the candidate's image
against itself, timings; the page shows both runs' images; exit 1 only when a verdict regressed, 2 on bad input."""

from __future__ import annotations

import copy
import io
import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image
from rich.console import Console

from crosscheck.cli import main
from crosscheck.diff import compare_runs, print_diff, read_run

SIZE = (8, 6)  # width, height


def _image(folder: Path, relative: str, changed: int = 0, by: int = 0) -> str:
    pixels = np.full((SIZE[1], SIZE[0], 3), 200, np.uint8)
    pixels.reshape(-1, 3)[:changed] -= by  # the first `changed` pixels (row-major) darker by `by`
    (folder / relative).parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(pixels).save(folder / relative)
    return relative


def _scene(folder: Path, scene_id: str, passed: bool, pixels: int, max_error: int, seconds: float,
           changed: int = 0, by: int = 0) -> dict[str, Any]:  # fmt: skip
    stem = scene_id.replace("/", "-")
    outcome = {
        "passed": passed, "verdict": "edge: within" if passed else "edge: beyond", "differing_pixels": pixels,
        "max_error": max_error, "classes": {"coverage": 0, "edge": pixels}, "timings": {"render": seconds / 10},
        "images": {"reference": _image(folder, f"img/{stem}-moderngl.png"),
                   "diff": _image(folder, f"img/{stem}-moderngl-diff.png", pixels, 50)},
    }  # fmt: skip
    return {
        "id": scene_id, "name": scene_id, "stage": scene_id.split("/")[0], "size": list(SIZE),
        "candidate": {"name": "cpu_renderer", "timings": {"render": seconds}},
        "references": {"moderngl": outcome},
        "images": {"candidate": _image(folder, f"img/{stem}-cpu_renderer.png", changed, by)},
        "passed": passed, "status": "passed" if passed else "failed",
    }  # fmt: skip


def _report(folder: Path, scenes: list[dict[str, Any]], **meta: Any) -> Path:
    document = {"generated": "now", "mode": "lab", "knobs": {"raster": "lab"}, "run_seconds": 1.0, **meta,
                "scenes": scenes}  # fmt: skip
    (folder / "results.json").write_text(json.dumps(document))
    return folder


@pytest.fixture
def reports(tmp_path: Path) -> tuple[Path, Path]:
    old, new = tmp_path / "old", tmp_path / "new"
    old.mkdir()
    new.mkdir()
    _report(old, [
        _scene(old, "triangles/same", True, 3, 40, 0.010),
        _scene(old, "triangles/worse", True, 0, 0, 0.010),
        _scene(old, "triangles/better", False, 9, 255, 0.010),
        _scene(old, "lines/gone", True, 0, 0, 0.010),
    ], provenance={"commit": "a" * 40, "packages": {"numpy": "1.0"}})  # fmt: skip
    _report(
        new,
        [
            _scene(new, "triangles/same", True, 3, 40, 0.020),
            _scene(new, "triangles/worse", False, 12, 255, 0.010, changed=12, by=30),
            _scene(new, "triangles/better", True, 2, 1, 0.010, changed=7, by=200),
            _scene(new, "lines/new", True, 0, 0, 0.010),
        ],
        mode="gl-exact",
        knobs={"raster": "halfspace"},
        provenance={"commit": "b" * 40, "packages": {"numpy": "2.0"}},
    )
    return old, new  # fmt: skip


def test_diff_finds_what_changed(reports: tuple[Path, Path]) -> None:
    diff = compare_runs(read_run(reports[0], "OLD"), read_run(reports[1], "NEW"))
    kinds = {s.id: s.kind for s in diff.scenes}
    assert kinds == {"triangles/same": "same", "triangles/worse": "regressed", "triangles/better": "fixed",
                     "lines/gone": "removed", "lines/new": "added"}  # fmt: skip
    worse = next(s for s in diff.scenes if s.id == "triangles/worse")
    (ref,) = worse.references
    assert (ref.old_pixels, ref.new_pixels, ref.old_max_error, ref.new_max_error) == (0, 12, 0, 255)
    assert ref.classes == {"edge": (0, 12)}
    assert (worse.image.pixels, worse.image.max_error) == (12, 30)
    better = next(s for s in diff.scenes if s.id == "triangles/better")
    assert (better.image.pixels, better.image.max_error) == (7, 200)
    same = next(s for s in diff.scenes if s.id == "triangles/same")
    assert (same.image.pixels, same.old_seconds, same.new_seconds) == (0, 0.010, 0.020)
    assert ("commit", "a" * 40, "b" * 40) in diff.provenance
    assert ("mode", "lab", "gl-exact") in diff.provenance and ("knob raster", "lab", "halfspace") in diff.provenance
    assert ("package numpy", "1.0", "2.0") in diff.provenance


def test_diff_command_exit_1_on_a_regression_and_its_page(
    reports: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old, new = reports
    out = tmp_path / "page"
    assert main(["diff", str(old), str(new), "--out", str(out)]) == 1
    assert "triangles/worse" in capsys.readouterr().out
    printed = io.StringIO()
    print_diff(compare_runs(read_run(old, "OLD"), read_run(new, "NEW")), Console(file=printed, width=300))
    table = " ".join(printed.getvalue().split())
    assert "REGRESSED: passed → failed" in table and "FIXED: failed → passed" in table
    assert "0 → 12 px, max 0 → 255 (edge 0→12)" in table and "12 px (max 30)" in table
    assert "1 regressed, 1 fixed, 1 added, 1 removed" in table
    page = (out / "diff.html").read_text()
    for side in ("old", "new"):  # both runs' images of a changed scene, copied beside the page
        assert f'src="{side}/img/triangles-worse-cpu_renderer.png"' in page
        assert (out / side / "img/triangles-worse-moderngl-diff.png").is_file()
    change = np.asarray(Image.open(out / "changes/triangles/worse-cpu_renderer.png").convert("RGB"))
    assert np.count_nonzero(np.all(change == (255, 0, 255), axis=2)) == 12
    assert "triangles/same" not in page  # unchanged scenes are counted, not shown
    document = json.loads((out / "diff.json").read_text())
    assert document["counts"]["regressed"] == 1 and {s["id"] for s in document["scenes"]} == {
        "triangles/worse", "triangles/better", "lines/gone", "lines/new",
    }  # fmt: skip


def test_diff_without_regression_exits_0(reports: tuple[Path, Path], tmp_path: Path) -> None:
    old, new = reports
    document = json.loads((new / "results.json").read_text())
    worse = next(s for s in document["scenes"] if s["id"] == "triangles/worse")
    worse.update(passed=True, status="passed")  # now only better, same, added and removed
    fixed = tmp_path / "fixed"
    fixed.mkdir()
    (fixed / "results.json").write_text(json.dumps(document))
    assert main(["diff", str(old), str(fixed)]) == 0
    # A run against itself: nothing changed.
    assert main(["diff", str(old), str(old)]) == 0
    diff = compare_runs(read_run(old, "OLD"), read_run(copy.deepcopy(old), "NEW"))
    assert diff.changed == [] and diff.provenance == []


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "no such file"), ("{oops", "cannot read it"), ('{"scenes": [{"no": "id"}]}', "scenes\\[0\\]")],
)
def test_diff_bad_input_exit_2(
    reports: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str | None, message: str
) -> None:
    bad = tmp_path / "bad"
    bad.mkdir()
    if content is not None:
        (bad / "results.json").write_text(content)
    assert main(["diff", str(reports[0]), str(bad)]) == 2
    err = "".join(capsys.readouterr().err.split())  # the console folds long paths anywhere
    assert "NEW" in err and f"{bad}/results.json" in err
    assert re.search(message.replace(" ", ""), err)
