"""`crosscheck bench` and its trade page (the measurements themselves are not asserted: they are timings; what is
asserted is how they are taken and read: repeats, noise, duplicates, the anchor's image, the page)."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from crosscheck.bench import (
    COMBINATIONS,
    COST_SIZES,
    MODES,
    ApiFrames,
    TradePoint,
    anchor_threads,
    cost_curve_cpu,
    cpu_key,
    effective_knobs,
    pareto_front,
    sphere_scene,
    stage_summary,
)
from crosscheck.cli import main
from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers.cpu import CpuRenderer, render_scene
from scenes.loader import load_scene
from tests.conftest import PLATFORM

ROOT = Path(__file__).resolve().parents[1]
TORUS_CUBE = ROOT / "scenes/mesh/procedural_torus_cube.toml"


def point(median: float, spread: float, error: float) -> TradePoint:
    return TradePoint(median, median - spread, median + spread, error)


def test_bench_pareto_front_keeps_only_undominated_points() -> None:
    # Without noise (one run, differences past the 5% floor): the textbook front.
    points = [point(3, 0, 10), point(1, 0, 50), point(2, 0, 5), point(4, 0, 5), point(2.5, 0, 20), point(5, 0, 0)]
    assert pareto_front(points) == [1, 2, 5]  # (1, 50), (2, 5), (5, 0); the rest are beaten on both axes
    assert pareto_front([]) == []


def test_bench_pareto_front_takes_time_differences_within_the_noise_as_ties() -> None:
    points = [
        point(10.0, 1.0, 5),  # 0: on the front
        point(10.5, 1.5, 50),  # 1: not faster than 0 beyond the noise, less accurate: dominated by 0
        point(20.0, 1.0, 0),  # 2: the most accurate: on the front
        point(10.2, 2.5, 5),  # 3: tied with 0 in time and error: neither dominates, both stay
        point(5.0, 0.1, 100),  # 4: the fastest, beyond everyone's noise: on the front
        point(6.0, 0.05, 100),  # 5: as accurate as 4, which is faster beyond the noise: dominated
        point(5.2, 0.05, 100),  # 6: 4's median beats its quickest run, but 4 is not 5% faster: a tie, stays
    ]
    assert pareto_front(points) == [4, 6, 0, 3, 2]
    # Faster beyond the noise and more accurate: dominates. Slower within the noise (a tie in time) and strictly
    # more accurate: dominates too.
    assert 1 not in pareto_front([point(10.0, 0.1, 5), point(11.0, 0.1, 50)])
    assert pareto_front([point(11.0, 3.0, 5), point(10.0, 0.1, 50)]) == [0]
    # Faster beyond the noise but less accurate: both on the front.
    assert pareto_front([point(10.0, 0.1, 5), point(5.0, 0.1, 50)]) == [1, 0]
    # One slow run (another process took the core) does not hide a real speed-up: the medians and quickest runs
    # decide, the slowest is only the chart's spread.
    spiked = TradePoint(median_s=10.0, min_s=9.8, max_s=30.0, error=50)
    assert pareto_front([spiked, TradePoint(median_s=13.0, min_s=12.5, max_s=13.5, error=5)]) == [0, 1]
    # But a median inside the other's runs is a tie: the more accurate one dominates.
    assert pareto_front([spiked, TradePoint(median_s=13.0, min_s=9.9, max_s=13.5, error=5)]) == [1]


def test_bench_combinations_are_valid_and_distinct() -> None:
    labels = [k.label() for k in COMBINATIONS]
    assert len(set(labels)) == len(labels) == 17


def test_bench_depth_knobs_shading_and_perspective_are_duplicates_on_2d_stages() -> None:
    distinct_2d = {effective_knobs(k, is_3d=False) for k in COMBINATIONS}
    assert len(distinct_2d) == 8 and {effective_knobs(k, is_3d=True) for k in COMBINATIONS} == set(COMBINATIONS)
    # The claim checked on the renderer itself: knobs that act alike on a 2D scene draw the same pixels.
    scene = load_scene(ROOT / "scenes/interpolation/large_gradient.toml")
    for knobs in COMBINATIONS:
        same = effective_knobs(knobs, is_3d=False)
        assert np.array_equal(render_scene(scene, knobs).color, render_scene(scene, same).color), knobs.label()


def _scene_result(stage: str, is_3d: bool, times: list[float]) -> dict[str, Any]:
    rows = [
        {
            "cpu": {"median_s": t, "min_s": t * 0.99, "max_s": t * 1.01},
            "moderngl": {"median_s": 1.0},
            "differing_pixels": len(times) - i,
            "max_error": 0,
            "ssim": 1.0,
            "passed": True,
        }
        for i, t in enumerate(times)
    ]
    return {"stage": stage, "is_3d": is_3d, "rows": rows}


def test_bench_stage_summary_shows_2d_duplicates_once_and_sums_the_noise() -> None:
    times = [0.01 * (i + 1) for i in range(len(COMBINATIONS))]
    scenes = [_scene_result("lines", False, times), _scene_result("lines", False, times)]
    scenes.append(_scene_result("zbuffer", True, times))
    summary = stage_summary(scenes)
    lines = summary["lines"]
    assert len(lines) == 8 and len(summary["zbuffer"]) == 17
    barycentric = next(r for r in lines if r["label"] == "lab barycentric")
    assert barycentric["also"] == [
        "lab perspective", "lab barycentric window_z/float", "lab barycentric view_z/unorm24",
        "lab barycentric per-fragment",
    ]  # fmt: skip
    assert barycentric["cpu_s"] == pytest.approx(2 * 0.02)  # the stage's two scenes
    assert barycentric["cpu_min_s"] == pytest.approx(2 * 0.02 * 0.99)
    assert barycentric["cpu_max_s"] == pytest.approx(2 * 0.02 * 1.01)
    # Each combination is 10 ms slower and one pixel more accurate than the next: every one is on the front.
    assert all(r["pareto"] for r in summary["zbuffer"])


class CountingRenderer(CpuRenderer):
    """The CPU renderer standing in for GL, counting its frames."""

    def __init__(self) -> None:
        self.frames = 0

    def render(self, scene: Any, *, knobs: RenderKnobs = MODES["lab"], dispatch: str = "inlined") -> Frame:
        self.frames += 1
        return super().render(scene, knobs=knobs, dispatch=dispatch)


def test_bench_cost_curve_honours_its_repeats_at_every_size(monkeypatch: pytest.MonkeyPatch) -> None:
    # The sizes' meshes made tiny: what is checked is how often each is drawn (the old curve halved the repeats
    # from 100k triangles on).
    for size, segments in zip(COST_SIZES, (6, 8, 10, 12), strict=True):
        monkeypatch.setitem(COST_SIZES, size, segments)
    reference = CountingRenderer()
    rows = cost_curve_cpu(reference, tuple(COST_SIZES), repeats=3)
    assert reference.frames == len(COST_SIZES) * (2 + 3)  # warm-up and timed runs of the GL path at each size
    assert cpu_key("fast", 1) == "fast" and cpu_key("fast", 2) == "fast 2T"
    for row in rows:
        assert [t["runs"] for t in (*row["cpu"].values(), row["gl_path"])] == [3] * (3 * len(anchor_threads()) + 1)
        assert list(row["cpu"]) == [cpu_key(m, n) for n in anchor_threads() for m in ("lab", "gl-exact", "fast")]


def test_bench_times_the_same_image_as_the_harness_draws() -> None:
    # The anchor times the renderer as a user calls it (ApiFrames): the picture must be the harness's own.
    for scene in (load_scene(TORUS_CUBE), sphere_scene(1_000)):
        for mode, knobs in MODES.items():
            for threads in (1, 2):
                frame = ApiFrames(scene, knobs, threads=threads)()
                assert np.array_equal(frame.color, render_scene(scene, knobs).color), (mode, threads)
        harness = render_scene(scene, MODES["lab"])
        assert harness.depth is not None and harness.primitive_id is not None
        covered = ApiFrames(scene, MODES["lab"]).covered_pixels()
        assert covered == np.count_nonzero(np.isfinite(harness.depth)) == np.count_nonzero(harness.primitive_id >= 0)


def test_bench_anchor_refuses_scenes_it_cannot_draw() -> None:
    with pytest.raises(ValueError, match="lab_flat: the anchor draws lit or coloured triangles, not a 2D scene"):
        ApiFrames(load_scene(ROOT / "scenes/triangles/lab_flat.toml"), MODES["lab"])


def test_bench_labels_on_the_trade_chart_never_overlap() -> None:
    import matplotlib.pyplot as plt
    import matplotlib.text

    from reports.trade import place_labels

    figure, axes = plt.subplots(figsize=(7.2, 4.6))
    # A smudge of points: ten within a few per cent of each other, pairs on top of each other, and outliers.
    xs = [10.0, 10.1, 10.2, 10.2, 10.3, 10.4, 10.5, 10.6, 10.7, 10.7, 12.5, 12.8]
    ys = [5.0, 6.0, 5.5, 5.5, 6.5, 5.2, 6.1, 5.8, 6.3, 6.3, 1.0, 40.0]
    axes.scatter(xs, ys)
    axes.set_xlim(9.5, 13)
    axes.set_ylim(0, 45)
    annotations = place_labels(figure, axes, xs, ys, [str(n) for n in range(1, len(xs) + 1)])
    texts = [a.get_text() for a in annotations]
    assert "3,4" in texts and "9,10" in texts  # points drawn on top of each other share a label
    assert sorted(int(n) for t in texts for n in t.split(",")) == list(range(1, 13))  # every point named once
    renderer = figure.canvas.get_renderer()
    boxes = [matplotlib.text.Text.get_window_extent(a, renderer) for a in annotations]
    frame = axes.get_window_extent(renderer)
    for i, box in enumerate(boxes):
        assert frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1), texts[i]
        for j in range(i):
            assert not box.overlaps(boxes[j]), (texts[i], texts[j])
    plt.close(figure)


@pytest.mark.gl
def test_bench_resident_anchor_draws_the_gl_paths_image(moderngl_renderer: Any) -> None:
    from reference.context import create_context
    from reference.resident import GL_PATH_KNOBS, ResidentMesh, image_difference

    ctx = create_context(PLATFORM)
    try:
        for scene in (load_scene(TORUS_CUBE), sphere_scene(1_000)):
            mesh = ResidentMesh(ctx, scene)
            with ctx:
                frame = mesh.frame()
            mesh.release()
            assert frame.color.shape == (scene.height, scene.width, 3)
            gl_path = moderngl_renderer.render(scene, knobs=GL_PATH_KNOBS)
            difference = image_difference(frame, gl_path, scene.background)
            assert difference["within_tolerance"], difference
            covered = (frame.color != np.array(scene.background)).any(axis=2)
            assert covered.mean() > 0.05  # it drew the mesh, not a cleared image
            # The lab's mode snaps vertices to pixel centres: the anchor is not that picture.
            lab = image_difference(frame, moderngl_renderer.render(scene, knobs=MODES["lab"]), scene.background)
            assert not lab["within_tolerance"]
    finally:
        ctx.release()


@pytest.mark.gl
def test_bench_writes_bench_json_and_the_trade_page(tmp_path: Path) -> None:
    scene = ROOT / "scenes/zbuffer/lab_fig8_three_triangles.toml"
    flat = ROOT / "scenes/triangles/lab_flat.toml"
    args = ["bench", "--scene", str(scene), str(flat), str(TORUS_CUBE), "--repeats", "1", "--sizes", "1000"]
    assert main([*args, "--platform", PLATFORM, "--out", str(tmp_path)]) == 0
    bench = json.loads((tmp_path / "bench.json").read_text())
    rows = bench["scenes"][0]["rows"]
    assert [r["label"] for r in rows] == [k.label() for k in COMBINATIONS]
    for row in rows:
        assert 0 < row["cpu"]["min_s"] <= row["cpu"]["median_s"] <= row["cpu"]["max_s"]
        assert row["moderngl"]["median_s"] > 0 and row["ssim"] is not None and row["same_as"] is None
    exact = next(r for r in rows if r["label"] == "halfspace/8 barycentric")
    assert exact["classes"]["coverage"] == exact["classes"]["edge"] == 0 and exact["passed"]
    assert any(r["pareto"] for r in bench["stages"]["zbuffer"])
    # The 2D scene: duplicates drawn once, their rows the measured one's.
    flat_rows = {r["label"]: r for r in bench["scenes"][1]["rows"]}
    assert flat_rows["lab perspective"]["same_as"] == "lab barycentric"
    assert flat_rows["lab perspective"]["cpu"] == flat_rows["lab barycentric"]["cpu"]
    assert len(bench["stages"]["triangles"]) == 8
    # The anchor: the mesh scene, every mode against llvmpipe at 1 and all threads, ratios of this run's medians.
    threads = list(dict.fromkeys((1, os.cpu_count() or 1)))
    anchor = bench["anchor"]
    assert anchor["threads"] == threads and anchor["renderer"].startswith("llvmpipe")
    (row,) = anchor["scenes"]
    modes = [cpu_key(m, n) for n in threads for m in ("lab", "gl-exact", "fast")]
    assert row["id"] == "mesh/procedural_torus_cube" and list(row["cpu"]) == modes
    for mode, timing in row["cpu"].items():
        assert timing["runs"] == anchor["repeats"] == 3
        for n in threads:
            resident = row["resident"][str(n)]["median_s"]
            assert row["ratios"][mode][f"resident_{n}"] == pytest.approx(timing["median_s"] / resident)
        assert row["ratios"][mode]["gl_path"] == pytest.approx(timing["median_s"] / row["gl_path"]["median_s"])
    assert all(m["within_tolerance"] for m in row["gl_path_match"].values())
    # The cost curve: every mode, the GL path and both llvmpipe draws, per triangle and per pixel.
    renderers = [f"cpu {m}" for m in modes] + ["moderngl GL path"]
    renderers += [f"llvmpipe resident, {n} thread{'s' if n > 1 else ''}" for n in threads]
    assert [p["renderer"] for p in bench["cost_curve"]] == renderers
    for p in bench["cost_curve"]:
        assert p["runs"] == 1 and p["ns_per_triangle"] == pytest.approx(1e9 * p["median_s"] / p["triangles"])
        assert p["ns_per_pixel"] == pytest.approx(1e9 * p["median_s"] / 250_000)
        assert p["ns_per_pixel"] < p["ns_per_covered_pixel"] < 20 * p["ns_per_pixel"]  # the sphere fills a part
    page = (tmp_path / "trade.html").read_text()
    # The zbuffer, triangles and mesh charts, the cost curve, depth precision.
    assert page.count("<svg") == 5 and "Pareto" in page and 'id="anchor"' in page
    # Every point of a trade chart has its hover text, numbered as its table row.
    titles = re.findall(r'<g id="trade-triangles-(\d+)"><title>(\d+)\. ', page)
    assert [(int(a), int(b)) for a, b in titles] == [(n, n) for n in range(1, 9)]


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
