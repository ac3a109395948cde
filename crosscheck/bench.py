"""`crosscheck bench`: the speed/accuracy trade, measured. For every combination of the CPU renderer's knobs, its
time per frame and its distance to GL (compared with the GL equivalent of the same choice) on the same scenes,
moderngl's own time per frame in the same run; on the mesh scenes the anchor, each mode's time as a user calls the
renderer on one and on all threads against llvmpipe drawing the same mesh from resident buffers (reference.resident)
at one and all threads; and the cost of meshes of growing size."""

from __future__ import annotations

import os
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

import cpu_renderer._core as core
from crosscheck.frame import Frame
from crosscheck.knobs import MODES, RenderKnobs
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


# A combination counts as faster than another only when its median beats the other's quickest run and is at
# least this much lower: a shared 2-core machine moves single runs by more than that.
NOISE_FLOOR = 0.05
# The anchor (CPU renderer against llvmpipe on the mesh scenes) times this many times more runs than --repeats:
# it gives the headline ratios.
ANCHOR_REPEAT_FACTOR = 3
# The image the cost curve's ns/pixel divides by (the spheres fill a 500x500 image).
COST_IMAGE = (500, 500)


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


@dataclass(frozen=True)
class TradePoint:
    """One combination on a trade chart: its time per frame (median, quickest and slowest run) and its error."""

    median_s: float
    min_s: float
    max_s: float
    error: float


def faster_beyond_noise(a: TradePoint, b: TradePoint) -> bool:
    """Whether `a` is faster than `b` by more than the measured noise: its median beats b's quickest run (so at
    least half of a's runs are quicker than every one of b's), and is lower than b's by NOISE_FLOOR at least (with
    one run, min = median). The slowest runs are not used: on a shared machine they measure the other processes
    (one descheduled run would hide any speed-up); they are shown on the chart as the spread."""
    return a.median_s < b.min_s and a.median_s * (1 + NOISE_FLOOR) < b.median_s


def dominates(a: TradePoint, b: TradePoint) -> bool:
    """Pareto dominance with time differences inside the noise taken as ties: `a` is no less accurate and either
    faster beyond the noise, or tied in time (neither faster beyond the noise) and strictly more accurate."""
    if a.error > b.error:
        return False
    if faster_beyond_noise(a, b):
        return True
    return a.error < b.error and not faster_beyond_noise(b, a)


def pareto_front(points: list[TradePoint]) -> list[int]:
    """Indices of the points no other point dominates (dominates: lower is better on both axes), by median time."""
    front = [i for i, p in enumerate(points) if not any(dominates(q, p) for j, q in enumerate(points) if j != i)]
    return sorted(front, key=lambda i: (points[i].median_s, points[i].error))


def effective_knobs(knobs: RenderKnobs, is_3d: bool) -> RenderKnobs:
    """The knobs as they act on a stage: a 2D scene has no depth buffer, no lighting and no w, so its renderer
    reads neither the depth knobs nor the shading, and perspective interpolation is the barycentric one there
    (crosscheck.renderers.cpu.render_scene); the GL side draws 2D scenes whatever the knobs."""
    if is_3d:
        return knobs
    interpolation = "barycentric" if knobs.interpolation == "perspective" else knobs.interpolation
    return replace(knobs, interpolation=interpolation, depth="view_z", depth_format="float", shading="vertex")


def bench_scene(
    scene: Scene, reference: Renderer, repeats: int, combinations: tuple[RenderKnobs, ...] = COMBINATIONS
) -> dict[str, Any]:
    """Every combination on one scene: CPU time, distance to GL, and GL's time under each combination. The CPU
    runs are timed together, then the GL ones: llvmpipe's rasterizer threads stay busy a while after a draw
    and would otherwise slow the CPU renderer's next run on a small machine. A combination that acts as an
    earlier one on this scene (effective_knobs) is not drawn again: its row is the earlier one's, `same_as` it."""
    first: dict[RenderKnobs, int] = {}
    for i, knobs in enumerate(combinations):
        first.setdefault(effective_knobs(knobs, scene.is_3d), i)
    measured = sorted(first.values())
    cpu_runs = {i: time_frames(partial(render_scene, scene, combinations[i]), repeats) for i in measured}
    gl_runs = {i: time_frames(partial(reference.render, scene, knobs=combinations[i]), repeats) for i in measured}
    rows: list[dict[str, Any]] = []
    for i, knobs in enumerate(combinations):
        original = first[effective_knobs(knobs, scene.is_3d)]
        if original != i:
            rows.append(
                rows[original] | {"knobs": knobs.as_dict(), "label": knobs.label(), "same_as": rows[original]["label"]}
            )
            continue
        (cpu_time, cpu), (gl_time, gl) = cpu_runs[i], gl_runs[i]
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
                "same_as": None,
            }
        )
    return {
        "id": scene.id, "stage": scene.stage, "name": scene.name, "size": list(scene.size), "is_3d": scene.is_3d,
        "rows": rows,
    }  # fmt: skip


def sphere_scene(triangles: int) -> Scene:
    """A lit UV sphere of about `triangles` triangles filling a 500x500 image."""
    segments = COST_SIZES[triangles]
    return Scene(
        name=f"sphere of {triangles} triangles",
        stage="mesh",
        size=COST_IMAGE,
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


class ApiFrames:
    """The CPU renderer as a user calls it (the README's part III main) on a mesh scene: the mesh arrays (from the
    renderer's own mesh stage), the render state and the engine made once; per frame a new z-buffered image,
    filled, the triangles drawn, the colour copied out. No primitive ids, depths or outlines are read."""

    def __init__(self, scene: Scene, knobs: RenderKnobs, threads: int = 1) -> None:
        from crosscheck.renderers.cpu import cpu_mesh, make_camera, render_state
        from reference.resident import unsupported
        from scenes.geometry import scene_geometry

        reason = unsupported(scene)
        if reason is not None:
            raise ValueError(f"{scene.id}: the anchor draws lit or coloured triangles, not {reason}")
        self.scene = scene
        geometry = scene_geometry(scene, cpu_mesh)
        self.arrays = (geometry.positions, geometry.colors, geometry.faces)
        self.normals = geometry.normals
        self.state = render_state(scene, knobs)
        self.engine = core.RenderEngine(make_camera(scene.camera), self.state)
        self.engine.threads = threads
        lighting = scene.lighting
        self.lighting = None
        if lighting is not None:
            self.lighting = (
                core.ShadingParameters(lighting.ambient, lighting.diffuse, lighting.specular, lighting.exponent),
                core.LightParameters(lighting.light_position, lighting.light_color),
            )

    def __call__(self) -> Frame:
        return Frame(color=np.array(self._draw().pixels))

    def covered_pixels(self) -> int:
        """How many pixels the mesh covers (a finite depth), for the cost per drawn pixel."""
        return int(np.count_nonzero(np.isfinite(self._draw().depth)))

    def _draw(self) -> core.ImageDrawableZBuffer:
        image = core.ImageDrawableZBuffer(self.scene.width, self.scene.height)
        image.fill(self.scene.background)
        image.set_state(self.state)
        if self.lighting is None:
            self.engine.render_triangles(image, *self.arrays)
        else:
            shading, light = self.lighting
            self.engine.render_triangles(image, *self.arrays, normals=self.normals, shading=shading, light=light)
        return image


def anchor_cpu(scenes: list[Scene], reference: Renderer, repeats: int) -> list[dict[str, Any]]:
    """Each mesh scene's CPU time per mode (as a user calls it: ApiFrames), then each one's GL path time (the
    lab's mode: the mesh uploaded and three attachments read each frame), in this process: all CPU runs before
    any GL one, as in bench_scene."""
    from scenes.geometry import scene_geometry

    cpu = [
        {
            cpu_key(m, n): time_frames(ApiFrames(s, knobs, threads=n), repeats)[0].as_dict()
            for n in anchor_threads()
            for m, knobs in MODES.items()
        }
        for s in scenes
    ]
    gl_path = [time_frames(partial(reference.render, s, knobs=MODES["lab"]), repeats)[0].as_dict() for s in scenes]
    return [
        {
            "id": scene.id,
            "name": scene.name,
            "size": list(scene.size),
            "triangles": scene_geometry(scene).triangle_count,
            "cpu": cpu[i],
            "gl_path": gl_path[i],
            "cgal": any(m.source.startswith("cgal:") for m in scene.meshes),
            "covered_pixels": ApiFrames(scene, MODES["lab"]).covered_pixels(),
        }
        for i, scene in enumerate(scenes)
    ]


def anchor_threads() -> tuple[int, ...]:
    """The thread counts the anchor is measured at, llvmpipe's and the CPU renderer's alike: one, and all the
    machine's (llvmpipe's default, and `--threads`')."""
    return tuple(dict.fromkeys((1, os.cpu_count() or 1)))


def cpu_key(mode: str, threads: int) -> str:
    """A CPU timing's name in the anchor: the mode, with its thread count beyond one ("fast 2T")."""
    return mode if threads == 1 else f"{mode} {threads}T"


def with_resident(rows: list[dict[str, Any]], resident: dict[int, list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """Each row with its llvmpipe resident timing per thread count and the ratios of its CPU modes: CPU median
    over resident median (per thread count) and over the GL path's."""
    out = []
    for i, row in enumerate(rows):
        timings = {str(threads): resident[threads][i] for threads in resident}
        ratios = {
            mode: {
                **{f"resident_{threads}": cpu["median_s"] / timing["median_s"] for threads, timing in timings.items()},
                "gl_path": cpu["median_s"] / row["gl_path"]["median_s"],
            }
            for mode, cpu in row["cpu"].items()
        }
        out.append(row | {"resident": timings, "ratios": ratios})
    return out


def cost_curve_cpu(reference: Renderer, sizes: tuple[int, ...], repeats: int) -> list[dict[str, Any]]:
    """Per sphere size: every mode's CPU time (ApiFrames) and the GL path's, `repeats` runs each at every size."""
    return anchor_cpu([sphere_scene(size) for size in sizes], reference, repeats)


def cost_points(rows: list[dict[str, Any]], threads: tuple[int, ...]) -> list[dict[str, Any]]:
    """The cost chart's points of anchor rows (with_resident): one per row and renderer, with the median's ns per
    triangle, per image pixel and per pixel the mesh covers."""
    points = []
    for row in rows:
        pixels = row["size"][0] * row["size"][1]
        timings = [(f"cpu {mode}", t) for mode, t in row["cpu"].items()]
        timings.append(("moderngl GL path", row["gl_path"]))
        timings += [(_resident_name(n), row["resident"][str(n)]) for n in threads]
        for renderer, timing in timings:
            points.append(
                {
                    "triangles": row["triangles"], "renderer": renderer, "mesh": row["id"], **timing,
                    "ns_per_triangle": 1e9 * timing["median_s"] / row["triangles"],
                    "ns_per_pixel": 1e9 * timing["median_s"] / pixels,
                    "ns_per_covered_pixel": 1e9 * timing["median_s"] / max(1, row["covered_pixels"]),
                }
            )  # fmt: skip
    return points


def _resident_name(threads: int) -> str:
    return f"llvmpipe resident, {threads} thread{'s' if threads > 1 else ''}"


def stage_summary(
    scenes: list[dict[str, Any]], combinations: tuple[RenderKnobs, ...] = COMBINATIONS
) -> dict[str, list[dict[str, Any]]]:
    """Per stage and distinct combination: total CPU and GL time per frame over the stage's scenes (median, and
    the sums of the quickest and slowest runs: the noise), and the distance; the Pareto front within the noise.
    Combinations that act alike on the stage (effective_knobs: depth knobs on 2D stages) are one row, `also`
    naming the others."""
    out: dict[str, list[dict[str, Any]]] = {}
    for stage in dict.fromkeys(s["stage"] for s in scenes):
        members = [s for s in scenes if s["stage"] == stage]
        is_3d = any(s["is_3d"] for s in members)
        groups: dict[RenderKnobs, list[int]] = {}
        for i, knobs in enumerate(combinations):
            groups.setdefault(effective_knobs(knobs, is_3d), []).append(i)
        rows = []
        for indices in groups.values():
            i = indices[0]
            picked = [s["rows"][i] for s in members]
            rows.append(
                {
                    "label": combinations[i].label(),
                    "knobs": combinations[i].as_dict(),
                    "also": [combinations[j].label() for j in indices[1:]],
                    "cpu_s": sum(r["cpu"]["median_s"] for r in picked),
                    "cpu_min_s": sum(r["cpu"]["min_s"] for r in picked),
                    "cpu_max_s": sum(r["cpu"]["max_s"] for r in picked),
                    "moderngl_s": sum(r["moderngl"]["median_s"] for r in picked),
                    "differing_pixels": sum(r["differing_pixels"] for r in picked),
                    "max_error": max(r["max_error"] for r in picked),
                    "mean_ssim": float(np.mean([r["ssim"] for r in picked if r["ssim"] is not None] or [1.0])),
                    "passed": sum(1 for r in picked if r["passed"]),
                    "scenes": len(picked),
                }
            )
        points = [TradePoint(r["cpu_s"], r["cpu_min_s"], r["cpu_max_s"], r["differing_pixels"]) for r in rows]
        front = pareto_front(points)
        for i, row in enumerate(rows):
            row["pareto"] = i in front
        out[stage] = rows
    return out


def run_bench(paths: list[Path], platform: str, repeats: int, sizes: tuple[int, ...],
              combinations: tuple[RenderKnobs, ...] = COMBINATIONS,
              on_scene: Callable[[str], None] | None = None, depth: bool = True) -> dict[str, Any]:  # fmt: skip
    """The whole bench: every combination on every scene, the anchor on the mesh scenes (CPU modes against the GL
    path and llvmpipe's resident draw at 1 and all threads), the cost curve, the depth-precision study."""
    from crosscheck.renderers import RendererConfig, create_renderer
    from reference.resident import GL_PATH_KNOBS, image_difference, measure_resident, unsupported

    reference = create_renderer("moderngl", RendererConfig(platform))
    try:
        scenes, anchored = [], []
        for path in paths:
            scene = load_scene(path)
            if on_scene:
                on_scene(scene.id)
            scenes.append(bench_scene(scene, reference, repeats, combinations))
            if scene.stage == "mesh" and unsupported(scene) is None:
                anchored.append(scene)
        if on_scene and (anchored or sizes):
            on_scene("anchor: CPU modes and the GL path")
        anchor_repeats = ANCHOR_REPEAT_FACTOR * repeats
        anchor = anchor_cpu(anchored, reference, anchor_repeats)
        # What the anchor must draw: the GL path's image under the knobs that draw as it does.
        gl_images = [reference.render(scene, knobs=GL_PATH_KNOBS) for scene in anchored]
        curve = cost_curve_cpu(reference, sizes, repeats)
        depth_rows = depth_precision(reference) if depth else []
        gl = reference.info.as_dict()
    finally:
        reference.release()
    # llvmpipe's resident draws last, each thread count in its own process, after this process's GL is released.
    jobs = [(scene, anchor_repeats) for scene in anchored] + [(sphere_scene(size), repeats) for size in sizes]
    resident: dict[int, list[dict[str, Any]]] = {}
    resident_renderer = None
    for threads in anchor_threads() if jobs else ():
        if on_scene:
            on_scene(f"anchor: llvmpipe resident, {threads} thread(s)")
        measured = measure_resident(jobs, threads, platform)
        resident[threads], resident_renderer = measured["timings"], measured["renderer"]
        for row, scene, gl_image, color in zip(anchor, anchored, gl_images, measured["colors"], strict=False):
            row.setdefault("gl_path_match", {})[str(threads)] = image_difference(
                Frame(color=color), gl_image, scene.background
            )
    anchor = with_resident(anchor, {n: t[: len(anchor)] for n, t in resident.items()})
    curve = with_resident(curve, {n: t[len(anchor) :] for n, t in resident.items()})
    return {
        "gl": gl,
        "repeats": repeats,
        "noise_floor": NOISE_FLOOR,
        "combinations": [replace(k).as_dict() | {"label": k.label()} for k in combinations],
        "scenes": scenes,
        "stages": stage_summary(scenes, combinations),
        "anchor": {
            "repeats": anchor_repeats,
            "threads": list(resident),
            "renderer": resident_renderer,
            "scenes": anchor,
        },
        "cost_curve": cost_points(curve, tuple(resident)),
        "cost_image": list(COST_IMAGE),
        "cgal_points": cost_points([row for row in anchor if row["cgal"]], tuple(resident)),
        "depth_precision": depth_rows,
    }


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


def bench_tables(bench: dict[str, Any]) -> list[Any]:
    """What `crosscheck bench` prints: the anchor (each mesh scene's CPU modes against llvmpipe's resident draw at
    one and all threads and the GL path, with the ratios), the stages' trade (distinct combinations, median and
    quickest..slowest, Pareto within the noise), and the cost curve in ns per triangle. Narrow enough for 80
    columns; cells fold rather than lose digits."""
    from rich.table import Table

    tables = []
    anchor = bench.get("anchor") or {}
    threads = anchor.get("threads", [])
    if anchor.get("scenes"):
        table = Table(
            title=f"CPU renderer (ms) against llvmpipe resident at {', '.join(f'{n}T' for n in threads)} "
            f"(LP_NUM_THREADS) and the GL path; median of {anchor['repeats']} runs, ratios CPU ÷ each"
        )
        for column in ("scene", "mode", "CPU", *(f"{n}T" for n in threads), "GL path"):
            table.add_column(column, justify="left" if column in ("scene", "mode") else "right", overflow="fold")
        for column in (*(f"÷{n}T" for n in threads), "÷GL"):
            table.add_column(column, justify="right", overflow="fold")
        for row in anchor["scenes"]:
            references = (
                *(f"{1000 * row['resident'][str(n)]['median_s']:.1f}" for n in threads),
                f"{1000 * row['gl_path']['median_s']:.1f}",
            )
            names = (row["name"], f"{row['triangles']} tri.")
            for k, mode in enumerate(row["cpu"]):
                ratios = row["ratios"][mode]
                table.add_row(
                    names[k] if k < len(names) else "", mode, f"{1000 * row['cpu'][mode]['median_s']:.1f}",
                    *(references if k == 0 else ("",) * len(references)),
                    *(f"{ratios[f'resident_{n}']:.2f}" for n in threads), f"{ratios['gl_path']:.2f}",
                    end_section=k == len(row["cpu"]) - 1,
                )  # fmt: skip
        tables.append(table)
    table = Table(title="speed against accuracy (whole stages, distinct combinations; ms)")
    for column in ("stage", "combination", "CPU", "min..max", "GL path", "px ≠ GL", "Pareto"):
        table.add_column(column, overflow="fold")
    for stage, rows in bench["stages"].items():
        for row in rows:
            table.add_row(
                stage, row["label"] + (f" (= {len(row['also'])} more)" if row["also"] else ""),
                f"{1000 * row['cpu_s']:.2f}", f"{1000 * row['cpu_min_s']:.2f}..{1000 * row['cpu_max_s']:.2f}",
                f"{1000 * row['moderngl_s']:.2f}", str(row["differing_pixels"]), "★" if row["pareto"] else "",
            )  # fmt: skip
    tables.append(table)
    curve = bench.get("cost_curve") or []
    if curve:
        sizes = sorted({p["triangles"] for p in curve})
        runs = sorted({p["runs"] for p in curve})
        table = Table(title=f"cost curve: ns per triangle (median of {'/'.join(map(str, runs))} runs, lit spheres)")
        table.add_column("renderer", overflow="fold")
        for size in sizes:
            table.add_column(f"{size}", justify="right", overflow="fold")
        for renderer in dict.fromkeys(p["renderer"] for p in curve):
            by_size = {p["triangles"]: p for p in curve if p["renderer"] == renderer}
            table.add_row(renderer, *(f"{by_size[s]['ns_per_triangle']:.0f}" if s in by_size else "" for s in sizes))
        tables.append(table)
    return tables
