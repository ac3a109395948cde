"""Diagnoses: for a failing scene, sentences a student can act on, each with how sure it is.

Each detector tests one hypothesis about the mistake against the evidence: the scene's geometry (the oracle and
the geometry verdict), the reference's image, and where a hypothesis needs a picture of the mistake (the wrong
interpolation, a texture sampled upside down, a depth test missing or reversed, normals never normalised, channels
wrapping past 255), the picture the lab's renderer draws with that one change, made by the harness. A hypothesis
is reported when it explains the differences (`HIGH`: at least 95 % of the pixels it could explain, `MEDIUM`:
70 %); none fitting is "no diagnosis".
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from reports.geometry_judge import GeometryVerdict, Problem
from reports.geometry_oracle import GeometryOracle
from reports.reductions import channel_max
from scenes.model import Scene

HIGH, MEDIUM = 0.95, 0.70
# Two pictures of mistakes whose shares of the differences lie this close explain them alike: both are named.
TIED_SHARE = 0.02
# Without near clipping a triangle's image is another shape: at least this share of its clipped image differs.
CUT_SHARE = 0.2
# Fewer differing pixels than this: a picture of a mistake must explain them all (see _hypothesis_fits).
FEW_PIXELS = 8
CHANNELS = ("red", "green", "blue")


@dataclass(frozen=True)
class Diagnosis:
    """One mistake the evidence points at. `bug` is a short id (the bug zoo's: crack, half-pixel-shift,
    swapped-channels:red-blue, ...), `sentence` what to fix, `confidence` high or medium."""

    bug: str
    sentence: str
    confidence: str

    def to_json(self) -> dict[str, Any]:
        return {"bug": self.bug, "sentence": self.sentence, "confidence": self.confidence}


def _confidence(share: float) -> str | None:
    return "high" if share >= HIGH else "medium" if share >= MEDIUM else None


@dataclass(frozen=True)
class Evidence:
    scene: Scene
    candidate: Frame
    reference: Frame
    lsb: int
    oracle: GeometryOracle
    geometry: GeometryVerdict
    line_problems: list[Problem]
    # Draws the scene with the lab's renderer changed in one way (None: unchanged); None when unavailable.
    hypothesis: Callable[[str], Frame | None] | None = None

    def close(self, a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
        return np.asarray(channel_max(np.abs(a.astype(np.int16) - b.astype(np.int16))) <= max(self.lsb, 2))

    @functools.cached_property
    def differs(self) -> npt.NDArray[np.bool_]:  # asked by every picture: computed once
        return ~self.close(self.candidate.color, self.reference.color)


def diagnose(evidence: Evidence) -> list[Diagnosis]:
    """Every diagnosis that fits, most specific first."""
    found: list[Diagnosis] = []
    for detector in (
        _geometry,
        _crack_behind,
        _shift_pictured,
        _lines,
        _channels,
        _flipped,
        _texture_v,
        _depth_test,
        _culling,
        _near_clipping,
        _shading,
        _factor,
        _interpolation,
    ):
        found += [d for d in detector(evidence) if all(d.bug != f.bug for f in found)]
    return found


def _geometry(e: Evidence) -> list[Diagnosis]:
    out = []
    for problem in e.geometry.problems:
        if problem.kind == "shift":
            out.append(Diagnosis("half-pixel-shift", problem.message, "high"))
        elif problem.kind == "crack":
            out.append(Diagnosis("crack", _crack_sentence(e, problem), "high"))
        elif problem.kind == "blank":
            out.append(Diagnosis("blank", f"{problem.message}: nothing of the scene was drawn", "high"))
    return out


def _crack_behind(e: Evidence) -> list[Diagnosis]:
    """Cracks in 3D, where what lies behind a crack shows through it (so no pixel is left undrawn for the
    geometry to see): the picture of a fill rule that leaves every centre on an edge uncovered."""
    return _pictured(
        e,
        e.scene.is_3d,
        "crack",
        "cracks along the edges triangles share: centres exactly on a shared edge are drawn by neither triangle "
        "(what lies behind shows through): the fill rule must give each such centre to exactly one of them "
        "(GL's top-left rule)",
    )


def _pictured(e: Evidence, applies: bool, change: str, sentence: str) -> list[Diagnosis]:
    """The mistake `change` named by its picture alone (where the scene can show it), with the fit's confidence."""
    fit = _hypothesis_fits(e, change) if applies else None
    return [] if fit is None else [Diagnosis(change, sentence, fit[1])]


def _shift_pictured(e: Evidence) -> list[Diagnosis]:
    """A half-pixel shift in 3D where the geometry cannot judge the coverage (a clipped scene) or reads it as
    another mistake: the picture of the scene drawn half a pixel right and down."""
    return _pictured(
        e,
        e.scene.is_3d,
        "half-pixel-shift",
        "the image is shifted half a pixel right and down: pixels are sampled at their top-left corners; "
        "sample each pixel at its centre (x + 1/2, y + 1/2)",
    )


def _crack_sentence(e: Evidence, problem: Problem) -> str:
    """Name the shared edge along which the crack runs, the triangles on either side and where it lies."""
    drawn_nothing = np.zeros((e.oracle.height, e.oracle.width), bool)
    ys, xs = np.nonzero(_missing(e))
    drawn_nothing[ys, xs] = True
    ties = e.oracle.tie_edges
    pairs: dict[tuple[int, ...], list[tuple[int, int]]] = {}
    for x, y in zip(xs.tolist(), ys.tolist(), strict=True):
        owners = tuple(sorted({t[0] for t in ties.at(x, y)}))
        if len(owners) >= 2:
            pairs.setdefault(owners[:2], []).append((x, y))
    if pairs:
        (a, b), where = max(pairs.items(), key=lambda item: len(item[1]))
        start, end = min(where), max(where)
        return (
            f"crack: {problem.pixels} pixels along shared edges drawn by neither triangle (the most, {len(where)}, "
            f"along the edge shared by triangles {a} and {b}, from {start} to {end}): the fill rule must give "
            "each centre on a shared edge to exactly one triangle (a tie rule such as top-left, not a strict "
            "inequality)"
        )
    return f"{problem.message}: the fill rule leaves out centres that lie inside the triangles"


def _missing(e: Evidence) -> npt.NDArray[np.bool_]:
    for problem in e.geometry.problems:
        if problem.kind == "crack":
            from reports.geometry_judge import drawn_mask

            drawn = drawn_mask(e.candidate, e.scene.background)
            must = e.oracle.inside_count > 0
            return np.asarray((must | e.oracle.on_shared_edge) & ~drawn)
    return np.zeros((e.oracle.height, e.oracle.width), bool)


def _lines(e: Evidence) -> list[Diagnosis]:
    out = []
    kinds = {p.kind: p for p in e.line_problems}
    last = [p for p in e.line_problems if p.kind == "line-endpoint" and "last" in p.message]
    first = [p for p in e.line_problems if p.kind == "line-endpoint" and "first" in p.message]
    if last:
        out.append(
            Diagnosis(
                "missing-line-endpoint",
                f"{len(last)} line(s) miss their last pixel: {last[0].message}; loop while x <= x1, not x < x1",
                "high",
            )
        )
    if first:
        out.append(
            Diagnosis(
                "missing-first-pixel",
                f"{len(first)} line(s) miss their first pixel: "
                f"{first[0].message}; draw the pixel before the first step",
                "high",
            )
        )
    for kind in ("line-gap", "line-thick", "line-overshoot"):
        if kind in kinds:
            out.append(Diagnosis(kind, kinds[kind].message, "high"))
    return out


def _drawn_both(e: Evidence) -> npt.NDArray[np.bool_]:
    background = np.array(e.scene.background, np.uint8)
    return np.asarray(np.any(e.candidate.color != background, axis=2) & np.any(e.reference.color != background, axis=2))


def _channels(e: Evidence) -> list[Diagnosis]:
    """Colour channels in another order: some permutation of the candidate's channels matches the reference."""
    where = _drawn_both(e) & e.differs
    if where.sum() < 8:
        return []
    best: tuple[float, tuple[int, ...]] | None = None
    for order in itertools.permutations(range(3)):
        if order == (0, 1, 2):
            continue
        share = float(e.close(e.candidate.color[..., list(order)], e.reference.color)[where].mean())
        if best is None or share > best[0]:
            best = (share, order)
    assert best is not None
    confidence = _confidence(best[0])
    if confidence is None:
        return []
    moved = [i for i in range(3) if best[1][i] != i]
    if len(moved) == 2:
        a, b = (CHANNELS[i] for i in moved)
        return [
            Diagnosis(
                f"swapped-channels:{a}-{b}",
                f"swapped colour channels: {a} and {b} are exchanged "
                f"({100 * best[0]:.0f} % of the differing pixels match with them swapped back)",
                confidence,
            )
        ]
    names = " → ".join(CHANNELS[best[1][i]] for i in range(3))
    return [Diagnosis("swapped-channels:rotated", f"colour channels rotated ({names})", confidence)]


def _flipped(e: Evidence) -> list[Diagnosis]:
    """The image written upside down (or mirrored): the flipped candidate matches the reference."""
    where = e.differs
    if where.sum() < 8:
        return []
    out = []
    for name, flipped, fix in (
        ("rows-flipped", e.candidate.color[::-1], "rows written bottom-up: row 0 is the top of the image"),
        ("columns-flipped", e.candidate.color[:, ::-1], "columns mirrored: x grows to the right"),
    ):
        share = float(e.close(flipped, e.reference.color)[where].mean())
        confidence = _confidence(share)
        if confidence is not None:
            out.append(Diagnosis(name, f"the image is flipped: {fix}", confidence))
    return out


def _hypothesis_fits(e: Evidence, change: str) -> tuple[float, str] | None:
    """Of the pixels where the candidate differs from the reference, the share the changed renderer explains, and
    how sure that makes the diagnosis (None: not sure at all). Under FEW_PIXELS differing pixels a chance match
    is likelier: only a change that explains every one of them fits, and at most with medium confidence (a
    missing depth test shows on one pixel where two segments cross at one depth). Where the candidate differs by
    no more than the pictures' own rounding (2 LSB), the picture must come nearer to the candidate than the
    reference does, within the stage's LSB, on HIGH a share of the pixels beyond it, and the diagnosis is medium."""
    if e.hypothesis is None:
        return None
    picture = e.hypothesis(change)
    if picture is None:
        return None
    where = e.differs
    count = int(where.sum())
    if count == 0:
        to_reference, to_picture = (
            channel_max(np.abs(e.candidate.color.astype(np.int16) - other.color.astype(np.int16)))
            for other in (e.reference, picture)
        )
        where = to_reference > e.lsb
        fine = int(where.sum())
        if fine < FEW_PIXELS:
            return None
        share = float(((to_picture < to_reference) & (to_picture <= e.lsb))[where].mean())
        return (share, "medium") if share >= HIGH else None
    # The change must explain the candidate where it differs, and be a real change there.
    explains = e.close(e.candidate.color, picture.color) & ~e.close(picture.color, e.reference.color)
    share = float(explains[where].mean())
    if count < FEW_PIXELS:
        return (share, "medium") if share == 1.0 else None
    confidence = _confidence(share)
    return None if confidence is None else (share, confidence)


def _texture_v(e: Evidence) -> list[Diagnosis]:
    return _pictured(
        e,
        e.scene.texture is not None,
        "texture-v-not-flipped",
        "the texture is sampled upside down: v = 0 is the image's bottom "
        "row in GL (flip the rows when loading, or use 1 - v)",
    )


def _depth_test(e: Evidence) -> list[Diagnosis]:
    if not e.scene.is_3d:
        return []
    fits = {change: _hypothesis_fits(e, change) for change in ("no-depth-test", "reversed-depth-test")}
    known = {k: v for k, v in fits.items() if v is not None}
    if not known:
        return []
    words = {
        "no-depth-test": "no depth test: primitives are drawn in order and the last one wins; keep a "
        "z-buffer and write only where z < zbuffer",
        "reversed-depth-test": "the depth test is reversed: the farthest surface wins; write where "
        "z < zbuffer (GL_LESS), with the buffer cleared to +inf",
    }
    best = max(share for share, _ in known.values())
    # Where the last drawn is also the farthest everywhere it matters, the two pictures agree: name both.
    tied = [change for change, (share, _) in known.items() if share >= best - TIED_SHARE]
    return [Diagnosis(change, words[change], known[change][1]) for change in tied]


def _culling(e: Evidence) -> list[Diagnosis]:
    """Back-face culling with the wrong winding: the candidate draws the culled faces and not the front ones."""
    return _pictured(
        e,
        e.scene.cull_back_faces,
        "back-face-culling-wrong-winding",
        "back-face culling keeps the wrong side: front faces "
        "wind counter-clockwise on screen (GL's default); cull the clockwise ones",
    )


def _near_clipping(e: Evidence) -> list[Diagnosis]:
    """No clipping at the near plane: the scene has triangles with a corner nearer than the near plane, the
    candidate differs on much of what the reference draws of them (CUT_SHARE), and only there (or within a
    pixel of it, or where the reference shows the background), not where it draws another primitive. Needs the
    reference's ids."""
    ids = e.reference.primitive_id
    if not e.scene.is_3d or e.scene.camera.projection != "perspective" or ids is None:
        return []
    from reports.geometry_oracle import to_view
    from scenes.geometry import scene_geometry

    geometry = scene_geometry(e.scene)
    if not len(geometry.faces):
        return []
    z = to_view(geometry.positions, e.scene.camera)[:, 2]
    cut = np.flatnonzero((z[geometry.faces] < e.scene.camera.near).any(axis=1))
    where = e.differs
    if not len(cut) or where.sum() < FEW_PIXELS:
        return []
    on_cut = np.isin(ids, cut)
    padded = np.pad(on_cut, 1)
    height, width = on_cut.shape
    near_cut = np.logical_or.reduce([padded[dy : dy + height, dx : dx + width] for dy in range(3) for dx in range(3)])
    others = (ids >= 0) & ~on_cut
    if not others.any() or (where & others & ~near_cut).mean() > 0.01 * others.mean():
        return []  # the primitives the near plane leaves alone differ too: another mistake
    explained = where & (near_cut | (ids < 0))
    share = float(explained[where].mean())
    if share < HIGH or (where & on_cut).sum() < CUT_SHARE * on_cut.sum():
        return []  # a few pixels of the clipped triangles (a crack along their fan's diagonal): not the clipping
    return [
        Diagnosis(
            "no-near-clipping",
            f"the {len(cut)} triangles with a corner nearer than the near plane (z = {e.scene.camera.near:g}) are "
            "drawn wrong, the others right: clip each triangle against z = near in the camera's frame (or "
            "w = near in clip space) before the perspective divide, as GL does",
            "medium",
        )
    ]


SHADING_MISTAKES = {
    "unnormalized-normals": "the normals are not normalised, so the lighting's cosines <n, l> and <s, t> are off "
    "wherever |n| differs from 1: normalise each vertex normal after summing its faces' normals (and the "
    "interpolated normal, when lighting per fragment)",
    "shading-not-clamped": "colour values past 255 wrap around instead of clamping: "
    "clamp each channel of I = ka c + kd <n, l> c + ks <s, t>^ns cL to 0..255",
}


def _shading(e: Evidence) -> list[Diagnosis]:
    """The lighting's two classic mistakes, each by its picture (normals never normalised, channels wrapping
    past 255); where both pictures explain the differences alike (normals longer than 1 push channels past 255),
    both are named."""
    if not e.scene.is_3d or e.scene.lighting is None:
        return []
    fits = {change: _hypothesis_fits(e, change) for change in SHADING_MISTAKES}
    known = {k: v for k, v in fits.items() if v is not None}
    if not known:
        return []
    best = max(share for share, _ in known.values())
    return [
        Diagnosis(change, SHADING_MISTAKES[change], confidence)
        for change, (share, confidence) in known.items()
        if share >= best - TIED_SHARE
    ]


def _factor(e: Evidence) -> list[Diagnosis]:
    """Colours off by a constant factor, or wrapping past 255 instead of clamping, where both drew."""
    where = _drawn_both(e) & e.differs
    if where.sum() < 16:
        return []
    candidate = e.candidate.color[where].astype(np.float64)
    reference = e.reference.color[where].astype(np.float64)
    out = []
    wrapped = (reference >= 250) & (candidate < 128)
    # A lit scene has the picture of the mistake (_shading), which tells wrapping from a darker surface.
    pictured = e.hypothesis is not None and e.scene.is_3d and e.scene.lighting is not None
    if not pictured and wrapped.any(axis=1).mean() >= MEDIUM:
        sure = _confidence(float(wrapped.any(axis=1).mean())) or "medium"
        out.append(Diagnosis("shading-not-clamped", SHADING_MISTAKES["shading-not-clamped"], sure))
        return out
    usable = (reference > 24) & (reference < 250)
    if usable.sum() < 16:
        return out
    ratio = candidate[usable] / reference[usable]
    median = float(np.median(ratio))
    spread = float(np.median(np.abs(ratio - median)))
    if abs(median - 1.0) > 0.04 and spread < 0.03:
        share = float((np.abs(ratio - median) < 0.05).mean())
        confidence = _confidence(share)
        if confidence is not None:
            out.append(
                Diagnosis(
                    "constant-factor",
                    f"colours are {median:.2f} times the expected ones: a shading "
                    "term is scaled wrong (ka, kd and ks swapped, or a missing factor)",
                    confidence,
                )
            )
    return out


def _interpolation(e: Evidence) -> list[Diagnosis]:
    asked = e.scene.interpolation
    found = []
    for other in ("incremental", "barycentric", "perspective"):
        if other == asked or (other == "perspective" and not e.scene.is_3d):
            continue
        fit = _hypothesis_fits(e, f"interpolation:{other}")
        if fit is not None:
            found.append((fit[0], other, fit[1]))
    if not found:
        return []
    _, other, confidence = max(found)
    return [
        Diagnosis(
            f"wrong-interpolation:{other}-vs-{asked}",
            f"colours are interpolated {other} where the scene asks for {asked} interpolation",
            confidence,
        )
    ]


def replaced_scene(scene: Scene, **changes: Any) -> Scene:
    return dataclasses.replace(scene, **changes)
