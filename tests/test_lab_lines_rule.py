"""This project's renderer draws the lab's Bresenham lines in every mode, and its lines are judged by the lab's
rule whatever the references (GL's diamond-exit rule would excuse a lost endpoint, and the lines' geometry check
only asks that nothing lies 1.5 px off): a renderer that drops a line's last pixel or draws it dotted fails."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from crosscheck.cli import main
from crosscheck.frame import Frame
from crosscheck.renderers.cpu import CpuRenderer
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl
ROOT = Path(__file__).resolve().parents[1]
AXIS = ROOT / "scenes" / "lines" / "axis_and_diagonal.toml"


def _run_with(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, damage: Callable[[Frame], None], *modes: str) -> Any:
    original = CpuRenderer.render

    def damaged(self: CpuRenderer, scene: Any, **options: Any) -> Frame:
        frame = original(self, scene, **options)
        if type(self) is CpuRenderer:  # the renderer under test, not the lab reference
            damage(frame)
        return frame

    monkeypatch.setattr(CpuRenderer, "render", damaged)
    out = tmp_path / "report"
    code = main(["run", "--platform", PLATFORM, "--jobs", "1", "--out", str(out), "--scene", str(AXIS), *modes])
    return code, json.loads((out / "results.json").read_text())["scenes"][0]


def _drop_pixels(every: int) -> Callable[[Frame], None]:
    def damage(frame: Frame) -> None:
        assert frame.primitive_id is not None
        ys, xs = np.nonzero(frame.primitive_id >= 0)
        for y, x in list(zip(ys, xs, strict=True))[::every]:
            frame.color[y, x] = (255, 255, 255)
            frame.primitive_id[y, x] = -1

    return damage


@pytest.mark.parametrize("mode", ["lab", "gl-exact"])
def test_lab_lines_rule_fails_a_renderer_that_draws_lines_dotted(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, mode: str
) -> None:
    code, scene = _run_with(tmp_path, monkeypatch, _drop_pixels(5), "--mode", mode)
    assert code == 1 and not scene["geometry"]["passed"], scene["geometry"]
    assert "gap:" in scene["geometry"]["summary"]


def test_lab_lines_rule_passes_the_renderer_as_it_is(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code, scene = _run_with(tmp_path, monkeypatch, lambda frame: None)
    assert code == 0 and scene["geometry"]["passed"]
