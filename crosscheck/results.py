"""What a cross-check run finds, as dataclasses: a result per scene, an outcome per reference. They become JSON
(results.json), HTML and JUnit only at the edges, through `to_json`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from crosscheck.knobs import RenderKnobs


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
    """The renderer under test on one scene: its name, its timings, or the error it failed with."""

    name: str
    timings: dict[str, float] | None = None
    error: str | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name}
        if self.error is not None:
            out["error"] = self.error
        if self.timings is not None:
            out["timings"] = self.timings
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

    @staticmethod
    def skipped_because(reason: str) -> ReferenceOutcome:
        return ReferenceOutcome(passed=True, skipped=reason)

    @staticmethod
    def failed(verdict: str, error: str) -> ReferenceOutcome:
        return ReferenceOutcome(passed=False, verdict=verdict, error=error)

    @property
    def compared(self) -> bool:
        return bool(self.metrics)

    def to_json(self) -> dict[str, Any]:
        if self.skipped is not None:
            return {"skipped": self.skipped, "passed": self.passed}
        if not self.compared:
            return {"passed": self.passed, "verdict": self.verdict, "error": self.error}
        out = dict(self.metrics)
        out.update(passed=self.passed, verdict=self.verdict, timings=self.timings, geometry_only=self.geometry_only)
        if self.geometry_only:
            out["geometry_note"] = self.geometry_note or ""
        out.update(gl=self.gl, images=self.images)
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

    @property
    def passed(self) -> bool:
        return self.candidate.error is None and all(o.passed for o in self.references.values())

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
            "references": {name: o.to_json() for name, o in self.references.items()},
            "images": self.images,
            "stem": self.stem,
            "passed": self.passed,
        }
