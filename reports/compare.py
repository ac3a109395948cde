"""Per-pixel and SSIM comparison of two frames under a tolerance model: the metrics (reports.metrics), the class of
every differing pixel (reports.classify) and the verdict (reports.judge)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from reports.classify import (
    CLASS_INDEX,
    CLASSES,
    EDGE_DISTANCE,
    SILHOUETTE_EDGE_DISTANCE,
    Primitives,
    classify,
    depth_ties,
    drawn_by_flagged,
    hidden_surfaces,
    line_pixels_of,
    position_excused,
    texel_ties,
)
from reports.judge import judge
from reports.metrics import DepthComparison, compare_depth, silhouettes, ssim
from reports.reductions import channel_max
from reports.tolerance import DEPTH_RELATIVE_TOLERANCE
from scenes.model import Scene, Tolerance

if TYPE_CHECKING:
    from reports.geometry_oracle import GeometryOracle


@dataclass
class Comparison:
    """The comparison of a candidate frame (the CPU renderer) against one reference."""

    reference: str
    differing: int
    share: float
    max_error: int
    mean_error: float
    psnr: float | None  # None when identical (infinite)
    ssim: float | None  # None when the image is too small for a 3x3 window
    classes: dict[str, int]
    tolerance: Tolerance
    passed: bool
    verdict_reason: str
    diff: npt.NDArray[np.uint8] = field(repr=False)  # per-channel absolute difference [H, W, 3]
    class_map: npt.NDArray[np.int8] = field(repr=False)  # CLASS_INDEX per pixel, -1 where equal
    ssim_map: npt.NDArray[np.float64] | None = field(repr=False, default=None)
    depth: DepthComparison | None = None

    def metrics(self) -> dict[str, Any]:
        return {
            "depth": None if self.depth is None else self.depth.metrics(),
            "reference": self.reference,
            "differing_pixels": self.differing,
            "differing_share": self.share,
            "max_error": self.max_error,
            "mean_error": self.mean_error,
            "psnr_db": self.psnr,
            "ssim": self.ssim,
            "classes": dict(self.classes),
            "tolerance": {
                "model": self.tolerance.model,
                "lsb": self.tolerance.lsb,
                "reason": self.tolerance.reason,
            },
            "passed": self.passed,
            "verdict": self.verdict_reason,
        }


# pyrender on the 3D stages: its lighting is its own and it interpolates depth perspective-correctly (the true
# depth), where the lab interpolates view z in screen space; measured on the library, the two depths differ by
# up to 0.3 relative on large tilted triangles and about 1e-2 on fine meshes. So its silhouette is judged
# (coverage may differ only within a pixel of an edge), and where the two sides show different primitives
# (depth_order: the lab's screen-space z against GL's window z decides differently, e.g. where surfaces
# interpenetrate) the pixels are counted and shown but not judged; its depth difference is reported.
SILHOUETTE_TOLERANCE = Tolerance(
    "silhouette",
    0,
    "pyrender lights by its own model: coverage judged (edge pixels excused); depth order and depth reported",
)


def compare(
    candidate: Frame,
    reference: Frame,
    reference_name: str,
    scene: Scene,
    tolerance: Tolerance,
    primitives: Primitives | None = None,
    depth_tolerance: float | None = None,
    *,
    oracle: GeometryOracle | None = None,
    ties_legal: bool = False,
    sample_position_free: bool = False,
) -> Comparison:
    """Compare two frames under `tolerance`; depth (3D scenes) within `depth_tolerance` relative, by default
    the tolerance's own or the stage-independent DEPTH_RELATIVE_TOLERANCE. With the scene's geometry `oracle`,
    centres exactly on an edge are told apart as ties (excused where edges are; under the coverage model only
    when `ties_legal`: the candidate follows another legal tie rule consistently, by its geometry verdict), and a
    side without primitive ids is classified by the scene's colours or the geometry. `sample_position_free`: the
    reference is a driver whose subpixel grid is its own (not llvmpipe's), so that a bilinear texel may be
    sampled as anywhere within SAMPLE_POSITION_SLACK of the centre (`position_excused`)."""
    if candidate.color.shape != reference.color.shape:
        raise ValueError(
            f"{scene.id}: image shapes differ: candidate {candidate.color.shape}, "
            f"{reference_name} {reference.color.shape}"
        )
    primitives = primitives if primitives is not None else Primitives.from_scene(scene)
    if oracle is None and scene.is_3d:  # the lab's vertices, where no mode says otherwise
        from reports.geometry_judge import oracle_for

        oracle = oracle_for(scene, "lab")
    if depth_tolerance is None:
        depth_tolerance = DEPTH_RELATIVE_TOLERANCE if tolerance.depth is None else tolerance.depth
    a, b = candidate.color, reference.color
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16))
    error = channel_max(diff)
    differs = error > 0
    edge_distance = SILHOUETTE_EDGE_DISTANCE if tolerance.model == "silhouette" else EDGE_DISTANCE
    class_map = classify(
        candidate, reference, differs, primitives, scene.background, scene.needs_depth, edge_distance,
        oracle=oracle, scene=scene,
    )  # fmt: skip
    if oracle is not None and tolerance.model != "coverage" and oracle.degenerate.any():
        # A face of no area on screen is all boundary and its colours are undefined (interpolation over no area:
        # softpipe, handed the lab's snapped vertices, extrapolates them on the chinese dragon's collinear faces):
        # under the models that excuse edges its pixels are edge pixels. The coverage model keeps them: gl-exact
        # reproduces llvmpipe's own values there.
        ids = candidate.primitive_id if candidate.primitive_id is not None else reference.primitive_id
        if ids is not None:
            flat_face = drawn_by_flagged(ids, oracle.degenerate)
            class_map[flat_face & (class_map == CLASS_INDEX["shading"])] = CLASS_INDEX["edge"]
    mse = float((diff.astype(np.float64) ** 2).mean())
    ssim_value, ssim_map = ssim(a, b)
    # Depth relative to itself, or absolute below min(1, near): window z lies in [0, 1] and reaches 0 at the near
    # plane; view z is at least near (a world a millionth across has its near at 1e-7).
    floor = min(1.0, scene.camera.near) if scene.is_3d else 1.0
    ties = depth_ties(candidate, reference, class_map, depth_tolerance, floor) if scene.needs_depth else None
    lines = line_pixels_of(candidate, reference, primitives, scene.background)
    texel_tie_pixels = texel_ties(candidate, scene, oracle)
    moved = None
    if sample_position_free and oracle is not None:
        moved = position_excused(diff, error > tolerance.lsb, tolerance.lsb, scene, oracle)
    passed, reason = judge(tolerance, error, class_map, a, b, ties, lines, texel_tie_pixels, ties_legal, moved)
    if texel_tie_pixels is not None and tolerance.model != "texel":
        reason += f"; {int((texel_tie_pixels & (error > tolerance.lsb)).sum())} texel-boundary pixels excused"
    if scene.needs_depth and oracle is not None and tolerance.model != "silhouette":
        hidden = hidden_surfaces(candidate, reference, oracle)
        if hidden.any():
            class_map[hidden] = CLASS_INDEX["depth_order"]
            differs = differs | hidden
            passed = False
            reason += (
                f"; {int(hidden.sum())} pixels show a surface farther than the nearest one strictly containing "
                "the centre (the depth test failed there, whatever the colours)"
            )
    degenerate = oracle.degenerate if oracle is not None else None
    depth = compare_depth(candidate, reference, depth_tolerance, floor, degenerate) if scene.needs_depth else None
    if depth is not None and not depth.passed:
        passed = False
        reason += f"; depth off by up to {depth.max_relative:.2e} relative (allowed {depth.tolerance:.0e})"
    elif depth is not None and math.isinf(depth.tolerance):
        reason += (
            f"; depth reported, not judged: median {depth.median_relative:.1e}, max {depth.max_relative:.1e} "
            f"relative on {depth.compared} pixels"
        )
    elif depth is not None:
        reason += f"; depth within {depth.tolerance:.0e} relative on {depth.compared} pixels"
    return Comparison(
        reference=reference_name,
        differing=int(differs.sum()),
        share=float(differs.mean()),
        max_error=int(error.max()),
        mean_error=float(diff.mean()),
        psnr=None if mse == 0 else 10 * math.log10(255.0**2 / mse),
        ssim=ssim_value,
        classes={name: int((class_map == i).sum()) for i, name in enumerate(CLASSES)},
        tolerance=tolerance,
        passed=passed,
        verdict_reason=reason,
        diff=diff.astype(np.uint8),
        class_map=class_map,
        ssim_map=ssim_map,
        depth=depth,
    )


__all__ = [
    "CLASSES",
    "CLASS_INDEX",
    "SILHOUETTE_TOLERANCE",
    "Comparison",
    "DepthComparison",
    "Primitives",
    "compare",
    "compare_depth",
    "silhouettes",
    "ssim",
    "texel_ties",
]
