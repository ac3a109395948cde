"""The verdict: each tolerance model a judge function, looked up in one table (JUDGES)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from reports.classify import CLASS_INDEX
from reports.reductions import channel_max
from scenes.model import Tolerance


def _deviation_ok(
    a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8], lsb: int, where: npt.NDArray[np.bool_]
) -> npt.NDArray[np.bool_]:
    """dEQP-style position deviation: each pixel of a (of those `where` says; False elsewhere) matches some pixel
    of b within ±1 px (and lsb)."""
    height, width = a.shape[:2]
    rows, cols = np.nonzero(where)
    colours = a[rows, cols].astype(np.int16)
    found = np.zeros(rows.size, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            # Clamped at the border: the image's own edge pixel stands for the one outside (numpy's "edge" pad).
            neighbour = b[np.clip(rows + dy, 0, height - 1), np.clip(cols + dx, 0, width - 1)].astype(np.int16)
            found |= channel_max(np.abs(colours - neighbour)) <= lsb
    ok = np.zeros((height, width), bool)
    ok[rows, cols] = found
    return ok


def matches_within_a_pixel(
    a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8], lsb: int, where: npt.NDArray[np.bool_] | None = None
) -> npt.NDArray[np.bool_]:
    """Pixels where each image's colour is found in the other within ±1 px (and lsb): both ways. Only the pixels
    `where` says are looked at (the others are False; a verdict needs those over the LSB); by default every one."""
    where = np.ones(a.shape[:2], bool) if where is None else where
    return _deviation_ok(a, b, lsb, where) & _deviation_ok(b, a, lsb, where)


@dataclass(frozen=True)
class Evidence:
    """What a judge function decides from: the per-pixel error and classes, both images, and the pixels that
    ties excuse (None where the scene has none of them)."""

    tolerance: Tolerance
    error: npt.NDArray[np.int16]  # max channel difference per pixel
    class_map: npt.NDArray[np.int8]
    candidate: npt.NDArray[np.uint8]
    reference: npt.NDArray[np.uint8]
    depth_ties: npt.NDArray[np.bool_] | None
    line_pixels: npt.NDArray[np.bool_] | None
    texel_ties: npt.NDArray[np.bool_] | None
    ties_legal: bool = False  # the candidate follows one legal tie rule consistently (its geometry verdict)
    # Bilinear texels that differ within the texture's own variation around the centre, where the reference is a
    # driver that may sample off the centre (reports.classify.SAMPLE_POSITION_SLACK); None: no such freedom.
    position_excused: npt.NDArray[np.bool_] | None = None

    @property
    def name(self) -> str:
        return self.tolerance.describe()

    @property
    def over(self) -> npt.NDArray[np.bool_]:
        """Pixels beyond the model's LSB, but for nearest texels on a texel boundary (either texel is right,
        under every model)."""
        over = self.error > self.tolerance.lsb
        return over if self.texel_ties is None else over & ~self.texel_ties

    @property
    def texel_excused(self) -> int:
        return 0 if self.texel_ties is None else int(((self.error > self.tolerance.lsb) & self.texel_ties).sum())

    def is_class(self, *names: str) -> npt.NDArray[np.bool_]:
        return np.isin(self.class_map, [CLASS_INDEX[n] for n in names])

    @property
    def edge_like(self) -> npt.NDArray[np.bool_]:
        """Pixels where two legal rules sample a boundary differently: edges, line ends and centres exactly on an
        edge (ties)."""
        return self.is_class("edge", "endpoint", "tie")

    def none(self) -> npt.NDArray[np.bool_]:
        return np.zeros(self.class_map.shape, bool)


Verdict = tuple[bool, str]


def _judge_exact(e: Evidence) -> Verdict:
    count = int((e.error > 0).sum())
    return count == 0, f"{e.name}: {count} pixels differ" if count else f"{e.name}: identical"


def _judge_lsb(e: Evidence) -> Verdict:
    count = int(e.over.sum())
    return count == 0, f"{e.name}: {count} pixels beyond ±{e.tolerance.lsb}" if count else f"{e.name}: all within"


def _judge_edge(e: Evidence) -> Verdict:
    """Within the LSB but for edge and endpoint pixels (the two sides' rules sample a boundary differently)
    and depth ties."""
    excused = e.edge_like | (e.depth_ties if e.depth_ties is not None else e.none())
    over = e.over
    bad = int((over & ~excused).sum())
    if bad:
        return False, f"{e.name}: {bad} pixels beyond ±{e.tolerance.lsb} away from edges and endpoints"
    return True, f"{e.name}: {int((over & excused).sum())} edge/endpoint/tie pixels excused, the rest within"


def _judge_coverage(e: Evidence) -> Verdict:
    """Every pixel the same primitive on both sides (depth ties excused); lines keep the edge model."""
    lines = e.line_pixels if e.line_pixels is not None else e.none()
    ties = e.depth_ties if e.depth_ties is not None else e.none()
    other = (e.class_map >= 0) & (e.class_map != CLASS_INDEX["shading"]) & ~ties
    if e.ties_legal:  # another legal tie rule than llvmpipe's, followed consistently: its ties are its own
        other &= ~e.is_class("tie")
    wrong_primitive = int((other & ~lines).sum())
    wrong_colour = int((e.over & ~other & ~lines & ~ties).sum())
    wrong_line = int((lines & (e.error > max(e.tolerance.lsb, 2)) & ~e.edge_like).sum())
    if wrong_primitive or wrong_colour or wrong_line:
        return False, (
            f"{e.name}: {wrong_primitive} pixels show another primitive, {wrong_colour} beyond ±{e.tolerance.lsb}"
            + (f", {wrong_line} line pixels off" if wrong_line else "")
        )
    return True, f"{e.name}: every pixel the same primitive on both sides (lines aside), colours within"


def _judge_silhouette(e: Evidence) -> Verdict:
    """Coverage only (a reference that lights by its own model): edge pixels excused, depth order reported."""
    order = e.is_class("depth_order")
    over = e.over
    bad = int((over & ~e.edge_like & ~order).sum())
    if bad:
        return False, f"{e.name}: {bad} pixels of coverage differ away from edges"
    excused = int((over & e.edge_like).sum())
    return True, f"{e.name}: coverage equal but for {excused} edge pixels; {int(order.sum())} depth-order"


def _judge_border(e: Evidence) -> Verdict:
    """The edge model, and a border one pixel off: nearest texels on a texel boundary (excused by the CPU's
    coordinates; without them, an external candidate, as for bands) and the borders of quantised bands (a 1-LSB
    difference of the colour moves a band's border where the colour crosses its threshold): a pixel whose colour
    the other side has within ±1 px, both ways."""
    excused = e.edge_like | (e.depth_ties if e.depth_ties is not None else e.none())
    over = e.over
    moved = e.none() if e.position_excused is None else e.position_excused & over & ~excused
    excused = excused | moved
    shifted = e.none()
    if e.tolerance.model == "band" or e.texel_ties is None:
        shifted = matches_within_a_pixel(e.candidate, e.reference, e.tolerance.lsb, over & ~excused)
    borders = int((over & ~excused & shifted).sum()) + e.texel_excused
    what = "band-border" if e.tolerance.model == "band" else "texel-boundary"
    where = "band borders" if e.tolerance.model == "band" else "texel boundaries"
    bad = int((over & ~excused & ~shifted).sum())
    sampled = (
        f"; {int(moved.sum())} bilinear texels within the texture's variation over 1/16 px of the centre "
        "(the driver's subpixel grid)"
        if moved.any()
        else ""
    )
    if bad:
        return False, f"{e.name}: {bad} pixels beyond ±{e.tolerance.lsb} away from edges and {where}{sampled}"
    excused_edges = int((over & excused & ~moved).sum())
    return (
        True,
        f"{e.name}: {excused_edges} edge pixels and {borders} {what} pixels excused{sampled}, the rest within",
    )


def _judge_deviation(e: Evidence) -> Verdict:
    """dEQP's position deviation: every differing pixel matches the other side within ±1 px."""
    ok = matches_within_a_pixel(e.candidate, e.reference, e.tolerance.lsb, e.over)
    bad = int((e.over & ~ok).sum())
    if bad:
        return False, f"{e.name}: {bad} pixels match nothing within ±1 px"
    return True, f"{e.name}: every differing pixel matches within ±1 px"


# The tolerance models (scenes.model.TOLERANCE_MODELS), each its judge function.
JUDGES: dict[str, Callable[[Evidence], Verdict]] = {
    "exact": _judge_exact,
    "lsb": _judge_lsb,
    "edge": _judge_edge,
    "coverage": _judge_coverage,
    "silhouette": _judge_silhouette,
    "texel": _judge_border,
    "band": _judge_border,
    "deviation": _judge_deviation,
}


def judge(
    tolerance: Tolerance,
    error: npt.NDArray[np.int16],
    class_map: npt.NDArray[np.int8],
    candidate: npt.NDArray[np.uint8],
    reference: npt.NDArray[np.uint8],
    depth_ties: npt.NDArray[np.bool_] | None = None,
    line_pixels: npt.NDArray[np.bool_] | None = None,
    texel_tie_pixels: npt.NDArray[np.bool_] | None = None,
    ties_legal: bool = False,
    position_excused: npt.NDArray[np.bool_] | None = None,
) -> Verdict:
    """Apply a tolerance model; the reason names the model and what decided it."""
    if tolerance.model not in JUDGES:
        raise ValueError(f"unknown tolerance model {tolerance.model!r}")
    evidence = Evidence(
        tolerance,
        error,
        class_map,
        candidate,
        reference,
        depth_ties,
        line_pixels,
        texel_tie_pixels,
        ties_legal,
        position_excused,
    )
    return JUDGES[tolerance.model](evidence)
