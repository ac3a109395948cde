"""The example CI configurations (GitHub Actions and GitLab) run locally: their shard and merge scripts, read from the
YAML, executed with N = 2 on one small stage, give one merged report of every scene of it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from scenes.loader import library_paths

ROOT = Path(__file__).resolve().parent.parent
GITHUB = ROOT / ".github" / "workflows" / "crosscheck.yml"
GITLAB = ROOT / "ci" / "gitlab-ci.example.yml"
PLATFORM = os.environ.get("CROSSCHECK_PLATFORM", "egl")
SHARDS = 2
STAGE = "lines"


def _load(path: Path) -> dict[str, Any]:
    document = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert isinstance(document, dict), path
    return document


def _github_scripts() -> tuple[list[str], list[str], dict[str, str]]:
    workflow = _load(GITHUB)
    jobs = workflow["jobs"]
    assert jobs["shard"]["strategy"]["matrix"]["shard"] == [1, 2, 3]
    assert jobs["shard"]["env"] == {
        "CI_NODE_INDEX": "${{ matrix.shard }}",
        "CI_NODE_TOTAL": "${{ strategy.job-total }}",
    }
    assert jobs["merge"]["needs"] == "shard"
    shard = [s["run"] for s in jobs["shard"]["steps"] if "crosscheck run" in s.get("run", "")]
    merge = [s["run"] for s in jobs["merge"]["steps"] if "crosscheck merge" in s.get("run", "")]
    return shard, merge, dict(workflow["env"])


def _gitlab_scripts() -> tuple[list[str], list[str], dict[str, str]]:
    pipeline = _load(GITLAB)
    assert pipeline["crosscheck-shard"]["parallel"] == 3
    assert pipeline["crosscheck-merge"]["needs"] == ["crosscheck-shard"]
    assert pipeline["crosscheck-merge"]["artifacts"]["reports"]["junit"] == "reports/out/junit.xml"
    shard = [line for line in pipeline["crosscheck-shard"]["script"] if "crosscheck run" in line]
    merge = [line for line in pipeline["crosscheck-merge"]["script"] if "crosscheck merge" in line]
    return shard, merge, dict(pipeline["variables"])


def _bash(script: str, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["bash", "-e", "-c", script], cwd=cwd, env={**os.environ, **env}, capture_output=True, text=True,
        timeout=600, check=False,
    )  # fmt: skip


@pytest.mark.gl
@pytest.mark.parametrize("read", [_github_scripts, _gitlab_scripts], ids=["github", "gitlab"])
def test_ci_example_shards_then_merge(tmp_path: Path, read: Any) -> None:
    shard_scripts, merge_scripts, variables = read()
    assert len(shard_scripts) == 1 and len(merge_scripts) == 1
    assert variables["PY"] == ".venv/bin/python" and variables["CROSSCHECK_SELECTION"] == ""
    # The workspace is a folder of its own (as a CI job's checkout is); the project's interpreter runs.
    env = {"PY": sys.executable, "CROSSCHECK_SELECTION": f"--stage {STAGE} --jobs 1 --platform {PLATFORM}"}
    for index in range(1, SHARDS + 1):
        done = _bash(shard_scripts[0], tmp_path, {**env, "CI_NODE_INDEX": str(index), "CI_NODE_TOTAL": str(SHARDS)})
        assert done.returncode == 0, done.stderr
        shard = json.loads((tmp_path / f"reports/shard-{index}/results.json").read_text())["shard"]
        assert (shard["index"], shard["count"]) == (index, SHARDS)
    done = _bash(merge_scripts[0], tmp_path, env)
    assert done.returncode == 0, done.stderr
    merged = json.loads((tmp_path / "reports/out/results.json").read_text())
    expected = sorted(f"{STAGE}/{p.stem}" for p in library_paths([STAGE]))
    assert sorted(s["id"] for s in merged["scenes"]) == expected
    assert [m["shard"] for m in merged["merged_from"]] == ["1/2", "2/2"]
    assert (tmp_path / "reports/out/junit.xml").is_file() and (tmp_path / f"reports/out/{STAGE}.html").is_file()
