"""Fuzz the CLI's whole scene -> report path without GL: a fuzzed TOML scene through parse_scene_text and, when it
loads, cross-checked as `crosscheck run --reference lab` does (the CPU renderer judged against the scene's
geometry and against the lab), at most 32 x 32 pixels, then written as a report (pages, results.json, JUnit).
Loading gives a scene or a SceneError naming the source; the run gives a verdict (passed, failed or error with a
message), never an exception; the report holds the scene with every image it names, and the JUnit parses."""

from __future__ import annotations

import dataclasses
import json
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import atheris
from instrument import instrument_modules
from scene_input import fuzzed_scene

import crosscheck.run as run_module
from crosscheck.run import RunOptions, _init_worker
from reports.html import write_report
from reports.junit import write_junit
from scenes.loader import _procedural_triangles

MAX_SIDE = 32
MAX_TRIANGLES = 5000  # procedural triangles per input; more only slows the fuzzer
WORK = Path(tempfile.mkdtemp(prefix="fuzz-report-"))


def test_one_input(data: bytes) -> None:
    scene = fuzzed_scene(data)
    if scene is None:
        return
    if any(m.path is not None for m in scene.meshes) or scene.texture is not None:  # other fuzzers' files
        return
    if sum(_procedural_triangles(m) for m in scene.meshes) > MAX_TRIANGLES:
        return
    scene = dataclasses.replace(scene, size=(min(scene.width, MAX_SIDE), min(scene.height, MAX_SIDE)))
    result = run_module._process_scene(WORK / "fuzz.toml", scene).to_json()
    assert result["status"] in ("passed", "failed", "error"), result["status"]
    if result["status"] == "error":
        assert result.get("error") or any(o.get("status") == "error" for o in result["references"].values())
    out = WORK / "report"
    write_report([result], out, {"references": ["lab"], "candidate": "cpu_renderer", "knobs": {}, "mode": "lab"})
    document = json.loads((out / "results.json").read_text(encoding="utf-8"))
    assert [s["id"] for s in document["scenes"]] == [result["id"]]
    images = [*result["images"].values()]
    images += [i for o in result["references"].values() for i in (o.get("images") or {}).values()]
    for image in images:
        assert (out / image).is_file(), image
    assert (out / f"{scene.stage}.html").is_file()
    write_junit([result], WORK / "junit.xml")
    ET.parse(WORK / "junit.xml")


if __name__ == "__main__":
    _init_worker(RunOptions(scene_paths=(), out_dir=WORK / "report", references=("lab",)))
    instrument_modules(
        __name__, "scenes.loader", "crosscheck.run", "reports.compare", "reports.geometry_judge", "reports.html"
    )
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
