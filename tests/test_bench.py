"""`crosscheck bench` and its trade page (the measurements themselves are not asserted: they are timings)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from crosscheck.bench import COMBINATIONS, pareto_front
from crosscheck.cli import main
from tests.conftest import PLATFORM

ROOT = Path(__file__).resolve().parents[1]


def test_bench_pareto_front_keeps_only_undominated_points() -> None:
    points = [(3.0, 10.0), (1.0, 50.0), (2.0, 5.0), (4.0, 5.0), (2.5, 20.0), (5.0, 0.0)]
    assert pareto_front(points) == [1, 2, 5]  # (1, 50), (2, 5), (5, 0); the rest are beaten on both axes
    assert pareto_front([]) == []


def test_bench_combinations_are_valid_and_distinct() -> None:
    labels = [k.label() for k in COMBINATIONS]
    assert len(set(labels)) == len(labels) == 17


@pytest.mark.gl
def test_bench_writes_bench_json_and_the_trade_page(tmp_path: Path) -> None:
    scene = ROOT / "scenes/zbuffer/lab_fig8_three_triangles.toml"
    args = ["bench", "--scene", str(scene), "--repeats", "1", "--sizes", "1000", "--platform", PLATFORM]
    assert main([*args, "--out", str(tmp_path)]) == 0
    bench = json.loads((tmp_path / "bench.json").read_text())
    rows = bench["scenes"][0]["rows"]
    assert [r["label"] for r in rows] == [k.label() for k in COMBINATIONS]
    for row in rows:
        assert 0 < row["cpu"]["min_s"] <= row["cpu"]["median_s"] <= row["cpu"]["max_s"]
        assert row["moderngl"]["median_s"] > 0 and row["ssim"] is not None
    exact = next(r for r in rows if r["label"] == "halfspace/8 barycentric")
    assert exact["classes"]["coverage"] == exact["classes"]["edge"] == 0 and exact["passed"]
    assert any(r["pareto"] for r in bench["stages"]["zbuffer"])
    assert {p["renderer"] for p in bench["cost_curve"]} == {
        "cpu lab barycentric", "cpu halfspace/8 barycentric", "moderngl (llvmpipe)"
    }  # fmt: skip
    page = (tmp_path / "trade.html").read_text()
    assert page.count("<svg") == 3 and "Pareto" in page  # the zbuffer chart, the cost curve, depth precision


def test_bench_rejects_bad_sizes(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "--sizes", "1234", "--stage", "triangles"]) == 2
    assert "--sizes: 1234 is not one of" in capsys.readouterr().err


@pytest.mark.gl
def test_bench_takes_the_knobs_to_narrow_the_combinations(tmp_path: Path) -> None:
    scene = ROOT / "scenes/triangles/lab_flat.toml"
    base = ["bench", "--scene", str(scene), "--repeats", "1", "--sizes", "--platform", PLATFORM]
    assert main([*base, "--mode", "gl-exact", "--out", str(tmp_path / "a")]) == 0
    rows = json.loads((tmp_path / "a" / "bench.json").read_text())["scenes"][0]["rows"]
    assert [r["knobs"]["raster"] for r in rows] == ["halfspace"] and rows[0]["passed"]
    assert main([*base, "--raster", "halfspace", "--interpolation", "perspective", "--out", str(tmp_path / "b")]) == 0
    rows = json.loads((tmp_path / "b" / "bench.json").read_text())["scenes"][0]["rows"]
    expected = ["halfspace/4 perspective", "halfspace/8 perspective", "halfspace/16 perspective"]
    assert [r["label"] for r in rows] == [*expected, "halfspace/8 perspective per-fragment"]


@pytest.mark.gl
def test_bench_depth_precision_shows_view_z_holding_and_window_z_fighting(moderngl_renderer: object) -> None:
    from crosscheck.bench import depth_precision

    rows = {(r["setting"], r["distance"]): r for r in depth_precision(moderngl_renderer)}
    # The lab's view z is linear in depth: squares 0.01 apart stay ordered even 1000 away (near = 0.01).
    assert rows[("view_z/float/double", 1000.0)]["cpu_correct"] == 1.0
    assert rows[("view_z/unorm24/double", 1000.0)]["gl_correct"] == 1.0
    # GL's window z is hyperbolic: with near = 0.01 it orders them at 1 and loses them by 1000.
    assert rows[("window_z/float/double", 1.0)]["cpu_correct"] == 1.0
    assert rows[("window_z/float/double", 1000.0)]["cpu_correct"] < 0.5
    assert rows[("window_z/unorm24/double", 1000.0)]["gl_correct"] < 0.5
