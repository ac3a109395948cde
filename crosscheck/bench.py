"""`crosscheck bench`: the speed/accuracy trade, measured. For every combination of the CPU renderer's knobs, its
time per frame and its distance to GL (compared with the GL equivalent of the same choice) on the same scenes,
moderngl's own time per frame in the same run, and the cost of meshes of growing size."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers import Renderer
from crosscheck.renderers.cpu import render_scene
from reports.compare import Primitives, compare
from reports.tolerance import tolerance_for
from scenes.loader import load_scene
from scenes.model import CameraSpec, Lighting, MeshInstance, Scene

# The combinations measured: each rasterizer with its interpolations and fixed points, then one knob at a time
# from the lab's choices and from the closest to GL (the full product is every combination, all valid, but
# 2 x 3 x 3 x 2 x 2 x 2 x 2 of them would take the bench an hour here).
COMBINATIONS: tuple[RenderKnobs, ...] = (
    RenderKnobs("lab", 8, "incremental"),
    RenderKnobs("lab", 8, "barycentric"),
    RenderKnobs("lab", 8, "perspective"),
    RenderKnobs("halfspace", 8, "incremental"),
    *(RenderKnobs("halfspace", bits, interp) for bits in (4, 8, 16) for interp in ("barycentric", "perspective")),
    # The depth model, from the lab's choice and from the closest to GL.
    RenderKnobs("lab", 8, "barycentric", depth="window_z"),
    RenderKnobs("lab", 8, "barycentric", depth_format="unorm24"),
    RenderKnobs("halfspace", 8, "barycentric", depth="window_z", depth_format="unorm24"),
    # Single precision.
    RenderKnobs("lab", 8, "barycentric", scalar="float"),
    RenderKnobs("halfspace", 8, "barycentric", scalar="float"),
    # Lighting per fragment.
    RenderKnobs("lab", 8, "barycentric", shading="fragment"),
    RenderKnobs("halfspace", 8, "perspective", shading="fragment"),
)
# Meshes for the cost curve: UV spheres of about 1k, 10k, 100k and 500k triangles.
COST_SIZES = {1_000: 32, 10_000: 100, 100_000: 316, 500_000: 707}


@dataclass(frozen=True)
class Timing:
    median: float
    minimum: float
    maximum: float
    runs: int

    def as_dict(self) -> dict[str, float | int]:
        return {"median_s": self.median, "min_s": self.minimum, "max_s": self.maximum, "runs": self.runs}


def time_frames(draw: Callable[[], Frame], repeats: int, warmup: int = 2) -> tuple[Timing, Frame]:
    """Median, min and max wall time of `draw` over `repeats` runs after `warmup` runs; the last frame."""
    frame = draw()
    for _ in range(warmup - 1):
        frame = draw()
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        frame = draw()
        times.append(time.perf_counter() - started)
    return Timing(statistics.median(times), min(times), max(times), repeats), frame


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points no other point beats on both axes (lower is better), by increasing x."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def bench_scene(
    scene: Scene, reference: Renderer, repeats: int, combinations: tuple[RenderKnobs, ...] = COMBINATIONS
) -> dict[str, Any]:
    """Every combination on one scene: CPU time, distance to GL, and GL's time under each combination. The CPU
    runs are timed together, then the GL ones: llvmpipe's rasterizer threads stay busy a while after a draw
    and would otherwise slow the CPU renderer's next run on a small machine."""
    cpu_runs = [time_frames(partial(render_scene, scene, knobs), repeats) for knobs in combinations]
    gl_runs = [time_frames(partial(reference.render, scene, knobs=knobs), repeats) for knobs in combinations]
    rows = []
    for knobs, (cpu_time, cpu), (gl_time, gl) in zip(combinations, cpu_runs, gl_runs, strict=True):
        result = compare(cpu, gl, "moderngl", scene, tolerance_for(scene, knobs), Primitives.from_scene(scene, knobs))
        rows.append(
            {
                "knobs": knobs.as_dict(),
                "label": knobs.label(),
                "cpu": cpu_time.as_dict(),
                "moderngl": gl_time.as_dict(),
                "differing_pixels": result.differing,
                "max_error": result.max_error,
                "mean_error": result.mean_error,
                "ssim": result.ssim,
                "classes": result.classes,
                "passed": result.passed,
            }
        )
    return {"id": scene.id, "stage": scene.stage, "name": scene.name, "size": list(scene.size), "rows": rows}


def sphere_scene(triangles: int) -> Scene:
    """A lit UV sphere of about `triangles` triangles filling a 500x500 image."""
    segments = COST_SIZES[triangles]
    return Scene(
        name=f"sphere of {triangles} triangles",
        stage="mesh",
        size=(500, 500),
        meshes=(
            MeshInstance(
                source="procedural:sphere",
                procedural="sphere",
                segments=(segments, segments // 2),
                color=(200, 60, 40),
                translate=(0.0, 0.0, 3.0),
            ),
        ),
        camera=CameraSpec(fov_y=45.0, near=0.5, far=10.0),
        lighting=Lighting(0.2, 0.8, 60.0, 20.0, (-2.0, -3.0, -4.0)),
    )


def cost_curve(reference: Renderer, sizes: tuple[int, ...], repeats: int) -> list[dict[str, Any]]:
    """Time per frame against triangle count, for each raster mode and for GL."""
    modes = (RenderKnobs("lab", 8, "barycentric"), RenderKnobs("halfspace", 8, "barycentric"))
    from scenes.geometry import scene_geometry

    points = []
    for size in sizes:
        scene = sphere_scene(size)
        runs = max(2, repeats if size <= 10_000 else repeats // 2)
        triangles = scene_geometry(scene).triangle_count
        for knobs in modes:
            timing, frame = time_frames(partial(render_scene, scene, knobs), runs)
            del frame
            points.append({"triangles": triangles, "renderer": f"cpu {knobs.label()}", **timing.as_dict()})
        timing, _ = time_frames(partial(reference.render, scene, knobs=modes[0]), runs)
        points.append({"triangles": triangles, "renderer": "moderngl (llvmpipe)", **timing.as_dict()})
    return points


def stage_summary(
    scenes: list[dict[str, Any]], combinations: tuple[RenderKnobs, ...] = COMBINATIONS
) -> dict[str, list[dict[str, Any]]]:
    """Per stage and combination: total CPU and GL time per frame over the stage's scenes, and the distance."""
    out: dict[str, list[dict[str, Any]]] = {}
    for stage in dict.fromkeys(s["stage"] for s in scenes):
        rows = []
        members = [s for s in scenes if s["stage"] == stage]
        for i, knobs in enumerate(combinations):
            picked = [s["rows"][i] for s in members]
            rows.append(
                {
                    "label": knobs.label(),
                    "knobs": knobs.as_dict(),
                    "cpu_s": sum(r["cpu"]["median_s"] for r in picked),
                    "moderngl_s": sum(r["moderngl"]["median_s"] for r in picked),
                    "differing_pixels": sum(r["differing_pixels"] for r in picked),
                    "max_error": max(r["max_error"] for r in picked),
                    "mean_ssim": float(np.mean([r["ssim"] for r in picked if r["ssim"] is not None] or [1.0])),
                    "passed": sum(1 for r in picked if r["passed"]),
                    "scenes": len(picked),
                }
            )
        front = pareto_front([(r["cpu_s"], r["differing_pixels"]) for r in rows])
        for i, row in enumerate(rows):
            row["pareto"] = i in front
        out[stage] = rows
    return out


def cgal_points(scenes: list[dict[str, Any]], paths: list[Path]) -> list[dict[str, Any]]:
    """The library's CGAL meshes on the cost chart: their triangle count and their times (lab, half-space 8 bits
    and GL), from the scene rows already measured."""
    from scenes.geometry import scene_geometry

    points = []
    for result, path in zip(scenes, paths, strict=True):
        scene = load_scene(path)
        if not any(m.source.startswith("cgal:") for m in scene.meshes):
            continue
        triangles = scene_geometry(scene).triangle_count
        for row in result["rows"]:
            if row["label"] in ("lab barycentric", "halfspace/8 barycentric"):
                points.append({"triangles": triangles, "renderer": f"cpu {row['label']}", "mesh": scene.id,
                               **row["cpu"]})  # fmt: skip
                if row["label"] == "halfspace/8 barycentric":
                    points.append({"triangles": triangles, "renderer": "moderngl (llvmpipe)", "mesh": scene.id,
                                   **row["moderngl"]})  # fmt: skip
    return points


def run_bench(paths: list[Path], platform: str, repeats: int, sizes: tuple[int, ...],
              combinations: tuple[RenderKnobs, ...] = COMBINATIONS,
              on_scene: Callable[[str], None] | None = None, depth: bool = True) -> dict[str, Any]:  # fmt: skip
    from crosscheck.renderers import RendererConfig, create_renderer

    reference = create_renderer("moderngl", RendererConfig(platform))
    try:
        scenes = []
        for path in paths:
            scene = load_scene(path)
            if on_scene:
                on_scene(scene.id)
            scenes.append(bench_scene(scene, reference, repeats, combinations))
        curve = cost_curve(reference, sizes, repeats) if sizes else []
        return {
            "gl": reference.info.as_dict(),
            "repeats": repeats,
            "combinations": [replace(k).as_dict() | {"label": k.label()} for k in combinations],
            "scenes": scenes,
            "stages": stage_summary(scenes, combinations),
            "cost_curve": curve,
            "cgal_points": cgal_points(scenes, paths),
            "depth_precision": depth_precision(reference) if depth else [],
        }
    finally:
        reference.release()


# The depth-precision study: two parallel squares filling the view, DEPTH_SEPARATION apart, at each distance,
# near = 0.01; the share of pixels where the nearer one wins, drawn in either order, per depth setting.
DEPTH_DISTANCES = (1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0)
DEPTH_SEPARATION = 0.01
DEPTH_SETTINGS: tuple[RenderKnobs, ...] = tuple(
    RenderKnobs(depth=depth, depth_format=fmt, scalar=scalar)
    for depth in ("view_z", "window_z")
    for fmt in ("float", "unorm24")
    for scalar in ("double", "float")
)


def _square_pair(distance: float, near_first: bool) -> Scene:
    from scenes.model import Triangle3D

    def square(z: float, colour: tuple[int, int, int]) -> tuple[Triangle3D, Triangle3D]:
        # Slightly tilted so that depth varies across the image, as on real surfaces.
        h = 2.0 * z
        a, b, c, d = (-h, -h, z), (h, -h, z * 1.001), (h, h, z * 1.002), (-h, h, z * 1.001)
        return (Triangle3D((a, b, c), (colour,) * 3, True), Triangle3D((a, c, d), (colour,) * 3, True))

    near_pair = square(distance, (220, 60, 60))
    far_pair = square(distance + DEPTH_SEPARATION, (60, 60, 220))
    triangles = (*near_pair, *far_pair) if near_first else (*far_pair, *near_pair)
    return Scene(
        name=f"depth {distance}", stage="extremes", size=(64, 64), triangles_3d=triangles,
        camera=CameraSpec(fov_y=60.0, near=0.01, far=2.0 * distance + 1.0),
    )  # fmt: skip


def depth_precision(reference: Renderer) -> list[dict[str, Any]]:
    """Per setting and distance, the share of pixels where the nearer square wins (CPU), and GL's with its
    closest setting (the reference writes view z to its 24-bit buffer, or keeps its own window z)."""
    rows = []
    for knobs in DEPTH_SETTINGS:
        for distance in DEPTH_DISTANCES:
            shares = []
            gl_shares = []
            for near_first in (True, False):
                scene = _square_pair(distance, near_first)
                near_ids = (0, 1) if near_first else (2, 3)
                cpu = render_scene(scene, knobs).primitive_id
                assert cpu is not None  # the CPU renderer always reports its primitives
                shares.append(float(np.isin(cpu, near_ids).mean()))
                if knobs.scalar == "double":
                    gl = reference.render(scene, knobs=knobs).primitive_id
                    assert gl is not None  # moderngl reports its primitives
                    gl_shares.append(float(np.isin(gl, near_ids).mean()))
            rows.append(
                {
                    "setting": f"{knobs.depth}/{knobs.depth_format}/{knobs.scalar}",
                    "knobs": knobs.as_dict(),
                    "distance": distance,
                    "cpu_correct": min(shares),
                    "gl_correct": min(gl_shares) if gl_shares else None,
                }
            )
    return rows
