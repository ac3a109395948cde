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
