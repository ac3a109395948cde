"""crosscheck run --shard K/N, then merge: one report identical in scenes and verdicts to the unsharded run; shards
that disagree (commit, knobs, mode, candidate, drivers) refused unless --force, missing or repeated ones always."""

from __future__ import annotations

import json
import os
import shutil
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from crosscheck.cli import main

PLATFORM = os.environ.get("CROSSCHECK_PLATFORM", "egl")
STAGES = ("--stage", "lines", "--stage", "triangles")
SHARDS = 3
pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The two stages unsharded, as three shards, and the shards merged."""
    root = tmp_path_factory.mktemp("merge")
    common = ["run", "--platform", PLATFORM, "--jobs", "1", *STAGES]
    folders = {"whole": root / "whole", "merged": root / "merged"}
    assert main([*common, "--out", str(folders["whole"])]) == 0
    for k in range(1, SHARDS + 1):
        folders[f"shard{k}"] = root / f"shard-{k}"
        assert main([*common, "--shard", f"{k}/{SHARDS}", "--out", str(folders[f"shard{k}"])]) == 0
    shards = [str(folders[f"shard{k}"]) for k in range(1, SHARDS + 1)]
    assert main(["merge", *shards, "--out", str(folders["merged"]), "--junit", str(root / "junit.xml")]) == 0
    return folders


def _results(folder: Path) -> dict[str, Any]:
    document = json.loads((folder / "results.json").read_text())
    assert isinstance(document, dict)
    return document


def _without_times(value: Any) -> Any:
    """`value` without what differs between two runs of the same scenes: timings and the run's own times."""
    if isinstance(value, dict):
        return {
            k: _without_times(v)
            for k, v in value.items()
            if k not in ("timings", "run_seconds", "seconds", "generated")
        }
    if isinstance(value, list):
        return [_without_times(v) for v in value]
    return value


def test_merge_equals_the_unsharded_run_scene_by_scene(runs: dict[str, Path]) -> None:
    whole, merged = _results(runs["whole"]), _results(runs["merged"])
    assert [s["id"] for s in merged["scenes"]] == [s["id"] for s in whole["scenes"]]
    assert len(whole["scenes"]) == 15
    for before, after in zip(whole["scenes"], merged["scenes"], strict=True):
        assert _without_times(after) == _without_times(before), before["id"]
    assert _without_times(merged["summary"]) == _without_times(whole["summary"])
    assert merged["gl"] == whole["gl"] and merged["knobs"] == whole["knobs"]
    assert "shard" not in merged
    assert [m["shard"] for m in merged["merged_from"]] == ["1/3", "2/3", "3/3"]
    assert merged["provenance"]["scenes"] == whole["provenance"]["scenes"]
    assert merged["provenance"]["inputs_sha256"] == whole["provenance"]["inputs_sha256"]


def test_each_shard_is_a_complete_report_of_its_own_scenes(runs: dict[str, Path]) -> None:
    seen: list[str] = []
    for k in range(1, SHARDS + 1):
        document = _results(runs[f"shard{k}"])
        ids = [s["id"] for s in document["scenes"]]
        assert ids and document["shard"]["scenes"] == ids and (document["shard"]["index"], document["shard"]["count"])
        assert (runs[f"shard{k}"] / "index.html").is_file()
        seen += ids
    assert sorted(seen) == sorted(s["id"] for s in _results(runs["whole"])["scenes"])


def test_merged_pages_images_sidecars_and_junit(runs: dict[str, Path]) -> None:
    merged = runs["merged"]
    for name in ("index.html", "lines.html", "triangles.html"):
        assert (merged / name).is_file()
    for scene in _results(merged)["scenes"]:
        images = [scene["images"]["candidate"]] + [
            path for o in scene["references"].values() for path in (o.get("images") or {}).values()
        ]
        for image in images:
            assert (merged / image).is_file(), image
        assert (merged / (scene["images"]["candidate"][: -len(".png")] + "-pixels.js")).is_file()
    index = (merged / "index.html").read_text()
    assert 'data-scene="triangles/fan"' in index and 'data-scene="lines/octants"' in index
    suites = ET.parse(merged.parent / "junit.xml").getroot()
    assert suites.get("tests") == str(15 * 2) and suites.get("failures") == "0"


def _copy_shards(runs: dict[str, Path], target: Path) -> list[Path]:
    copies = []
    for k in range(1, SHARDS + 1):
        copy = target / f"s{k}"
        shutil.copytree(runs[f"shard{k}"], copy)
        copies.append(copy)
    return copies


def _edit(folder: Path, change: Any) -> None:
    document = _results(folder)
    change(document)
    (folder / "results.json").write_text(json.dumps(document))


def _merge(shards: list[Path], out: Path, *extra: str) -> int:
    return main(["merge", *map(str, shards), "--out", str(out), *extra])


@pytest.mark.parametrize(
    ("what", "change", "message"),
    [
        ("commit", lambda d: d["provenance"].update(commit="0" * 40), "commit differ"),
        ("knobs", lambda d: d["knobs"].update(raster="halfspace"), "knobs differ"),
        ("mode", lambda d: d.update(mode="gl-exact"), "mode differ"),
        ("candidate", lambda d: d.update(candidate="student"), "candidate differ"),
        (
            "driver",
            lambda d: d["provenance"]["drivers"]["moderngl"].update(renderer="softpipe"),
            "GL drivers differ (moderngl)",
        ),
    ],
)
def test_merge_refuses_shards_run_differently_unless_forced(
    runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], what: str, change: Any, message: str
) -> None:
    shards = _copy_shards(runs, tmp_path)
    _edit(shards[1], change)
    assert _merge(shards, tmp_path / "out") == 2
    error = " ".join(capsys.readouterr().err.split())
    assert message in error and "--force" in error
    assert not (tmp_path / "out").exists()
    assert _merge(shards, tmp_path / "out", "--force") == 0
    assert any(message in line for line in _results(tmp_path / "out")["provenance"]["forced_despite"])


@pytest.mark.parametrize(
    ("pick", "message"),
    [
        (lambda s: s[:2], "missing shard(s) 3/3"),
        (lambda s: [s[0], s[1], s[1]], "shard 2/3 given twice"),
        (lambda s: [s[0]], "missing shard(s) 2/3, 3/3"),
    ],
)
def test_merge_refuses_missing_or_repeated_shards(
    runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str], pick: Any, message: str
) -> None:
    shards = [runs[f"shard{k}"] for k in range(1, SHARDS + 1)]
    assert _merge(pick(shards), tmp_path / "out", "--force") == 2
    assert message in " ".join(capsys.readouterr().err.split())


def test_merge_takes_a_reference_only_one_shard_met(runs: dict[str, Path], tmp_path: Path) -> None:
    """The numpy oracle draws only the lab's step variants: a shard without them has no oracle driver."""
    shards = _copy_shards(runs, tmp_path)
    oracle = {"vendor": "numpy", "renderer": "numpy oracle", "version": "-", "platform": "numpy"}
    _edit(shards[0], lambda d: d["provenance"]["drivers"].update(oracle=oracle))
    assert _merge(shards, tmp_path / "out") == 0
    _edit(shards[1], lambda d: d["provenance"]["drivers"].update(oracle={**oracle, "renderer": "another"}))
    assert _merge(shards, tmp_path / "out2") == 2


def test_merge_refuses_overlapping_and_foreign_shards(
    runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shards = _copy_shards(runs, tmp_path)
    first = _results(shards[0])["scenes"][0]

    def steal(document: dict[str, Any]) -> None:  # shard 2 also claims shard 1's first scene
        document["scenes"].append(first)
        document["shard"]["scenes"].append(first["id"])

    _edit(shards[1], steal)
    assert _merge(shards, tmp_path / "out", "--force") == 2
    assert f"scene {first['id']} is in two shards" in " ".join(capsys.readouterr().err.split())
    _edit(shards[1], lambda d: d["shard"].update(count=4))
    assert _merge(shards, tmp_path / "out") == 2
    assert "shards of different splits (N = 3, 4)" in " ".join(capsys.readouterr().err.split())
    assert _merge([runs["whole"], *shards[1:]], tmp_path / "out") == 2
    assert "not a shard's report" in " ".join(capsys.readouterr().err.split())
    assert _merge([tmp_path / "nowhere"], tmp_path / "out") == 2
    assert "not a folder" in " ".join(capsys.readouterr().err.split())


def test_shard_with_no_scene_writes_an_empty_report_that_merges(tmp_path: Path) -> None:
    scene = Path("scenes/lines/axis_and_diagonal.toml")
    common = ["run", "--platform", PLATFORM, "--jobs", "1", "--scene", str(scene)]
    shards = [tmp_path / "a", tmp_path / "b"]
    assert [main([*common, "--shard", f"{k}/2", "--out", str(out)]) for k, out in enumerate(shards, 1)] == [0, 0]
    assert sorted(len(_results(s)["scenes"]) for s in shards) == [0, 1]
    assert _merge(shards, tmp_path / "out") == 0
    assert [s["id"] for s in _results(tmp_path / "out")["scenes"]] == ["lines/axis_and_diagonal"]
