"""The cross-check: each scene drawn by the candidate and by each OpenGL reference, compared and reported."""

from __future__ import annotations

import math
import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cpu_renderer.frame import Frame
from cpu_renderer.io import save_image
from cpu_renderer.options import RenderKnobs
from cpu_renderer.render import render_scene
from reference.context import GLUnavailableError
from reference.oracle import OracleRenderer
from reports.compare import SILHOUETTE_TOLERANCE, Primitives, compare, silhouettes
from reports.images import class_mask, depth_error_image, heat_map, ssim_image
from reports.tolerance import DEPTH_RELATIVE_TOLERANCE, ORACLE_TOLERANCE, tolerance_for
from scenes.loader import load_scene
from scenes.model import Scene

REFERENCES = ("moderngl", "pyrender")


@dataclass(frozen=True)
class RunOptions:
    scene_paths: tuple[Path, ...]
    out_dir: Path
    references: tuple[str, ...] = REFERENCES
    platform: str = "egl"
    jobs: int = 1
    candidate: str | None = None  # an external command template, or None for the built-in cpu_renderer
    candidate_timeout: float = 60.0
    knobs: RenderKnobs = field(default_factory=RenderKnobs)  # the CPU renderer's; the references follow


@dataclass
class _Worker:
    """Per-process renderers, created once and reused for every scene the process draws."""

    options: RunOptions
    renderers: dict[str, Any] = field(default_factory=dict)

    def reference(self, name: str) -> Any:
        if name not in self.renderers:
            if name == "moderngl":
                from reference.moderngl_renderer import ModernGLRenderer

                self.renderers[name] = ModernGLRenderer(self.options.platform)
            elif name == "oracle":
                self.renderers[name] = OracleRenderer()
            elif name == "pyrender":
                from reference.pyrender_renderer import PyrenderRenderer

                self.renderers[name] = PyrenderRenderer(self.options.platform)
            else:
                raise ValueError(f"unknown reference {name!r}; expected one of {', '.join(REFERENCES)}")
        return self.renderers[name]


_worker: _Worker | None = None


def _init_worker(options: RunOptions) -> None:
    global _worker
    os.environ["PYOPENGL_PLATFORM"] = options.platform  # before pyrender imports PyOpenGL
    _worker = _Worker(options)


def _render_candidate(scene: Scene, options: RunOptions) -> Frame:
    if options.candidate is None:
        return render_scene(scene, options.knobs)
    from crosscheck.candidate import run_candidate

    return run_candidate(options.candidate, scene, options.candidate_timeout)


def _texture_summary(scene: Scene) -> dict[str, Any]:
    from scenes.textures import texture_pixels

    assert scene.texture is not None
    height, width = texture_pixels(scene.texture).shape[:2]
    return {"source": scene.texture.source, "size": [width, height], "filter": scene.texture.filter,
            "wrap": scene.texture.wrap}  # fmt: skip


def process_scene(path: Path) -> dict[str, Any]:
    """Render one scene on every side, compare, write its images; a JSON-ready result."""
    assert _worker is not None, "process_scene runs in an initialised worker"
    options = _worker.options
    scene = load_scene(path)
    stem = scene.id.replace("/", "-")
    image_dir = options.out_dir / "img" / scene.stage
    image_dir.mkdir(parents=True, exist_ok=True)

    def write(suffix: str, pixels: Any) -> str:
        file = image_dir / f"{path.stem}-{suffix}.png"
        save_image(pixels, file)
        return str(file.relative_to(options.out_dir))

    tolerance = tolerance_for(scene, options.knobs)
    depth_tolerance = DEPTH_RELATIVE_TOLERANCE if tolerance.depth is None else tolerance.depth
    # A variant without a GL equivalent (what the oracle draws) is judged by the oracle: the scene states its
    # tolerance.
    oracle_judged = OracleRenderer.supports(scene)[0]
    shown = ORACLE_TOLERANCE if oracle_judged else tolerance
    candidate_name = "cpu_renderer" if options.candidate is None else "candidate"
    result: dict[str, Any] = {
        "id": scene.id,
        "name": scene.name,
        "stage": scene.stage,
        "description": scene.description,
        "path": str(path),
        "size": list(scene.size),
        "primitives": scene.primitive_count,
        "tolerance": {
            "model": shown.model,
            "lsb": shown.lsb,
            "reason": shown.reason,
            "depth": depth_tolerance if scene.needs_depth else None,
        },
        "interpolator": scene.interpolator,
        "texture": None if scene.texture is None else _texture_summary(scene),
        "candidate": {"name": candidate_name},
        "knobs": options.knobs.as_dict(),
        "references": {},
        "images": {},
        "stem": stem,
    }
    try:
        candidate = _render_candidate(scene, options)
    except Exception as error:  # a failing candidate is a failed verdict, not a crashed run
        result["candidate"]["error"] = f"{type(error).__name__}: {error}"
        result["references"] = {
            name: {"passed": False, "verdict": f"{candidate_name} failed: {error}", "error": str(error)}
            for name in options.references
        }
        result["passed"] = False
        return result
    result["candidate"]["timings"] = candidate.timings
    result["images"]["candidate"] = write(candidate_name, candidate.color)
    primitives = Primitives.from_scene(scene, options.knobs)

    # Variants GL cannot draw (the lab's step) are judged against the numpy oracle, exactly; GL says why not.
    references = options.references
    if oracle_judged and "oracle" not in references:
        references = (*references, "oracle")
    for name in references:
        renderer = _worker.reference(name)
        supports: Callable[[Scene], tuple[bool, str]] | None = getattr(renderer, "supports", None)
        if supports is not None:
            ok, why = supports(scene)
            if not ok:
                result["references"][name] = {"skipped": why, "passed": True}
                continue
        reference = renderer.render(scene, options.knobs)
        geometry_only = bool(getattr(renderer, "geometry_only", lambda _: False)(scene))
        if geometry_only:
            shapes = silhouettes(candidate, reference)
            comparison = compare(*shapes, name, scene, SILHOUETTE_TOLERANCE, primitives, math.inf)
        elif name == "oracle":
            comparison = compare(candidate, reference, name, scene, ORACLE_TOLERANCE, primitives)
        else:
            comparison = compare(candidate, reference, name, scene, tolerance, primitives)
        outcome = comparison.metrics()
        outcome["timings"] = reference.timings
        outcome["geometry_only"] = geometry_only
        if geometry_only:
            outcome["geometry_note"] = getattr(renderer, "geometry_note", lambda _: "")(scene)
        outcome["gl"] = renderer.info.as_dict()
        outcome["images"] = {
            "reference": write(name, reference.color),
            "diff": write(f"{name}-diff", heat_map(comparison.diff)),
            "ssim": write(f"{name}-ssim", ssim_image(comparison.ssim_map, reference.color.shape[:2])),
            "classes": write(f"{name}-classes", class_mask(comparison.class_map, candidate.color)),
        }
        if comparison.depth is not None:
            shape = reference.color.shape[:2]
            outcome["images"]["depth"] = write(f"{name}-depth", depth_error_image(comparison.depth.error_map, shape))
        result["references"][name] = outcome
    result["passed"] = all(o.get("passed", False) for o in result["references"].values())
    return result


def run(options: RunOptions, on_result: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """Cross-check every scene; results come back in the order of `options.scene_paths`."""
    results: dict[Path, dict[str, Any]] = {}
    if options.jobs <= 1 or len(options.scene_paths) <= 1:
        _init_worker(options)
        # Fail early, with the platform's message, when no GL context can start.
        for name in options.references:
            _worker.reference(name)  # type: ignore[union-attr]
        for path in options.scene_paths:
            results[path] = process_scene(path)
            if on_result:
                on_result(results[path])
    else:
        context = multiprocessing.get_context("spawn")  # a GL context must not be inherited through fork
        with ProcessPoolExecutor(
            options.jobs, mp_context=context, initializer=_init_worker, initargs=(options,)
        ) as pool:
            futures = {pool.submit(process_scene, path): path for path in options.scene_paths}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                if on_result:
                    on_result(results[futures[future]])
    return [results[p] for p in options.scene_paths]


__all__ = ["REFERENCES", "GLUnavailableError", "RunOptions", "process_scene", "run"]
