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

from cpu_renderer.io import save_image
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers import REFERENCES, Renderer, RendererConfig, create_renderer
from crosscheck.results import CandidateOutcome, ReferenceOutcome, SceneResult, ToleranceSummary
from reference.context import GLUnavailableError
from reports.compare import SILHOUETTE_TOLERANCE, Primitives, compare, silhouettes
from reports.images import class_mask, depth_error_image, heat_map, ssim_image
from reports.tolerance import DEPTH_RELATIVE_TOLERANCE, ORACLE_TOLERANCE, tolerance_for
from scenes.loader import load_scene
from scenes.model import Scene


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

    @property
    def renderer_config(self) -> RendererConfig:
        return RendererConfig(self.platform, self.candidate, self.candidate_timeout)


@dataclass
class _Worker:
    """Per-process renderers, created once from the registry and reused for every scene the process draws."""

    options: RunOptions
    renderers: dict[str, Renderer] = field(default_factory=dict)

    def renderer(self, name: str) -> Renderer:
        if name not in self.renderers:
            self.renderers[name] = create_renderer(name, self.options.renderer_config)
        return self.renderers[name]

    @property
    def candidate(self) -> Renderer:
        return self.renderer("cpu" if self.options.candidate is None else "candidate")


_worker: _Worker | None = None


def _init_worker(options: RunOptions) -> None:
    global _worker
    os.environ["PYOPENGL_PLATFORM"] = options.platform  # before pyrender imports PyOpenGL
    _worker = _Worker(options)


def _texture_summary(scene: Scene) -> dict[str, Any]:
    from scenes.textures import texture_pixels

    assert scene.texture is not None
    height, width = texture_pixels(scene.texture).shape[:2]
    return {"source": scene.texture.source, "size": [width, height], "filter": scene.texture.filter,
            "wrap": scene.texture.wrap}  # fmt: skip


def process_scene(path: Path) -> SceneResult:
    """Render one scene on every side, compare, write its images."""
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
    oracle_judged = _worker.renderer("oracle").supports(scene).drawn
    shown = ORACLE_TOLERANCE if oracle_judged else tolerance
    candidate_renderer = _worker.candidate
    candidate_name = "cpu_renderer" if options.candidate is None else "candidate"
    result = SceneResult(
        id=scene.id,
        name=scene.name,
        stage=scene.stage,
        description=scene.description,
        path=str(path),
        size=scene.size,
        primitives=scene.primitive_count,
        tolerance=ToleranceSummary(
            shown.model, shown.lsb, shown.reason, depth_tolerance if scene.needs_depth else None
        ),
        interpolator=scene.interpolator,
        texture=None if scene.texture is None else _texture_summary(scene),
        candidate=CandidateOutcome(candidate_name),
        knobs=options.knobs,
        stem=stem,
    )
    try:
        candidate = candidate_renderer.render(scene, knobs=options.knobs)
    except Exception as error:  # a failing candidate is a failed verdict, not a crashed run
        result.candidate.error = f"{type(error).__name__}: {error}"
        result.references = {
            name: ReferenceOutcome.failed(f"{candidate_name} failed: {error}", str(error))
            for name in options.references
        }
        return result
    result.candidate.timings = candidate.timings
    result.images["candidate"] = write(candidate_name, candidate.color)
    primitives = Primitives.from_scene(scene, options.knobs)

    # Variants GL cannot draw (the lab's step) are judged against the numpy oracle, exactly; GL says why not.
    references = options.references
    if oracle_judged and "oracle" not in references:
        references = (*references, "oracle")
    for name in references:
        renderer = _worker.renderer(name)
        support = renderer.supports(scene)
        if not support.drawn:
            result.references[name] = ReferenceOutcome.skipped_because(support.reason)
            continue
        reference = renderer.render(scene, knobs=options.knobs)
        geometry_only = support.geometry_only
        if geometry_only:
            shapes = silhouettes(candidate, reference)
            comparison = compare(*shapes, name, scene, SILHOUETTE_TOLERANCE, primitives, math.inf)
        elif name == "oracle":
            comparison = compare(candidate, reference, name, scene, ORACLE_TOLERANCE, primitives)
        else:
            comparison = compare(candidate, reference, name, scene, tolerance, primitives)
        outcome = ReferenceOutcome(
            passed=comparison.passed,
            verdict=comparison.verdict_reason,
            metrics=comparison.metrics(),
            timings=reference.timings,
            geometry_only=geometry_only,
            geometry_note=support.reason if geometry_only else None,
            gl=renderer.info.as_dict(),
        )
        outcome.images = {
            "reference": write(name, reference.color),
            "diff": write(f"{name}-diff", heat_map(comparison.diff)),
            "ssim": write(f"{name}-ssim", ssim_image(comparison.ssim_map, reference.color.shape[:2])),
            "classes": write(f"{name}-classes", class_mask(comparison.class_map, candidate.color)),
        }
        if comparison.depth is not None:
            shape = reference.color.shape[:2]
            outcome.images["depth"] = write(f"{name}-depth", depth_error_image(comparison.depth.error_map, shape))
        result.references[name] = outcome
    return result


def run(options: RunOptions, on_result: Callable[[SceneResult], None] | None = None) -> list[SceneResult]:
    """Cross-check every scene; results come back in the order of `options.scene_paths`."""
    results: dict[Path, SceneResult] = {}
    if options.jobs <= 1 or len(options.scene_paths) <= 1:
        _init_worker(options)
        # Fail early, with the platform's message, when no GL context can start.
        for name in options.references:
            _worker.renderer(name)  # type: ignore[union-attr]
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
