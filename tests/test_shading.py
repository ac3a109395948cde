"""shading stage: the lab's Gouraud formula (question 8) against a numpy implementation."""

from __future__ import annotations

import numpy as np
import pytest

from cpu_renderer import LightParameters, ShadingParameters, shading


def reference(p, n, t, c, ka, kd, ks, ns, light, light_color):  # type: ignore[no-untyped-def]
    p, n, t, c, light = (np.asarray(v, float) for v in (p, n, t, c, light))
    u = (light - p) / np.linalg.norm(light - p)
    s = 2 * n.dot(u) * n - u
    spec = max(0.0, s.dot(t)) ** ns
    return np.clip(ka * c + kd * max(0.0, n.dot(u)) * c + ks * spec * np.asarray(light_color) / 255.0, 0, 255)


@pytest.mark.parametrize(
    "normal",
    [(0.0, 0.0, -1.0), (0.6, 0.0, -0.8), (0.0, -0.6, -0.8), (0.0, 0.0, 1.0)],
)
@pytest.mark.parametrize("light", [(0.0, -2.0, -10.0), (3.0, 0.0, 1.0)])
def test_shading_matches_numpy(normal: tuple[float, float, float], light: tuple[float, float, float]) -> None:
    p = (0.1, 0.2, 3.0)
    t = tuple(-np.asarray(p) / np.linalg.norm(p))
    got = shading(p, normal, t, (200, 40, 10), ShadingParameters(0.2, 0.9, 300, 50), LightParameters(light))
    assert got == pytest.approx(tuple(reference(p, normal, t, (200, 40, 10), 0.2, 0.9, 300, 50, light, (255,) * 3)))


def test_shading_terms_separately_and_clamped() -> None:
    p, n, t = (0.0, 0.0, 2.0), (0.0, 0.0, -1.0), (0.0, 0.0, -1.0)
    light = LightParameters((0.0, 0.0, -5.0), (255, 128, 0))  # straight in front: every cosine is 1
    assert shading(p, n, t, (100, 50, 20), ShadingParameters(1.0, 0.0, 0.0, 1.0), light) == (100.0, 50.0, 20.0)
    assert shading(p, n, t, (100, 50, 20), ShadingParameters(0.0, 0.5, 0.0, 1.0), light) == (50.0, 25.0, 10.0)
    assert shading(p, n, t, (100, 50, 20), ShadingParameters(0.0, 0.0, 100.0, 7.0), light) == pytest.approx(
        (100.0, 100.0 * 128 / 255, 0.0)
    )
    assert shading(p, n, t, (250, 250, 250), ShadingParameters(1.0, 1.0, 0.0, 1.0), light) == (255.0, 255.0, 255.0)


def test_shading_negative_cosines_clamp_and_zero_normal_is_ambient() -> None:
    light = LightParameters((0.0, 0.0, 10.0))  # behind the surface
    sha = ShadingParameters(0.2, 0.9, 0.0, 1.0)
    assert shading((0.0, 0.0, 2.0), (0.0, 0.0, -1.0), (0.0, 0.0, -1.0), (100, 100, 100), sha, light) == (
        pytest.approx((20.0, 20.0, 20.0))
    )
    assert shading((0.0, 0.0, 2.0), (0.0, 0.0, 0.0), (0.0, 0.0, -1.0), (100, 100, 100), sha, light) == (
        pytest.approx((20.0, 20.0, 20.0))
    )
    with pytest.raises(ValueError, match="finite and >= 0"):
        ShadingParameters(-1.0, 0.0, 0.0, 1.0)


def test_shading_wraps_past_255_only_when_asked() -> None:
    """saturate=False is the diagnoses' picture of a channel stored in 8 bits: past 255 it wraps modulo 256."""
    p, n, t = (0.0, 0.0, 2.0), (0.0, 0.0, -1.0), (0.0, 0.0, -1.0)
    light = LightParameters((0.0, 0.0, -5.0))  # every cosine is 1
    wrapping = ShadingParameters(1.0, 1.0, 0.0, 1.0, saturate=False)
    assert shading(p, n, t, (250, 100, 128), wrapping, light) == (500.0 % 256, 200.0, 256.0 % 256)
    assert shading(p, n, t, (250, 100, 128), ShadingParameters(1.0, 1.0, 0.0, 1.0), light) == (255.0, 200.0, 255.0)
    assert ShadingParameters(0.1, 0.2, 0.0, 1.0).saturate and ShadingParameters(0.1, 0.2, 0.0, 1.0).unit_normals


@pytest.mark.parametrize("per", ["vertex", "fragment"])
def test_lighting_uses_the_normals_as_given_only_when_asked(per: str) -> None:
    """unit_normals=False is the diagnoses' picture of normals never normalised: the same normals at half their
    length darken the lit triangle, which the renderer's own normalisation leaves as it was; per fragment the
    interpolated normal is used as it comes too."""
    import dataclasses

    from crosscheck.knobs import MODES
    from crosscheck.renderers.cpu import cpu_mesh, render_scene_3d
    from scenes import library_paths, load_scene
    from scenes.geometry import scene_geometry

    scene = load_scene(next(p for p in library_paths(["shading"]) if p.stem == "coloured_light_triangle"))
    knobs = dataclasses.replace(MODES["gl-exact"], shading=per)
    normals = scene_geometry(scene, cpu_mesh).normals

    def draw(normals: np.ndarray | None = None, unit_normals: bool = True) -> np.ndarray:
        geometry = None if normals is None else dataclasses.replace(scene_geometry(scene, cpu_mesh), normals=normals)
        frame = render_scene_3d(scene, knobs, geometry=geometry, unit_normals=unit_normals, outlines=False).frame
        return np.asarray(frame.color, np.int16)

    lit = draw()
    drawn = np.any(lit != np.array(scene.background), axis=2)
    assert np.abs(draw(normals=0.5 * normals) - lit).max() == 0  # normalised by the renderer
    as_given = np.abs(draw(normals=normals, unit_normals=False) - lit).max()
    if per == "vertex":
        assert as_given <= 1  # unit already: as they were
    else:
        assert as_given > 8  # interpolated unit normals are shorter than 1 inside the triangle: not renormalised
    halved = draw(normals=0.5 * normals, unit_normals=False)
    assert halved[drawn].mean() < lit[drawn].mean() - 20
