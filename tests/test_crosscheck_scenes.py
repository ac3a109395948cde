"""Every library scene cross-checked against moderngl and pyrender; `pytest -k lines` selects a stage."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from crosscheck.renderers.cpu import render_scene
from reference.oracle import OracleRenderer
from reports.compare import SILHOUETTE_TOLERANCE, compare, silhouettes
from reports.tolerance import ORACLE_TOLERANCE, tolerance_for
from scenes import Tolerance, library_paths, load_scene

SCENES = library_paths()
IDS = [f"{p.parent.name}/{p.stem}" for p in SCENES]

pytestmark = pytest.mark.gl
# The median relative difference between pyrender's true depth and the lab's screen-space view z on the shading
# and mesh scenes, whose triangles each span little depth: measured up to 2.6e-3. (Large tilted triangles differ
# far more, by design: up to 5.7 on the median for the floor clipped at the far plane.)
PYRENDER_MEDIAN_DEPTH_ERROR = 3e-3


@pytest.mark.parametrize("path", SCENES, ids=IDS)
def test_crosscheck_against_moderngl(path: Any, moderngl_renderer: Any) -> None:
    scene = load_scene(path)
    support = moderngl_renderer.supports(scene)
    ok, why = support.drawn, support.reason
    if not ok:
        assert scene.interpolator == "step", why  # only the lab's step has no GL equivalent
        result = compare(render_scene(scene), OracleRenderer().render(scene), "oracle", scene, ORACLE_TOLERANCE)
        assert result.passed and result.differing == 0, result.verdict_reason
        return
    result = compare(render_scene(scene), moderngl_renderer.render(scene), "moderngl", scene, tolerance_for(scene))
    assert result.passed, result.verdict_reason
    assert result.classes["coverage"] == 0  # every coverage difference lies within a pixel of an edge


@pytest.mark.parametrize("path", SCENES, ids=IDS)
def test_crosscheck_against_pyrender(path: Any, pyrender_renderer: Any) -> None:
    scene = load_scene(path)
    support = pyrender_renderer.supports(scene)
    ok, why = support.drawn, support.reason
    if not ok:
        assert scene.stage == "programmable", why
        pytest.skip(why)
    cpu, reference = render_scene(scene), pyrender_renderer.render(scene)
    if scene.is_3d:  # pyrender's own lighting: its silhouette is judged, its depth measured
        result = compare(*silhouettes(cpu, reference), "pyrender", scene, SILHOUETTE_TOLERANCE, None, math.inf)
        # Depth in the same units: the true depth against the lab's screen-space view z agree to a few percent
        # on the median pixel (the lab's error grows with a triangle's depth range; see SILHOUETTE_TOLERANCE).
        assert result.depth is not None
        if scene.stage != "extremes":  # where GL draws what the lab draws, both depths are there to compare
            assert result.depth.compared > 0.5 * (cpu.primitive_id >= 0).sum()
        if scene.stage in ("shading", "mesh"):  # fine triangles: small depth range each
            assert float(np.nanmedian(result.depth.error_map)) < PYRENDER_MEDIAN_DEPTH_ERROR
    else:
        result = compare(cpu, reference, "pyrender", scene, tolerance_for(scene))
    assert result.passed, result.verdict_reason


@pytest.mark.parametrize("path", SCENES, ids=IDS)
def test_crosscheck_references_agree_with_each_other(path: Any, moderngl_renderer: Any, pyrender_renderer: Any) -> None:
    # Two independent GL paths on the same implementation: colours within 1 LSB of rounding; coverage equal but
    # at line endpoints that sit exactly on pixel centres, where the diamond-exit test is a tie that the two
    # paths' float transforms (moderngl: ours; pyrender: its camera matrices) may break differently.
    scene = load_scene(path)
    if not pyrender_renderer.supports(scene).drawn:
        pytest.skip("pyrender cannot draw the lab's programmable variants")
    if scene.is_3d:
        pytest.skip("3D stages: pyrender lights by its own model, so only its silhouette is compared (above)")
    a, b = moderngl_renderer.render(scene), pyrender_renderer.render(scene)
    result = compare(a, b, "pyrender", scene, Tolerance("edge", 1))
    assert result.passed, result.verdict_reason
    assert result.classes["coverage"] == result.classes["edge"] == 0


def test_crosscheck_lines_lab_segment_36_pixels_by_bresenham_35_in_gl(moderngl_renderer: Any) -> None:
    scene = load_scene(library_paths(["lines"])[[p.stem for p in library_paths(["lines"])].index("lab_fig3_constant")])
    cpu, gl = render_scene(scene), moderngl_renderer.render(scene)
    assert (cpu.primitive_id == 0).sum() == 36
    assert (gl.primitive_id == 0).sum() == 35
    assert cpu.primitive_id[32, 45] == 0 and gl.primitive_id[32, 45] == -1  # GL drops the last endpoint
    assert np.array_equal(gl.primitive_id >= 0, (cpu.primitive_id >= 0) & ~_at(cpu.primitive_id.shape, 45, 32))


def _at(shape: tuple[int, ...], x: int, y: int) -> np.ndarray:
    mask = np.zeros(shape, bool)
    mask[y, x] = True
    return mask


def test_crosscheck_triangles_lab_scanline_covers_a_superset_of_gl(moderngl_renderer: Any) -> None:
    for path in library_paths(["triangles"]):
        scene = load_scene(path)
        cpu, gl = render_scene(scene), moderngl_renderer.render(scene)
        assert not np.any((gl.primitive_id >= 0) & (cpu.primitive_id < 0)), scene.id


def test_crosscheck_gl_info_is_recorded(moderngl_renderer: Any) -> None:
    info = moderngl_renderer.info.as_dict()
    assert info["renderer"] and info["version"] and info["platform"] in ("egl", "osmesa") and info["cpu"]
