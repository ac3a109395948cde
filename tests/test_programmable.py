"""Programmable interpolation (lab part 6): each variant's formula, the template against its pointer wrappers,
the lab's step against its numpy oracle, and the scene keys. `pytest -k programmable` also runs the stage's
cross-check scenes (test_crosscheck_scenes)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cpu_renderer._core import (
    Color,
    ImageDrawable,
    TriangleFill,
    cartoon_color,
    interpolate,
    posterize_color,
)
from crosscheck.renderers.cpu import render_scene
from reference.oracle import OracleRenderer
from scenes import SceneError, library_paths, load_scene

RED, BLUE = (255, 0, 0), (0, 0, 255)


def test_programmable_linear_is_the_labs_interpolate_linear() -> None:
    for alpha in (0.0, 0.25, 0.5, 0.7, 1.0):
        expected = Color.interpolate_linear(Color(*RED), Color(*BLUE), alpha)
        assert interpolate("linear", RED, BLUE, alpha) == (expected.r, expected.g, expected.b)
    assert interpolate("linear", RED, BLUE, 0.5) == (128, 0, 128)  # 127.5 rounds to nearest


def test_programmable_step_switches_past_the_middle() -> None:
    assert interpolate("step", RED, BLUE, 0.0) == RED
    assert interpolate("step", RED, BLUE, 0.5) == RED  # alpha > 0.5 ? c1 : c0, so the middle keeps c0
    assert interpolate("step", RED, BLUE, 0.5000001) == BLUE
    assert interpolate("step", RED, BLUE, 1.0) == BLUE


def test_programmable_cartoon_quantises_the_intensity_into_bands() -> None:
    # Intensity max(r, g, b) = 200: band 200 * 4 // 256 = 3 of 4, whose brightest level is 255; the colour is
    # scaled by 255 / 200 and rounded: (255, 127.5 -> 128, 63.75 -> 64).
    assert cartoon_color((200, 100, 50), bands=4) == (255, 128, 64)
    # Intensity 100: band 1, level 255 * 2 // 4 = 127: (127, 63.5 -> 64, 31.75 -> 32).
    assert cartoon_color((100, 50, 25), bands=4) == (127, 64, 32)
    assert cartoon_color((63, 0, 0), bands=4) == (63, 0, 0)  # band 0's level is 63
    assert cartoon_color((0, 0, 0), bands=4) == (0, 0, 0)
    # The dark silhouette band: a quarter of the colour where <n, to camera> is below the threshold.
    assert cartoon_color((200, 100, 50), bands=4, silhouette=0.35, facing=0.2) == (50, 25, 12)
    assert cartoon_color((200, 100, 50), bands=4, silhouette=0.35, facing=0.35) == (255, 128, 64)
    # Every input maps onto one of the band levels (times its hue).
    levels = {cartoon_color((v, 0, 0), bands=5)[0] for v in range(1, 256)}
    assert levels == {255 * (k + 1) // 5 for k in range(5)}


def test_programmable_posterize_quantises_each_channel() -> None:
    assert posterize_color((200, 100, 50), bands=4) == (255, 85, 0)
    assert {posterize_color((v, v, v), bands=5)[0] for v in range(256)} == {0, 63, 127, 191, 255}


@pytest.mark.parametrize(("call", "message"), [
    (lambda: interpolate("cubic", RED, BLUE, 0.5), "unknown interpolator 'cubic'; expected linear, step"),
    (lambda: cartoon_color(RED, bands=1), "bands must be in 2..256, got 1"),
    (lambda: cartoon_color(RED, silhouette=1.5), "silhouette must be in 0..1"),
    (lambda: ImageDrawable(4, 4).set_interpolator("linear", dispatch="virtual"), "unknown dispatch 'virtual'"),
    (lambda: ImageDrawable(4, 4).set_interpolator("posterize", bands=300), "bands must be in 2..256, got 300"),
])  # fmt: skip
def test_programmable_bad_arguments_name_the_parameter(call: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()  # type: ignore[operator]


@pytest.mark.parametrize("name", ["linear", "step", "cartoon", "posterize"])
@pytest.mark.parametrize("fill", [TriangleFill.INCREMENTAL, TriangleFill.BARYCENTRIC])
def test_programmable_template_and_pointer_wrappers_draw_the_same(name: str, fill: TriangleFill) -> None:
    rng = np.random.default_rng(5)
    xy = rng.integers(0, 64, (40, 3, 2)).astype(np.int32)
    rgb = rng.integers(0, 256, (40, 3, 3), dtype=np.uint8)
    line_xy = rng.integers(-10, 74, (20, 2, 2)).astype(np.int32)
    line_rgb = rng.integers(0, 256, (20, 2, 3), dtype=np.uint8)
    images = []
    for dispatch in ("inlined", "function_pointer", "std_function"):
        image = ImageDrawable(64, 64)
        image.set_interpolator(name, bands=3, dispatch=dispatch)
        image.triangles(xy, rgb, fill)
        image.lines(line_xy, line_rgb)
        assert image.interpolator == name
        images.append(np.array(image.pixels))
    assert np.array_equal(images[0], images[1]) and np.array_equal(images[0], images[2])


def test_programmable_step_fills_by_the_labs_successive_interpolations() -> None:
    # A barycentric fill has no successive interpolations to step: the step draws by the incremental fill.
    def draw(fill: TriangleFill) -> np.ndarray:
        image = ImageDrawable(40, 40)
        image.set_interpolator("step")
        image.triangle((2, 2), (37, 8), (10, 37), RED, (0, 255, 0), BLUE, fill)
        return np.array(image.pixels)

    stepped = draw(TriangleFill.INCREMENTAL)
    assert np.array_equal(stepped, draw(TriangleFill.BARYCENTRIC))
    # Only the three vertex colours (and the white background) appear.
    colours = {tuple(c) for c in stepped.reshape(-1, 3)}
    assert colours <= {RED, (0, 255, 0), BLUE, (0, 0, 0)}


def test_programmable_step_segment_switches_once_at_its_middle() -> None:
    image = ImageDrawable(20, 5)
    image.set_interpolator("step")
    image.line((0, 2), (19, 2), RED, BLUE)  # alpha = x / 19: > 0.5 from x = 10
    row = [tuple(c) for c in np.array(image.pixels)[2]]
    assert row == [RED] * 10 + [BLUE] * 10


@pytest.mark.parametrize("path", library_paths(["programmable"]), ids=lambda p: p.stem)
def test_programmable_step_scenes_equal_the_numpy_oracle(path: Path) -> None:
    scene = load_scene(path)
    if scene.interpolator != "step":
        pytest.skip("cartoon and posterize are cross-checked against moderngl")
    cpu, oracle = render_scene(scene), OracleRenderer().render(scene)
    assert np.array_equal(cpu.color, oracle.color)
    assert np.array_equal(cpu.primitive_id, oracle.primitive_id)
    assert len({tuple(c) for c in cpu.color.reshape(-1, 3)}) > 3  # the scene draws several colours


def test_programmable_oracle_refuses_what_it_does_not_model() -> None:
    scene = load_scene(next(p for p in library_paths(["programmable"]) if p.stem == "cartoon_sphere"))
    support = OracleRenderer.supports(scene)
    ok, why = support.drawn, support.reason
    assert not ok and "step" in why
    with pytest.raises(ValueError, match="cartoon_sphere"):
        OracleRenderer().render(scene)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


HEAD_2D = '[scene]\nname = "p"\nstage = "programmable"\nsize = [10, 10]\n'
LINE_2D = "[[lines]]\nfrom = [0, 0]\nto = [9, 9]\ncolor = [1, 2, 3]\n"


@pytest.mark.parametrize(("body", "message"), [
    ('[programmable]\ninterpolator = "step"\n', "programmable.interpolator: 'step' is defined by the lab's successive"),
    ('[programmable]\ninterpolator = "cartoon"\n', "programmable.interpolator: 'cartoon' quantises"),
    ('[programmable]\ninterpolator = "sepia"\n', "programmable.interpolator: expected one of linear, step, cartoon"),
    ('[programmable]\ninterpolator = "linear"\nbands = 1\n', "programmable.bands"),
    ('[programmable]\ninterpolator = "linear"\nshade = 1\n', "programmable.shade: unknown key"),
])  # fmt: skip
def test_programmable_scene_errors_name_the_key(tmp_path: Path, body: str, message: str) -> None:
    with pytest.raises(SceneError, match=message):
        load_scene(_write(tmp_path, HEAD_2D + body + LINE_2D))


def test_programmable_scene_in_pixels_is_2d_and_with_a_camera_3d(tmp_path: Path) -> None:
    step = load_scene(
        _write(tmp_path, HEAD_2D + 'interpolation = "incremental"\n[programmable]\ninterpolator = "step"\n' + LINE_2D)
    )
    assert not step.is_3d and step.interpolator == "step" and not step.needs_depth
    cartoon = load_scene(
        _write(
            tmp_path,
            '[scene]\nname = "p"\nstage = "programmable"\nsize = [10, 10]\n[programmable]\ninterpolator = "cartoon"\n'
            "bands = 3\nsilhouette = 0.2\n[[triangles]]\nvertices = [[0, 0, 2], [1, 0, 2], [0, 1, 2]]\n"
            "color = [9, 9, 9]\n",
        )
    )
    assert cartoon.is_3d and cartoon.programmable is not None and cartoon.programmable.bands == 3


@pytest.mark.gl
def test_programmable_band_tolerance_catches_other_bands(moderngl_renderer: object) -> None:
    # Band borders one pixel off are excused, other bands are not: 3 bands against GL's 4 fail.
    import dataclasses

    from reports.compare import compare
    from reports.tolerance import tolerance_for

    scene = load_scene(next(p for p in library_paths(["programmable"]) if p.stem == "cartoon_sphere"))
    assert scene.programmable is not None
    other = dataclasses.replace(scene, programmable=dataclasses.replace(scene.programmable, bands=3))
    gl = moderngl_renderer.render(scene)  # type: ignore[attr-defined]
    assert compare(render_scene(scene), gl, "moderngl", scene, tolerance_for(scene)).passed
    result = compare(render_scene(other), gl, "moderngl", scene, tolerance_for(scene))
    assert not result.passed and "away from edges and band borders" in result.verdict_reason


@pytest.mark.parametrize("name", ["linear", "step", "cartoon", "posterize"])
def test_programmable_labs_template_signature_draws_as_the_named_program(name: str) -> None:
    # line<INTERP_COLOR> / triangle<INTERP_COLOR> (the lab's part 6 entry points) against set_interpolator.
    by_template, by_name = ImageDrawable(48, 48), ImageDrawable(48, 48)
    by_name.set_interpolator(name, bands=3)
    by_template.line_with(name, (2, 3), (45, 30), RED, BLUE, bands=3)
    by_name.line((2, 3), (45, 30), RED, BLUE)
    args = ((4, 40), (40, 44), (20, 6), RED, (0, 255, 0), BLUE, TriangleFill.INCREMENTAL)
    by_template.triangle_with(name, *args, bands=3)
    by_name.triangle(*args)
    assert np.array_equal(by_template.pixels, by_name.pixels)
    assert np.array_equal(by_template.primitive_ids, by_name.primitive_ids)
