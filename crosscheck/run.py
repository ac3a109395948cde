"""The cross-check: each scene drawn by the candidate and by each OpenGL reference, compared and reported."""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import math
import multiprocessing
import multiprocessing.util
import os
import signal
import sys
import time
import zipfile
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from crosscheck import interrupts
from crosscheck.frame import Frame
from crosscheck.hypotheses import hypotheses
from crosscheck.knobs import MODES, RenderKnobs
from crosscheck.renderers import REFERENCES, Renderer, RendererConfig, create_renderer
from crosscheck.results import CandidateOutcome, ReferenceOutcome, SceneResult, ToleranceSummary
from reference.context import GLUnavailableError
from reference.vertex_check import VertexCheck, compare_clip
from reports.compare import SILHOUETTE_TOLERANCE, Primitives, compare, silhouettes
from reports.diagnose import Evidence as DiagnosisEvidence
from reports.diagnose import diagnose
from reports.geometry_judge import (
    GeometryVerdict,
    Problem,
    judge_geometry,
    judge_geometry_any,
    judge_lab_lines,
    oracle_for,
    snap_for,
)
from reports.geometry_oracle import GeometryOracle
from reports.html import IDS_SUFFIX, write_pixel_sidecar
from reports.images import class_mask, depth_error_image, heat_map, save_png, ssim_image
from reports.reductions import channel_max
from reports.tolerance import DEPTH_RELATIVE_TOLERANCE, HALFSPACE_DEPTH_TOLERANCE, ORACLE_TOLERANCE, tolerance_for
from scenes.geometry import scene_geometry
from scenes.loader import load_scene, scene_ids
from scenes.model import Scene, Tolerance

MESSAGE_LIMIT = 600  # characters of an error kept in a verdict


@dataclass(frozen=True)
class RunOptions:
    scene_paths: tuple[Path, ...]
    out_dir: Path
    references: tuple[str, ...] = REFERENCES
    platform: str = "egl"
    jobs: int = 1
    candidate: str | None = None  # an external command template, or None for the built-in cpu_renderer
    # A class: (name, command template) per candidate, each judged on every scene (the references drawn once).
    candidates: tuple[tuple[str, str], ...] = ()
    candidate_timeout: float = 60.0
    knobs: RenderKnobs = field(default_factory=RenderKnobs)  # the CPU renderer's; the references follow
    deadline: float | None = None  # time.monotonic() by which every candidate must have finished (--time-limit)
    scene_ids: tuple[str, ...] = ()  # one per scene path, unique (scenes.loader.scene_ids); () to derive them
    threads: int = 1  # the CPU renderer's threads per draw (0: every core); --jobs runs scenes in parallel

    @property
    def renderer_config(self) -> RendererConfig:
        return RendererConfig(
            self.platform,
            self.candidate,
            self.candidate_timeout,
            deadline=self.deadline,
            keep_dir=self.out_dir / "candidates",
            threads=self.threads,
        )

    @property
    def candidate_specs(self) -> tuple[tuple[str, str], ...]:
        """Every external candidate as (name, template); () for the built-in cpu_renderer."""
        if self.candidates:
            return self.candidates
        return (("candidate", self.candidate),) if self.candidate is not None else ()

    @property
    def external(self) -> bool:
        return bool(self.candidate_specs)


@dataclass
class _Worker:
    """Per-process renderers, created once from the registry and reused for every scene the process draws."""

    options: RunOptions
    renderers: dict[str, Renderer] = field(default_factory=dict)
    # The current scene's reference frames: drawn once, judged against every candidate of a class.
    frames: dict[str, Frame] = field(default_factory=dict)
    # What the current scene's files hold, by path relative to out_dir (images, side buffers): the pixel sidecar
    # is made from them without reading the files back.
    written: dict[str, Any] = field(default_factory=dict)

    def renderer(self, name: str) -> Renderer:
        if name not in self.renderers:
            self.renderers[name] = create_renderer(name, self.options.renderer_config)
        return self.renderers[name]

    def candidate_renderer(self, spec: tuple[str, str] | None) -> Renderer:
        """The built-in cpu_renderer for None, else the named external candidate."""
        if spec is None:
            return self.renderer("cpu")
        key = f"candidate:{spec[0]}"
        if key not in self.renderers:
            config = dataclasses.replace(self.options.renderer_config, candidate=spec[1], candidate_name=spec[0])
            self.renderers[key] = create_renderer("candidate", config)
        return self.renderers[key]

    def frame(self, name: str, scene: Scene) -> Frame:
        """Reference `name`'s frame of the current scene, drawn on first use."""
        if name not in self.frames:
            self.frames[name] = self.renderer(name).render(scene, knobs=self.options.knobs)
        return self.frames[name]

    def release(self) -> None:
        """Free every renderer's GL objects and contexts (pyrender's would otherwise be torn down noisily at
        interpreter exit)."""
        # Newest first: pyrender (created after moderngl) cannot delete its programs once moderngl's context is
        # gone, and the best effort at the end: pyrender cannot delete a shader program that failed to link.
        for renderer in reversed(list(self.renderers.values())):
            with contextlib.suppress(Exception):
                renderer.release()
        self.renderers.clear()


_worker: _Worker | None = None


def _init_worker(options: RunOptions) -> None:
    global _worker
    os.environ["PYOPENGL_PLATFORM"] = options.platform  # before pyrender imports PyOpenGL
    _worker = _Worker(options)
    if multiprocessing.parent_process() is not None:  # a pool worker: release when the process ends
        multiprocessing.util.Finalize(None, _worker.release, exitpriority=10)
        # Then out at once: the interpreter's own teardown of pyrender, trimesh, scipy and the GL modules (about
        # half a second a worker) frees nothing the system would not.
        multiprocessing.util.Finalize(None, _exit_now, exitpriority=0)


def _exit_now() -> None:
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    os._exit(0)


def _texture_summary(scene: Scene) -> dict[str, Any]:
    from scenes.textures import texture_pixels

    assert scene.texture is not None
    height, width = texture_pixels(scene.texture).shape[:2]
    return {"source": scene.texture.source, "size": [width, height], "filter": scene.texture.filter,
            "wrap": scene.texture.wrap}  # fmt: skip


def process_scene(path: Path, scene_id: str | None = None) -> list[SceneResult]:
    """Render one scene on every side, compare, write its images: one result per candidate (the built-in
    cpu_renderer, or each external one of a class, in order). Whatever goes wrong becomes the scene's verdict: a
    reference that raises is an "error" for that reference (the scene could not be judged), a candidate that
    fails is a failed verdict; the run goes on."""
    assert _worker is not None, "process_scene runs in an initialised worker"
    specs: list[tuple[str, str] | None] = list(_worker.options.candidate_specs) or [None]
    names = [_candidate_name(spec) for spec in specs]
    try:
        scene = load_scene(path)
    except Exception as error:  # validated before the run; a file changed under it, or unreadable since
        return [SceneResult.unloadable(path, _describe(error), scene_id=scene_id, candidate=n) for n in names]
    if scene_id is not None:
        scene = dataclasses.replace(scene, scene_id=scene_id)
    try:
        if scene.is_3d:
            scene_geometry(scene)  # the harness's own reading of the scene's meshes: bad input is no verdict
    except Exception as error:
        return [SceneResult.unloadable(path, _describe(error), scene, candidate=n) for n in names]
    _worker.frames.clear()
    _worker.written.clear()
    results = []
    try:
        for spec, name in zip(specs, names, strict=True):
            started = time.perf_counter()  # the first candidate's time includes drawing the references
            try:
                result = _process_scene(path, scene, spec)
            except Exception as error:  # a bug of the harness on this scene: reported, and the run goes on
                result = SceneResult.unloadable(path, f"{scene.id}: {_describe(error)}", scene, candidate=name)
            result.seconds = time.perf_counter() - started
            # The hover data beside the images, here in the worker (in parallel) rather than by the report.
            with contextlib.suppress(Exception):  # the report writes it then, or leaves it out
                result.pixels = write_pixel_sidecar(result.to_json(), _worker.options.out_dir, _worker.written)
            results.append(result)
    finally:
        _worker.frames.clear()
        _worker.written.clear()
    return results


def _candidate_name(spec: tuple[str, str] | None) -> str:
    return "cpu_renderer" if spec is None else spec[0]


def _describe(error: BaseException) -> str:
    """The error in one line: bad input's messages name their file and field already; anything else says what
    it is."""
    text = str(error) if isinstance(error, (ValueError, OSError)) and str(error) else f"{type(error).__name__}: {error}"
    # A shader compiler's log can run to pages: the verdict keeps its start.
    return (
        text
        if len(text) <= MESSAGE_LIMIT
        else text[:MESSAGE_LIMIT] + f" … [{len(text) - MESSAGE_LIMIT} more characters]"
    )


def _process_scene(path: Path, scene: Scene, spec: tuple[str, str] | None = None) -> SceneResult:
    """One candidate (`spec`: None for the built-in cpu_renderer) on one scene."""
    assert _worker is not None
    options = _worker.options
    stem = scene.id.replace("/", "-")
    # img/<id>-<what>.png: the id's folders (stage, and the path of a file outside the library) keep names unique;
    # a class's candidates each under img/by-candidate/<name>/. (A scene without a file is named after its name:
    # no component of that may leave img/.)
    parts = [part for part in scene.id.split("/") if part not in ("", ".", "..")] or ["scene"]
    if len(options.candidate_specs) > 1 and spec is not None:
        parts = ["by-candidate", spec[0], *parts]
    image_base = options.out_dir.joinpath("img", *parts)
    image_base.parent.mkdir(parents=True, exist_ok=True)

    def write(suffix: str, pixels: Any) -> str:
        file = image_base.parent / f"{image_base.name}-{suffix}.png"
        save_png(pixels, file)
        relative = str(file.relative_to(options.out_dir))
        _worker.written[relative] = pixels
        return relative

    tolerance = tolerance_for(scene, options.knobs)
    depth_tolerance = DEPTH_RELATIVE_TOLERANCE if tolerance.depth is None else tolerance.depth
    # A variant without a GL equivalent (what the oracle draws) is judged by the oracle: the scene states its
    # tolerance.
    oracle_judged = _worker.renderer("oracle").supports(scene).drawn
    shown = ORACLE_TOLERANCE if oracle_judged else tolerance
    candidate_renderer = _worker.candidate_renderer(spec)
    candidate_name = _candidate_name(spec)
    external = spec is not None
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
        result.candidate.error = str(error) if type(error).__name__ == "CandidateError" else _describe(error)
        _record_candidate_failure(result, error, write)
        for name in options.references:
            outcome = ReferenceOutcome.failed(f"{candidate_name} failed: {error}", str(error))
            with contextlib.suppress(Exception):  # the reference's picture, to show what was expected
                renderer = _worker.renderer(name)
                if renderer.supports(scene).drawn:
                    outcome.images["reference"] = write(name, _worker.frame(name, scene).color)
                    outcome.gl = renderer.info.as_dict()
            result.references[name] = outcome
        return result
    result.candidate.timings = candidate.timings
    last_run = getattr(candidate_renderer, "last_run", None)
    if last_run is not None:  # an external program: what it printed, and how to run it alone
        result.candidate.stdout, result.candidate.stderr = last_run.stdout, last_run.stderr
        result.candidate.rerun = last_run.rerun
    result.images["candidate"] = write(candidate_name, candidate.color)
    _write_side_buffers(options.out_dir / result.images["candidate"], candidate)
    primitives = Primitives.from_scene(scene, options.knobs)
    # The candidate against the geometry first: an external program may snap its vertices as the lab does or
    # keep GL's exact ones (either is legal); the CPU renderer by its own mode's.
    mode_oracle = oracle_for(scene, snap_for(options.knobs.raster))
    oracles = [oracle_for(scene, "lab"), oracle_for(scene, "none")] if external else [mode_oracle]
    geometry = judge_geometry_any(scene, oracles, candidate)
    result.geometry = geometry.to_json()
    # A legal tie rule followed consistently (a crack is the geometry's own failure, judged there).
    ties_legal = geometry.tie_rule in ("gl", "d3d", "none") and not any(p.kind == "shift" for p in geometry.problems)

    # Variants GL cannot draw (the lab's step) are judged against the numpy oracle, exactly; GL says why not.
    references = options.references
    if oracle_judged and "oracle" not in references:
        references = (*references, "oracle")
    pictures: dict[str, Frame] = {}
    for name in references:
        try:
            result.references[name], picture = _judge_against(
                name, scene, candidate, primitives, write, ties_legal, external
            )
            if picture is not None:
                pictures[name] = picture
        except Exception as error:  # the reference could not draw or be compared: not judged
            result.references[name] = ReferenceOutcome.error_of(f"{name}: {_describe(error)}")
    if candidate.primitive_id is None and pictures:
        # A candidate reports no ids: where it shows the background colour and so does the reference, it may
        # have drawn a primitive of that colour (a black texel, an unlit face): those pixels are no cracks.
        reference = next(iter(pictures.values()))
        background = np.array(scene.background, np.int16)
        plain = np.all(candidate.color == background.astype(np.uint8), axis=2)
        plain_too = channel_max(np.abs(reference.color.astype(np.int16) - background)) <= max(tolerance.lsb, 2)
        if scene.texture is not None or scene.programmable is not None:
            # ... or within a pixel of it where a texel or band border may lie one pixel off (those models):
            # a border on the surface (a plain pixel the geometry covers), not the background beyond its
            # silhouette, whose neighbours a half-pixel shift leaves undrawn.
            on_surface = np.logical_or.reduce([(o.inside_count > 0) | (o.tie_count > 0) for o in oracles])
            padded = np.pad(plain_too & on_surface, 1)
            height, width = plain_too.shape
            plain_too = np.logical_or.reduce(
                [padded[dy : dy + height, dx : dx + width] for dy in range(3) for dx in range(3)]
            )
        geometry = judge_geometry_any(scene, oracles, candidate, background_ambiguous=plain & plain_too)
        result.geometry = geometry.to_json()
    if not external:
        # This project's renderer draws the lab's Bresenham lines in every mode: its lines are judged by the
        # lab's rule as a candidate's are against the lab (GL's diamond-exit rule would excuse a lost endpoint).
        lines = _lab_lines(scene, candidate)
        if lines:
            geometry = dataclasses.replace(geometry, passed=False, problems=[*geometry.problems, *lines])
            result.geometry = geometry.to_json()
    if not result.passed:
        result.diagnoses = _diagnoses(scene, candidate, pictures, geometry, mode_oracle, tolerance.lsb)
    return result


def _diagnoses(
    scene: Scene,
    candidate: Frame,
    pictures: dict[str, Frame],
    geometry: GeometryVerdict,
    oracle: GeometryOracle,
    lsb: int,
) -> list[dict[str, Any]]:
    """What the evidence says the mistake is, against the first reference that judges colours (moderngl, else
    the lab); "no diagnosis" is an empty list."""
    assert _worker is not None
    reference = next((pictures[n] for n in ("moderngl", "lab", "oracle") if n in pictures), None)
    if reference is None:
        return []
    lines = _lab_lines(scene, candidate)
    evidence = DiagnosisEvidence(
        scene, candidate, reference, lsb, oracle, geometry, lines, hypotheses(scene, _worker.options.knobs)
    )
    return [d.to_json() for d in diagnose(evidence)]


def _lab_lines(scene: Scene, frame: Frame) -> list[Problem]:
    """The lab's rule for the scene's segments; a scene without segments needs no lab oracle (a 3D scene judged
    in the half-space modes would otherwise compute one for nothing)."""
    if not scene.lines and not scene.lines_3d:
        return []
    return judge_lab_lines(scene, oracle_for(scene, "lab"), frame)


def _vertex_stage(name: str, scene: Scene, renderer: Renderer, external: bool) -> VertexCheck | None:
    """In the half-space modes GL is handed the CPU's clip coordinates, so the vertex stage is checked on its
    own: the CPU's against GL's own transform of the same world positions."""
    assert _worker is not None
    options = _worker.options
    if name != "moderngl" or external or options.knobs.raster != "halfspace" or not scene.is_3d:
        return None
    transform = getattr(renderer, "vertex_clip_coordinates", None)
    if transform is None:
        return None
    from crosscheck.renderers.cpu import clip_coordinates

    positions = scene_geometry(scene).positions
    return compare_clip(clip_coordinates(scene, options.knobs, positions), transform(scene, positions))


def judging_tolerance(scene: Scene, options: RunOptions, renderer: Renderer, external: bool | None = None) -> Tolerance:
    """The model a comparison is judged by. `gl-exact` (the coverage model) is exact for llvmpipe's rasterizer
    and this project's renderer, which reproduces it; an external candidate, or a GL driver with another
    rasterizer (softpipe, a GPU's), is judged by its stage's conformance model (edge pixels and ties excused,
    the tie rule measured on the driver at start, reference.profile)."""
    if not (options.external if external is None else external) and _rasterizer(renderer) in (None, "llvmpipe"):
        return tolerance_for(scene, options.knobs)
    conformance = tolerance_for(scene, None)
    if options.knobs.raster == "halfspace" and conformance.depth is None:
        # The half-space modes' depth: planes evaluated from unsnapped float positions (HALFSPACE_DEPTH_TOLERANCE).
        conformance = dataclasses.replace(conformance, depth=HALFSPACE_DEPTH_TOLERANCE)
    return conformance


def _rasterizer(renderer: Renderer) -> str | None:
    """Whose rasterizer a GL reference draws with: its measured profile's, else told by its GL_RENDERER (pyrender
    measures none; zink over lavapipe is llvmpipe's); None for a renderer that is not GL."""
    info = renderer.info.as_dict()
    profile = info.get("profile") or {}
    if profile.get("rasterizer"):
        return str(profile["rasterizer"])
    name = str(info.get("renderer", ""))
    if not info.get("version"):
        return None
    return "llvmpipe" if "llvmpipe" in name or "lavapipe" in name else name.split(" ")[0] or None


def _record_candidate_failure(result: SceneResult, error: Exception, write: Callable[[str, Any], str]) -> None:
    """What a failed external candidate printed and wrote, and how to rerun it, for the scene's page."""
    from crosscheck.candidate import CandidateError

    if not isinstance(error, CandidateError):
        return
    outcome = result.candidate
    outcome.kind, outcome.stdout, outcome.stderr = error.kind, error.stdout, error.stderr
    outcome.rerun, outcome.written = error.rerun, error.written
    if error.written_pixels is not None:
        result.images["candidate_written"] = write("candidate-written", error.written_pixels)
        height, width = error.written_pixels.shape[:2]
        outcome.written_size = (width, height)


def _judge_against(
    name: str,
    scene: Scene,
    candidate: Frame,
    primitives: Primitives,
    write: Callable[[str, Any], str],
    ties_legal: bool,
    external: bool,
) -> tuple[ReferenceOutcome, Frame | None]:
    """Draw the scene with reference `name`, judge its image against the geometry (a broken reference judges
    nothing: an error), then the candidate's frame against it."""
    assert _worker is not None
    options = _worker.options
    renderer = _worker.renderer(name)
    tolerance = judging_tolerance(scene, options, renderer, external)
    support = renderer.supports(scene)
    if not support.drawn:
        return ReferenceOutcome.skipped_because(support.reason), None
    if name == "lab" and external and scene.is_3d and options.knobs != MODES["lab"]:
        # The lab's 3D pipeline interpolates in screen space with its own depth: another model than the mode
        # GL is asked for, so a renderer correct for that mode could not pass both. Its segments are the lab's
        # Bresenham lines in every mode, though, and GL's diamond-exit rule would excuse a lost endpoint.
        reason = f"the lab's 3D pipeline is not the mode judged ({options.knobs.label()}): GL judges this scene"
        lines = _lab_lines(scene, candidate)
        if lines:
            verdict = "the lab's rules: " + "; ".join(p.message for p in lines) + f" ({reason}, but for its lines)"
            return ReferenceOutcome(passed=False, verdict=verdict), None
        return ReferenceOutcome.skipped_because(reason), None
    reference = _worker.frame(name, scene)
    # GL's own vertices: snapped to the lab's pixels by the moderngl reference in the lab's mode, exact otherwise
    # (the half-space modes, and pyrender always).
    snap = "lab" if name == "lab" else snap_for(options.knobs.raster) if name in ("moderngl", "oracle") else "none"
    # pyrender places its vertices by its own camera, unsnapped: its edges may lie half a pixel's diagonal off.
    slack = math.sqrt(0.5) if name == "pyrender" and scene.is_3d else 0.0
    reference_geometry = judge_geometry(scene, oracle_for(scene, snap), reference, slack=slack)
    vertex = _vertex_stage(name, scene, renderer, external)
    if not reference_geometry.passed:
        if vertex is not None and not vertex.passed:
            # GL drew the CPU's clip coordinates (the half-space modes hand them over), and those are wrong: the
            # picture is off the scene's geometry because of the candidate, not of GL.
            outcome = ReferenceOutcome(
                passed=False,
                verdict=f"vertex stage: the CPU's clip coordinates are {vertex.max_ulps:.0f} float32 ulps from "
                f"GL's own (allowed {vertex.tolerance}); GL, drawing them, is off the scene's geometry "
                f"({reference_geometry.summary})",
            )
            outcome.metrics["vertex_stage"] = vertex.to_json()
        else:
            outcome = ReferenceOutcome.error_of(f"{name} is a broken reference here: {reference_geometry.summary}")
        outcome.images = {"reference": write(name, reference.color)}
        outcome.gl = renderer.info.as_dict()
        outcome.geometry = reference_geometry.to_json()
        return outcome, None
    geometry_only = support.geometry_only
    oracle = oracle_for(scene, snap_for(options.knobs.raster))
    if geometry_only:
        shapes = silhouettes(candidate, reference, scene.background)
        comparison = compare(
            *shapes, name, scene, SILHOUETTE_TOLERANCE, primitives, math.inf, oracle=oracle, ties_legal=ties_legal
        )
    elif name == "oracle":
        comparison = compare(candidate, reference, name, scene, ORACLE_TOLERANCE, primitives)
    else:
        comparison = compare(
            candidate,
            reference,
            name,
            scene,
            tolerance,
            primitives,
            oracle=oracle,
            ties_legal=ties_legal,
            sample_position_free=_rasterizer(renderer) not in (None, "llvmpipe"),
        )
    passed, verdict = comparison.passed, comparison.verdict_reason
    if vertex is not None and not vertex.passed:
        passed = False
        verdict = (
            f"vertex stage: the CPU's clip coordinates are {vertex.max_ulps:.0f} float32 ulps from GL's own "
            f"(allowed {vertex.tolerance}); {verdict}"
        )
    rasterizer = _rasterizer(renderer)
    if rasterizer not in (None, "llvmpipe"):  # say which profile judged it
        verdict += f"; {rasterizer}'s rasterizer: judged by the stage's conformance model"
    if name == "lab":  # the lab's own rules, where it leaves no freedom: its lines are Bresenham lines
        lines = _lab_lines(scene, candidate)
        if lines:
            passed = False
            verdict = "the lab's rules: " + "; ".join(p.message for p in lines) + f"; {verdict}"
    outcome = ReferenceOutcome(
        passed=passed,
        verdict=verdict,
        metrics=comparison.metrics(),
        timings=reference.timings,
        geometry_only=geometry_only,
        geometry_note=support.reason if geometry_only else None,
        gl=renderer.info.as_dict(),
        geometry=reference_geometry.to_json(),
    )
    if vertex is not None:
        outcome.metrics["vertex_stage"] = vertex.to_json()
    reference_image = write(name, reference.color)
    _write_side_buffers(options.out_dir / reference_image, reference)
    outcome.images = {
        "reference": reference_image,
        "diff": write(f"{name}-diff", heat_map(comparison.diff)),
        "ssim": write(f"{name}-ssim", ssim_image(comparison.ssim_map, reference.color.shape[:2])),
        "classes": write(f"{name}-classes", class_mask(comparison.class_map, candidate.color)),
    }
    if comparison.depth is not None:
        shape = reference.color.shape[:2]
        outcome.images["depth"] = write(f"{name}-depth", depth_error_image(comparison.depth.error_map, shape))
    return outcome, None if geometry_only else reference


def _write_side_buffers(image: Path, frame: Frame) -> None:
    """The frame's primitive ids and depth beside its image (`<image>.ids.npz`, reports.html), for the pages'
    pixel tooltips; nothing for a frame that has neither (an external candidate)."""
    arrays = {
        name: array
        for name, array in (("primitive_id", frame.primitive_id), ("depth", frame.depth))
        if array is not None
    }
    if arrays:
        if _worker is not None:
            _worker.written[str(image.relative_to(_worker.options.out_dir)) + IDS_SUFFIX] = arrays
        # np.savez_compressed's archive, at zlib level 1 (it has no level: 6, twice the time for ~10 % less).
        with zipfile.ZipFile(image.with_name(image.name + IDS_SUFFIX), "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
            for name, array in arrays.items():
                with z.open(f"{name}.npy", "w") as member:
                    np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)


def _start(name: str) -> Renderer:
    """Create reference `name` in this process; one that cannot start ends the run as GL being unavailable."""
    assert _worker is not None
    try:
        return _worker.renderer(name)
    except GLUnavailableError:
        raise
    except Exception as error:  # e.g. its shaders do not compile on this implementation
        raise GLUnavailableError(f"{name} cannot start on {_worker.options.platform}: {_describe(error)}") from error


def _scene_ids(options: RunOptions) -> tuple[str, ...]:
    if options.scene_ids:
        assert len(options.scene_ids) == len(options.scene_paths)
        return options.scene_ids
    stages = []
    for path in options.scene_paths:
        try:
            stages.append(load_scene(path).stage)
        except Exception:  # judged as an error by process_scene; its folder names its stage
            stages.append(path.parent.name)
    return tuple(scene_ids(options.scene_paths, stages))


def run(options: RunOptions, on_result: Callable[[list[SceneResult]], None] | None = None) -> list[SceneResult]:
    """Cross-check every scene; results come back in the order of `options.scene_paths`, each scene's candidates
    in their order (`on_result` gets each scene's as it ends). An interrupt (KeyboardInterrupt) ends every worker
    process before it propagates."""
    results: dict[Path, list[SceneResult]] = {}
    ids = dict(zip(options.scene_paths, _scene_ids(options), strict=True))
    if options.jobs <= 1 or len(options.scene_paths) <= 1:
        _init_worker(options)
        assert _worker is not None
        try:
            # Fail early, with the platform's message, when no GL context can start.
            for name in options.references:
                _start(name)
            for path in options.scene_paths:
                results[path] = process_scene(path, ids[path])
                interrupts.check()  # a signal Python swallowed on the way (crosscheck.interrupts)
                if on_result:
                    on_result(results[path])
        finally:
            _worker.release()
    else:
        context = multiprocessing.get_context("spawn")  # a GL context must not be inherited through fork
        pool = ProcessPoolExecutor(options.jobs, mp_context=context, initializer=_init_pool_worker, initargs=(options,))
        try:
            # The costliest first (the CGAL meshes take most of a library run): the last scenes to finish are
            # small ones, so the workers end together.
            order = sorted(options.scene_paths, key=_estimated_cost, reverse=True)
            futures = {pool.submit(process_scene, path, ids[path]): path for path in order}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                interrupts.check()
                if on_result:
                    on_result(results[futures[future]])
        except BaseException:
            _end_pool(pool)
            raise
        # Every result is in: the workers' exit (GL contexts torn down, ~0.7 s on the library) overlaps the report
        # instead of delaying it; the interpreter joins them before it exits.
        pool.shutdown(wait=False)
    return [result for p in options.scene_paths for result in results[p]]


def _estimated_cost(path: Path) -> float:
    """crosscheck.shard's estimate of a scene's cost (pixels and triangles); 0 for a file that does not load (its
    worker reports why)."""
    from crosscheck.shard import estimated_cost

    try:
        return estimated_cost(load_scene(path))
    except Exception:  # the worker's verdict says what is wrong
        return 0.0


def _init_pool_worker(options: RunOptions) -> None:
    """A pool worker leaves interrupts to the run (which ends it) and dies with the run, even when the run is
    killed outright (SIGKILL gives it no chance to end its workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    _init_worker(options)


def _die_with_parent() -> None:
    """Linux's PR_SET_PDEATHSIG: SIGKILL when the process that started this one ends."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
        parent = multiprocessing.parent_process()
        if parent is not None and os.getppid() != parent.pid:  # the run ended before the call: nobody to serve
            os._exit(1)


def _end_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and kill the workers (a scene being drawn cannot be interrupted inside GL)."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.kill()
    for process in processes:
        with contextlib.suppress(Exception):
            process.join(timeout=5)


__all__ = ["REFERENCES", "GLUnavailableError", "RunOptions", "process_scene", "run"]
