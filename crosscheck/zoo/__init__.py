"""The bug zoo: small candidate renderers shipped with the project, each making one classic lab mistake, and
correct ones for each legal fill convention, so that the judge can be tested by breaking renderers on purpose.

Each is a program, run as a candidate exactly as a student's is:

    crosscheck run --candidate "python -m crosscheck.zoo NAME {scene} {out}"

(`{scene_json}` works too; `{scene}` is preferred because the resolved JSON leaves a few things out, see
`crosscheck.zoo.scene_json`). `python -m crosscheck.zoo --list` lists them. Every one draws with the real CPU
renderer in gl-exact mode (llvmpipe's coverage) and changes the scene, the knobs or the image to make its mistake.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from scenes.model import STAGES, STAGES_2D, Scene

Pixels = npt.NDArray[np.uint8]
ALL_STAGES: tuple[str, ...] = STAGES
STAGES_3D: tuple[str, ...] = tuple(s for s in STAGES if s not in STAGES_2D)
_TRIANGLE_STAGES = ("triangles", "interpolation", *STAGES_3D)


@dataclass(frozen=True)
class ZooEntry:
    """One candidate of the zoo.

    name: its name on the command line.
    description: what it does, in one sentence.
    correct: whether it is a correct renderer (one of the legal fill conventions).
    bug: the machine id of its mistake ("crack", "swapped-channels:red-blue", ...), None for a correct one.
    stages: the stages where the mistake is visible, hence where the judge must catch it (for a correct
        renderer: where it may legally differ from the CPU renderer's gl-exact image).
    expected_diagnosis: words the judge's diagnosis of its images should contain.
    draw: the renderer: a scene to uint8 [H, W, 3] pixels, row 0 at the top.
    shows: whether a scene can show the mistake at all (a depth-test bug on primitives that never overlap
        cannot); only asked for scenes of `stages`.
    """

    name: str
    description: str
    correct: bool
    bug: str | None
    stages: tuple[str, ...]
    expected_diagnosis: tuple[str, ...]
    draw: Callable[[Scene], Pixels]
    shows: Callable[[Scene], bool]

    def visible_on(self, scene: Scene) -> bool:
        """Whether the entry's image differs from the correct (gl-exact) one on this scene."""
        return scene.stage in self.stages and self.shows(scene)


def _never(scene: Scene) -> bool:
    return False


def _bug(name: str) -> Callable[[Scene], Any]:
    """crosscheck.zoo.bugs.<name>, imported when first called (the renderer and trimesh are slow to import: the
    registry, `--list` and a bad name answer without them)."""

    def call(scene: Scene) -> Any:
        from crosscheck.zoo import bugs

        return getattr(bugs, name)(scene)

    call.__name__ = name
    return call


def _drawn_differently(draw: str, structural: str) -> Callable[[Scene], bool]:
    def shows(scene: Scene) -> bool:
        from crosscheck.zoo import bugs

        return bugs.drawn_differently(getattr(bugs, draw), getattr(bugs, structural))(scene)

    return shows


def _drawn_beyond_tolerance(draw: str, structural: str) -> Callable[[Scene], bool]:
    def shows(scene: Scene) -> bool:
        from crosscheck.zoo import bugs

        return bugs.drawn_beyond_tolerance(getattr(bugs, draw), getattr(bugs, structural))(scene)

    return shows


def _entries() -> dict[str, ZooEntry]:
    entries = (
        ZooEntry(
            "correct-gl",
            "The project's renderer in gl-exact mode: llvmpipe's fill convention (left and bottom edges).",
            True, None, (), (), _bug("draw_correct"), _never,
        ),
        ZooEntry(
            "correct-d3d",
            "A correct renderer with Direct3D's top-left rule: a centre on a horizontal edge goes to the triangle "
            "below it instead of above.",
            True, None, _TRIANGLE_STAGES, ("tie",), _bug("draw_d3d"), _bug("d3d_differs"),
        ),
        ZooEntry(
            "crack",
            "A strict fill rule: a pixel centre exactly on an edge is never covered, so shared edges leave cracks.",
            False, "crack", _TRIANGLE_STAGES, ("crack",), _bug("draw_crack"), _bug("has_covered_ties"),
        ),
        ZooEntry(
            "half-pixel-shift",
            "Coverage and colours sampled at the pixels' top-left corners instead of their centres.",
            False, "half-pixel-shift", _TRIANGLE_STAGES, ("edge",), _bug("draw_half_pixel_shift"),
            _drawn_differently("draw_half_pixel_shift", "has_triangles"),
        ),
        ZooEntry(
            "swapped-channels",
            "Red and blue swapped when the image is written (RGB taken for BGR).",
            False, "swapped-channels:red-blue", ALL_STAGES, ("shading",),
            _bug("draw_swapped_channels"), _bug("has_red_blue_difference"),
        ),
        ZooEntry(
            "missing-line-endpoint",
            "Bresenham's loop stops one pixel early: each segment lacks its last pixel (its 'to' end).",
            False, "missing-line-endpoint", ("lines", "zbuffer", "programmable", "extremes"), ("endpoint",),
            _bug("draw_missing_line_endpoint"), _bug("has_visible_last_pixel"),
        ),
        ZooEntry(
            "missing-first-pixel",
            "Bresenham's loop steps before it plots: each segment lacks its first pixel (its 'from' end).",
            False, "missing-first-pixel", ("lines", "zbuffer", "programmable", "extremes"), ("endpoint",),
            _bug("draw_missing_first_pixel"), _bug("has_visible_first_pixel"),
        ),
        ZooEntry(
            "no-depth-test",
            "No depth test: primitives are drawn in order and the last one drawn wins.",
            False, "no-depth-test", STAGES_3D, ("depth order",), _bug("draw_no_depth_test"),
            _drawn_differently("draw_no_depth_test", "has_overlaps"),
        ),
        ZooEntry(
            "reversed-depth-test",
            "GREATER instead of LESS (the buffer cleared to 0 so that anything draws): the farthest surface wins.",
            False, "reversed-depth-test", STAGES_3D, ("depth order",),
            _bug("draw_reversed_depth_test"),
            _drawn_differently("draw_reversed_depth_test", "has_overlaps"),
        ),
        ZooEntry(
            "no-near-clipping",
            "No near clipping: vertices before the near plane or behind the eye are divided by z anyway.",
            False, "no-near-clipping", ("projection", "extremes"), ("coverage",),
            _bug("draw_no_near_clipping"), _bug("crosses_near_plane"),
        ),
        ZooEntry(
            "unnormalized-normals",
            "The lab's shading with normals never normalised (the raw area-weighted sums, or as given).",
            False, "unnormalized-normals", ("shading", "mesh", "programmable", "texture", "extremes"), ("shading",),
            _bug("draw_unnormalized_normals"),
            _drawn_differently("draw_unnormalized_normals", "has_unnormalized_normals"),
        ),
        ZooEntry(
            "texture-v-not-flipped",
            "Texture rows read with v = 0 at the image's top row (OpenGL's v = 0 is its bottom row).",
            False, "texture-v-not-flipped", ("texture",), ("shading",),
            _bug("draw_texture_v_not_flipped"), _bug("is_textured"),
        ),
        ZooEntry(
            "rows-flipped",
            "The image written upside down (GL's bottom-up rows not flipped).",
            False, "rows-flipped", ALL_STAGES, ("coverage",),
            _bug("draw_rows_flipped"), _bug("is_not_upside_down_symmetric"),
        ),
        ZooEntry(
            "back-face-culling-wrong-winding",
            "Back-face culling with the winding reversed: front faces culled, back faces drawn.",
            False, "back-face-culling-wrong-winding", ("mesh",), ("coverage",),
            _bug("draw_wrong_winding"), _bug("culls_back_faces"),
        ),
        ZooEntry(
            "shading-not-clamped",
            "Shaded channels stored in 8 bits without clamping: sums past 255 wrap modulo 256.",
            False, "shading-not-clamped", ("shading", "mesh", "programmable", "texture", "extremes"), ("shading",),
            _bug("draw_shading_not_clamped"), _bug("overflows"),
        ),
        ZooEntry(
            "wrong-interpolation",
            "Incremental interpolation (the lab's two linear steps) where the scene asks for barycentric, or the "
            "other way round.",
            False, "wrong-interpolation:incremental-vs-barycentric", ("interpolation", *STAGES_3D), ("shading",),
            _bug("draw_wrong_interpolation"),
            _drawn_beyond_tolerance("draw_wrong_interpolation", "asks_interpolation"),
        ),
        ZooEntry(
            "affine-interpolation",
            "Screen-space (affine) interpolation where the scene asks for perspective-correct.",
            False, "wrong-interpolation:affine-vs-perspective", ("projection", "texture", "extremes"), ("shading",),
            _bug("draw_affine_interpolation"),
            _drawn_differently("draw_affine_interpolation", "asks_perspective"),
        ),
    )  # fmt: skip
    return {entry.name: entry for entry in entries}


ZOO: dict[str, ZooEntry] = _entries()

__all__ = ["ZOO", "ZooEntry"]
