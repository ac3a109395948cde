"""What a cross-check run finds, as dataclasses: a result per scene, an outcome per reference. They become JSON
(results.json), HTML and JUnit only at the edges, through `to_json`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from crosscheck.knobs import RenderKnobs

if TYPE_CHECKING:
    from pathlib import Path

    from scenes.model import Scene


@dataclass(frozen=True)
class ToleranceSummary:
    """The tolerance model a scene was judged by, as the report shows it."""

    model: str
    lsb: int
    reason: str
    depth: float | None  # the relative depth tolerance; None for a scene without depth

    def to_json(self) -> dict[str, Any]:
        return {"model": self.model, "lsb": self.lsb, "reason": self.reason, "depth": self.depth}


@dataclass
class CandidateOutcome:
    """The renderer under test on one scene: its name, its timings, or the error it failed with; for an external
    program also what it printed, how it failed (`kind`), what it left at {out} and the line that reruns it."""

    name: str
    timings: dict[str, float] | None = None
    error: str | None = None
    kind: str | None = None
    stdout: str | None = None
    stderr: str | None = None
    rerun: str | None = None
    written: str | None = None
    written_size: tuple[int, int] | None = None  # (width, height) of what it wrote, when that decoded

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name}
        for key in ("error", "kind", "timings", "stdout", "stderr", "rerun", "written", "written_size"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        return out


@dataclass
class ReferenceOutcome:
    """The verdict against one reference. `metrics` holds the comparison's numbers (reports.compare's
    Comparison.metrics: differing pixels, classes, PSNR, SSIM, depth, tolerance)."""

    passed: bool
    verdict: str = ""
    skipped: str | None = None  # why the reference did not draw the scene (not a failure)
    error: str | None = None  # why nothing could be compared
    metrics: dict[str, Any] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)
    geometry_only: bool = False
    geometry_note: str | None = None
    gl: dict[str, Any] = field(default_factory=dict)
    images: dict[str, str] = field(default_factory=dict)
    geometry: dict[str, Any] | None = None  # the reference's own image against the scene's geometry

    @staticmethod
    def skipped_because(reason: str) -> ReferenceOutcome:
        return ReferenceOutcome(passed=True, skipped=reason)

    # "error": the reference could not draw the scene, or the comparison could not be made (not judged).
    status_error: bool = False

    @staticmethod
    def failed(verdict: str, error: str) -> ReferenceOutcome:
        return ReferenceOutcome(passed=False, verdict=verdict, error=error)

    @staticmethod
    def error_of(message: str) -> ReferenceOutcome:
        return ReferenceOutcome(passed=False, verdict=f"error: {message}", error=message, status_error=True)

    @property
    def status(self) -> str:
        """passed, failed, skipped (the reference does not draw the scene) or error (could not be judged)."""
        if self.status_error:
            return "error"
        if self.skipped is not None:
            return "skipped"
        return "passed" if self.passed else "failed"

    @property
    def compared(self) -> bool:
        return bool(self.metrics)

    def to_json(self) -> dict[str, Any]:
        if self.skipped is not None:
            return {"skipped": self.skipped, "passed": self.passed}
        if not self.compared:
            out: dict[str, Any] = {"passed": self.passed, "verdict": self.verdict, "error": self.error}
            if self.images:  # the reference's picture beside a failed candidate, or a broken reference's
                out.update(images=self.images, gl=self.gl)
            if self.geometry is not None:
                out["geometry"] = self.geometry
            return out | ({"status": "error"} if self.status_error else {})
        out = dict(self.metrics)
        out.update(passed=self.passed, verdict=self.verdict, timings=self.timings, geometry_only=self.geometry_only)
        if self.geometry_only:
            out["geometry_note"] = self.geometry_note or ""
        out.update(gl=self.gl, images=self.images, geometry=self.geometry)
        return out


@dataclass
class SceneResult:
    """One scene cross-checked: what it is, how it was judged, and the outcome against each reference."""

    id: str
    name: str
    stage: str
    description: str
    path: str
    size: tuple[int, int]
    primitives: int
    tolerance: ToleranceSummary
    interpolator: str
    texture: dict[str, Any] | None
    candidate: CandidateOutcome
    knobs: RenderKnobs
    stem: str
    references: dict[str, ReferenceOutcome] = field(default_factory=dict)
    images: dict[str, str] = field(default_factory=dict)
    error: str | None = None  # the scene could not be judged at all (it no longer loads, the harness failed)
    geometry: dict[str, Any] | None = None  # the candidate's image against the scene's geometry (GeometryVerdict)
    diagnoses: list[dict[str, Any]] = field(default_factory=list)  # for a failed scene (reports.diagnose)
    seconds: float = 0.0  # wall time judging this candidate on this scene (the shards' cost measure)
    pixels: str | None = None  # the pixel sidecar the worker wrote beside the images (reports.html), if any

    @staticmethod
    def unloadable(
        path: Path, message: str, scene: Scene | None = None, scene_id: str | None = None, candidate: str = "candidate"
    ) -> SceneResult:
        """A scene that could not be cross-checked: its verdict is the error."""
        stage = scene.stage if scene is not None else path.parent.name
        if scene_id is None:
            scene_id = scene.id if scene is not None else f"{stage}/{path.stem}"
        return SceneResult(
            id=scene_id,
            name=scene.name if scene is not None else path.stem,
            stage=stage,
            description=scene.description if scene is not None else "",
            path=str(path),
            size=scene.size if scene is not None else (0, 0),
            primitives=scene.primitive_count if scene is not None else 0,
            tolerance=ToleranceSummary("none", 0, "not judged", None),
            interpolator=scene.interpolator if scene is not None else "linear",
            texture=None,
            candidate=CandidateOutcome(candidate),
            knobs=RenderKnobs(),
            stem=scene_id.replace("/", "-"),
            error=message,
        )

    @property
    def geometry_passed(self) -> bool:
        return self.geometry is None or bool(self.geometry["passed"])

    @property
    def passed(self) -> bool:
        references = all(o.passed for o in self.references.values())
        return self.error is None and self.candidate.error is None and self.geometry_passed and references

    @property
    def status(self) -> str:
        """error when the scene or a reference could not be judged, else failed or passed."""
        if self.error is not None or any(o.status == "error" for o in self.references.values()):
            return "error"
        return "passed" if self.passed else "failed"

    def to_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "stage": self.stage,
            "description": self.description,
            "path": self.path,
            "size": list(self.size),
            "primitives": self.primitives,
            "tolerance": self.tolerance.to_json(),
            "interpolator": self.interpolator,
            "texture": self.texture,
            "candidate": self.candidate.to_json(),
            "knobs": self.knobs.as_dict(),
            "geometry": self.geometry,
            "diagnoses": self.diagnoses,
            "references": {name: o.to_json() for name, o in self.references.items()},
            "images": self.images,
            "stem": self.stem,
            "seconds": self.seconds,
            **({"pixels": self.pixels} if self.pixels is not None else {}),
            "passed": self.passed,
            "status": self.status,
            **({"error": self.error} if self.error is not None else {}),
        }
