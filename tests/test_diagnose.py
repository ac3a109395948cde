"""The diagnoses' reading of pictures of mistakes (reports.diagnose): how much of the difference a changed
renderer must explain, with how few differing pixels, and when two changes explain it alike."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from crosscheck.frame import Frame
from reports import diagnose
from scenes import library_paths, load_scene

SCENE = load_scene(next(p for p in library_paths(["zbuffer"]) if p.stem == "draw_order"))


def _evidence(candidate: np.ndarray, reference: np.ndarray, pictures: dict[str, np.ndarray]) -> Any:
    def hypothesis(change: str) -> Frame | None:
        return Frame(color=pictures[change]) if change in pictures else None

    return diagnose.Evidence(
        SCENE,
        Frame(color=candidate),
        Frame(color=reference),
        1,
        None,
        None,
        [],
        hypothesis,  # type: ignore[arg-type]
    )


def _images(changed: int) -> tuple[np.ndarray, np.ndarray]:
    reference = np.full((SCENE.height, SCENE.width, 3), 200, np.uint8)
    candidate = reference.copy()
    candidate.reshape(-1, 3)[:changed] = (20, 40, 60)
    return candidate, reference


def test_diagnose_one_differing_pixel_explained_is_named_with_medium_confidence() -> None:
    candidate, reference = _images(1)
    found = diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": candidate}))
    assert [(d.bug, d.confidence) for d in found] == [("no-depth-test", "medium")]


def test_diagnose_few_differing_pixels_must_all_be_explained() -> None:
    candidate, reference = _images(diagnose.FEW_PIXELS - 1)
    picture = candidate.copy()
    picture.reshape(-1, 3)[0] = reference.reshape(-1, 3)[0]  # all but one explained
    assert diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": picture})) == []
    candidate, reference = _images(diagnose.FEW_PIXELS)  # enough pixels: the share decides
    picture = candidate.copy()
    picture.reshape(-1, 3)[0] = reference.reshape(-1, 3)[0]  # 7 of 8 explained: 0.875, medium
    found = diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": picture}))
    assert [(d.bug, d.confidence) for d in found] == [("no-depth-test", "medium")]


def test_diagnose_two_changes_that_explain_alike_are_both_named() -> None:
    candidate, reference = _images(40)
    pictures = {"no-depth-test": candidate, "reversed-depth-test": candidate}
    found = diagnose._depth_test(_evidence(candidate, reference, pictures))
    assert sorted(d.bug for d in found) == ["no-depth-test", "reversed-depth-test"]
    weaker = candidate.copy()
    weaker.reshape(-1, 3)[:4] = reference.reshape(-1, 3)[:4]  # explains 36 of 40: 0.9, not alike
    found = diagnose._depth_test(_evidence(candidate, reference, {**pictures, "reversed-depth-test": weaker}))
    assert [(d.bug, d.confidence) for d in found] == [("no-depth-test", "high")]


def test_diagnose_a_picture_equal_to_the_reference_explains_nothing() -> None:
    candidate, reference = _images(40)
    assert diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": reference})) == []


def test_diagnose_differences_within_the_pictures_rounding_need_a_picture_nearer_than_the_reference() -> None:
    """Where the candidate is off by no more than 2 LSB (a normal 1 % short), a picture explains a pixel beyond
    the stage's LSB only by coming nearer to the candidate than the reference does; it must do so on HIGH a share
    of them, and the diagnosis is medium."""
    reference = np.full((SCENE.height, SCENE.width, 3), 200, np.uint8)
    candidate = reference.copy()
    candidate.reshape(-1, 3)[:20] = 198  # 2 LSB off, the stage's LSB is 1
    nearer = candidate.copy()
    nearer.reshape(-1, 3)[:20] = 199  # within 1 LSB of the candidate, nearer than the reference
    found = diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": nearer}))
    assert [(d.bug, d.confidence) for d in found] == [("no-depth-test", "medium")]
    partly = nearer.copy()
    partly.reshape(-1, 3)[:2] = 200  # 18 of 20: 0.9, below HIGH
    assert diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": partly})) == []
    assert diagnose._depth_test(_evidence(candidate, reference, {"no-depth-test": reference})) == []
    few = reference.copy()
    few.reshape(-1, 3)[: diagnose.FEW_PIXELS - 1] = 198
    assert diagnose._depth_test(_evidence(few, reference, {"no-depth-test": few})) == []


def test_diagnose_shading_mistakes_are_named_by_their_pictures_and_alike_both() -> None:
    scene = load_scene(next(p for p in library_paths(["shading"]) if p.stem == "lab_fig10_combined"))
    reference = np.full((scene.height, scene.width, 3), 200, np.uint8)
    candidate = reference.copy()
    candidate.reshape(-1, 3)[:40] = (20, 40, 60)

    def evidence(pictures: dict[str, np.ndarray]) -> Any:
        def hypothesis(change: str) -> Frame | None:
            return Frame(color=pictures[change]) if change in pictures else None

        return diagnose.Evidence(scene, Frame(color=candidate), Frame(color=reference), 1, None, None, [], hypothesis)  # type: ignore[arg-type]

    found = diagnose._shading(evidence({"unnormalized-normals": candidate, "shading-not-clamped": reference}))
    assert [(d.bug, d.confidence) for d in found] == [("unnormalized-normals", "high")]
    found = diagnose._shading(evidence({"unnormalized-normals": candidate, "shading-not-clamped": candidate}))
    assert sorted(d.bug for d in found) == ["shading-not-clamped", "unnormalized-normals"]
    assert diagnose._shading(evidence({})) == []
    # Past 255 the colour-ratio test would read wrapping; it stays silent where a picture decides.
    reference[:] = (250, 255, 250)  # not the background (black): both drew there
    candidate[:] = reference
    candidate.reshape(-1, 3)[:40] = (20, 40, 60)
    wrapped = diagnose._factor(evidence({"shading-not-clamped": reference}))
    assert wrapped == []
    blind = dataclasses.replace(evidence({}), hypothesis=None)
    assert [d.bug for d in diagnose._factor(blind)] == ["shading-not-clamped"]


def _near_evidence(candidate: np.ndarray, reference: Frame) -> Any:
    scene = load_scene(next(p for p in library_paths(["projection"]) if p.stem == "near_plane_clipping"))
    return diagnose.Evidence(scene, Frame(color=candidate), reference, 1, None, None, [], None)  # type: ignore[arg-type]


def test_diagnose_near_clipping_names_a_clipped_triangle_drawn_wrong_and_nothing_else() -> None:
    """projection/near_plane_clipping's first triangle crosses the near plane: drawn wrong on much of its image,
    the rest right, it is named; a few of its pixels wrong (a crack along its fan) or the other triangle wrong
    too is another mistake."""
    from crosscheck.knobs import MODES
    from crosscheck.renderers.cpu import render_scene

    scene = load_scene(next(p for p in library_paths(["projection"]) if p.stem == "near_plane_clipping"))
    reference = render_scene(scene, MODES["gl-exact"])
    assert reference.primitive_id is not None
    cut = reference.primitive_id == 0
    assert cut.sum() > 100 and (reference.primitive_id == 1).any()
    background = np.array(scene.background, np.uint8)
    candidate = reference.color.copy()
    candidate[cut & (np.arange(scene.width)[None, :] % 2 == 0)] = background  # half of its image lost
    assert [d.bug for d in diagnose._near_clipping(_near_evidence(candidate, reference))] == ["no-near-clipping"]
    few = reference.color.copy()
    few[np.argwhere(cut)[:12].T.tolist()] = background  # a dozen of its pixels: no
    assert diagnose._near_clipping(_near_evidence(few, reference)) == []
    both = candidate.copy()
    both[reference.primitive_id == 1] = background  # the triangle in front of the near plane too: no
    assert diagnose._near_clipping(_near_evidence(both, reference)) == []


def test_the_shift_picture_moves_every_vertex_half_a_pixel_right_and_down() -> None:
    """The half-pixel shift's picture (crosscheck.hypotheses) draws the scene's points half a pixel right and
    down on screen, at their own depth, for every kind of camera of the library."""
    from crosscheck.hypotheses import _shifted_half_a_pixel
    from reports.geometry_oracle import to_view, window_positions

    cameras = {
        "perspective": "projection/far_plane_clipping",
        "orthographic": "projection/orthographic_cube",
        "look-at": "projection/look_at_torus",
    }
    points = np.random.default_rng(6).uniform(-1, 1, (50, 3)) + np.array([0.0, 0.0, 4.0])
    for kind, name in cameras.items():
        scene = load_scene(next(p for p in library_paths() if p.as_posix().endswith(f"{name}.toml")))
        if kind == "look-at":
            points = points - np.array([0.0, 0.0, 4.0]) + np.array(scene.camera.target)
        before = window_positions(to_view(points, scene.camera), scene.camera, scene.width, scene.height)
        moved = _shifted_half_a_pixel(scene, points)
        after = window_positions(to_view(moved, scene.camera), scene.camera, scene.width, scene.height)
        np.testing.assert_allclose(after - before, 0.5, atol=1e-9, err_msg=kind)
        np.testing.assert_allclose(to_view(moved, scene.camera)[:, 2], to_view(points, scene.camera)[:, 2], atol=1e-12)
