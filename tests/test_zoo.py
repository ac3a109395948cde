"""The bug zoo (crosscheck.zoo): every candidate runs as a subprocess exactly as a student's program, writes an
image of the scene's size, and makes its one mistake, in the mistake's shape, and no other."""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from cpu_renderer.io import load_image
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import render_scene
from crosscheck.zoo import ZOO
from crosscheck.zoo.scene_json import load_candidate_scene, scene_from_resolved
from scenes.loader import LIBRARY, SceneError, library_paths, load_scene
from scenes.model import STAGES, Scene

ROOT = Path(__file__).resolve().parent.parent
Pixels = npt.NDArray[np.uint8]

# Per entry, one or two small library scenes of its stages that show its mistake.
RUNS: dict[str, tuple[str, ...]] = {
    "correct-gl": ("triangles/fan", "zbuffer/draw_order"),
    "correct-d3d": ("triangles/fan", "interpolation/mixed_incremental"),
    "crack": ("triangles/fan", "mesh/back_face_culling"),
    "half-pixel-shift": ("triangles/lab_flat", "projection/perspective_cube"),
    "swapped-channels": ("lines/lab_fig4_interpolated",),
    "rows-flipped": ("triangles/fan",),
    "missing-line-endpoint": ("lines/octants", "zbuffer/lines_through_triangles"),
    "missing-first-pixel": ("lines/lab_fig4_interpolated",),
    "no-depth-test": ("zbuffer/draw_order",),
    "reversed-depth-test": ("zbuffer/lab_fig8_three_triangles",),
    "no-near-clipping": ("projection/near_plane_clipping",),
    "unnormalized-normals": ("shading/lab_fig10_diffuse",),
    "texture-v-not-flipped": ("texture/quad_nearest_ppm",),
    "back-face-culling-wrong-winding": ("mesh/back_face_culling",),
    "shading-not-clamped": ("shading/lab_fig10_combined",),
    "wrong-interpolation": ("programmable/cartoon_sphere",),  # where it shows beyond 1 LSB: the bands
    "affine-interpolation": ("texture/floor_perspective",),
}
CASES = [(name, scene) for name, scenes in RUNS.items() for scene in scenes]
JSON_CASES = [("correct-gl", "interpolation/mixed_incremental"), ("crack", "interpolation/shared_edge_colors")]


def _case_id(case: tuple[str, str]) -> str:
    return f"zoo-{case[0]}-{case[1]}"


@cache
def scene_of(scene_id: str) -> Scene:
    return load_scene(LIBRARY / f"{scene_id}.toml")


@cache
def correct(scene_id: str) -> Pixels:
    return np.asarray(render_scene(scene_of(scene_id), MODES["gl-exact"]).color, np.uint8)


def _run(name: str, scene_arg: Path, out: Path) -> subprocess.CompletedProcess[str]:
    argv = [sys.executable, "-m", "crosscheck.zoo", name, str(scene_arg), str(out)]
    return subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=120, check=False)


@pytest.fixture(scope="module")
def images(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str, str], Pixels | str]:
    """Every run of RUNS (the scene file, `{scene}`) and JSON_CASES (`{scene_json}`), as a candidate: a
    subprocess each, a few at a time. The image, or the candidate's stderr when it failed."""
    folder = tmp_path_factory.mktemp("zoo")

    def one(job: tuple[str, str, str]) -> Pixels | str:
        name, scene_id, how = job
        key = f"{name}-{scene_id.replace('/', '-')}-{how}"
        scene_arg = LIBRARY / f"{scene_id}.toml"
        if how == "json":
            scene_arg = folder / f"{key}.json"
            scene_arg.write_text(json.dumps(scene_of(scene_id).resolved()), encoding="utf-8")
        out = folder / f"{key}.png"
        done = _run(name, scene_arg, out)
        if done.returncode != 0:
            return f"exit {done.returncode}: {done.stderr}"
        return np.asarray(load_image(out), np.uint8)

    # One run per entry as a subprocess (its first scene); its other scenes are drawn in this process.
    jobs = [(n, scenes[0], "toml") for n, scenes in RUNS.items()] + [(n, s, "json") for n, s in JSON_CASES]
    with ThreadPoolExecutor(max_workers=4) as pool:
        return dict(zip(jobs, pool.map(one, jobs), strict=True))


def _image(images: dict[tuple[str, str, str], Pixels | str], name: str, scene_id: str, how: str = "toml") -> Pixels:
    result = images[(name, scene_id, how)]
    assert not isinstance(result, str), result
    scene = scene_of(scene_id)
    assert result.shape == (scene.height, scene.width, 3)
    return result


def _differing(a: Pixels, b: Pixels) -> npt.NDArray[np.bool_]:
    return np.asarray((a != b).any(axis=2), bool)


def _ties_2d(scene: Scene, horizontal_only: bool = False) -> npt.NDArray[np.bool_]:
    """Pixels whose centre lies exactly on an edge of a triangle (inside the closed triangle), from the scene's
    own integer geometry: the lab's vertex (x, y) is the centre of pixel (x, y)."""
    j, i = np.mgrid[0 : scene.height, 0 : scene.width].astype(np.int64)
    ties = np.zeros((scene.height, scene.width), bool)
    for t in scene.triangles:
        v = [(int(x), int(y)) for x, y in t.vertices]
        edges = []
        for k in range(3):
            (xa, ya), (xb, yb) = v[k], v[(k + 1) % 3]
            edges.append(((xb - xa) * (j - ya) - (yb - ya) * (i - xa), ya == yb))
        values = [e for e, _ in edges]
        closed = np.all([e >= 0 for e in values], axis=0) | np.all([e <= 0 for e in values], axis=0)
        on_edge = np.any([(e == 0) & (horizontal or not horizontal_only) for e, horizontal in edges], axis=0)
        area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1])
        if area != 0:
            ties |= closed & on_edge
    return ties


# --- the registry -------------------------------------------------------------------------------------------


def test_zoo_registry_is_complete() -> None:
    required = {
        "correct-gl", "correct-d3d", "crack", "half-pixel-shift", "swapped-channels", "missing-line-endpoint",
        "missing-first-pixel", "no-depth-test", "reversed-depth-test", "no-near-clipping", "unnormalized-normals",
        "texture-v-not-flipped", "rows-flipped", "shading-not-clamped", "wrong-interpolation",
    }  # fmt: skip
    assert required <= set(ZOO)
    assert set(RUNS) == set(ZOO), "every entry runs as a candidate in this file"
    for name, entry in ZOO.items():
        assert entry.name == name
        assert entry.description.endswith(".") and entry.description.count(". ") == 0, name
        assert set(entry.stages) <= set(STAGES), name
        assert entry.correct == (entry.bug is None), name
        if not entry.correct:
            assert entry.stages and entry.expected_diagnosis, name
        for scene_id in RUNS[name]:
            if name != "correct-gl":
                assert scene_id.split("/")[0] in entry.stages, (name, scene_id)


def test_zoo_list_names_every_entry() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "crosscheck.zoo", "--list"], cwd=ROOT, capture_output=True, text=True, check=True
    )
    listed = {line.split()[0] for line in done.stdout.splitlines() if line and not line.startswith(" ")}
    assert listed == set(ZOO)


def test_zoo_bad_name_and_scene_exit_2(tmp_path: Path) -> None:
    done = _run("no-such-bug", LIBRARY / "triangles/fan.toml", tmp_path / "out.png")
    assert done.returncode == 2 and "unknown zoo candidate 'no-such-bug'" in done.stderr
    bad = tmp_path / "bad.json"
    bad.write_text('{"scene": {}}', encoding="utf-8")
    done = _run("correct-gl", bad, tmp_path / "out.png")
    assert done.returncode == 2 and "cannot read the scene" in done.stderr


@pytest.mark.parametrize("path", library_paths(), ids=lambda p: f"zoo-json-{p.parent.name}/{p.stem}")
def test_zoo_resolved_json_round_trips(path: Path) -> None:
    try:
        scene = load_scene(path)
    except SceneError as error:  # a CGAL mesh not fetched
        pytest.skip(str(error))
    data = json.loads(json.dumps(scene.resolved()))
    assert scene_from_resolved(data).resolved() == data


def test_zoo_visible_on_says_where_a_mistake_cannot_show() -> None:
    lines = scene_of("lines/octants")
    assert not ZOO["no-depth-test"].visible_on(lines)  # 2D: no depth test to get wrong
    assert not ZOO["texture-v-not-flipped"].visible_on(scene_of("zbuffer/draw_order"))
    assert not ZOO["no-near-clipping"].visible_on(scene_of("projection/perspective_cube"))
    assert not ZOO["correct-gl"].visible_on(lines)
    assert not ZOO["crack"].visible_on(scene_of("triangles/degenerate"))
    # Incremental for barycentric differs by 1 LSB of rounding in gl-exact (the stage allows 1): no judge may fail
    # it; a nearest texel flipped on a texel boundary is either texel; quantised bands amplify it past a band.
    wrong = ZOO["wrong-interpolation"]
    assert not wrong.visible_on(scene_of("interpolation/lab_rgb_barycentric"))
    assert not wrong.visible_on(scene_of("texture/floor_affine"))
    assert wrong.visible_on(scene_of("programmable/cartoon_sphere"))


# --- every candidate, as a candidate --------------------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_zoo_candidate_writes_its_image(
    case: tuple[str, str], images: dict[tuple[str, str, str], Pixels | str]
) -> None:
    name, scene_id = case
    entry = ZOO[name]
    first = scene_id == RUNS[name][0]
    image = _image(images, name, scene_id) if first else entry.draw(scene_of(scene_id))
    if name == "correct-gl":
        np.testing.assert_array_equal(image, correct(scene_id))
        return
    assert entry.visible_on(scene_of(scene_id))
    assert _differing(image, correct(scene_id)).any(), f"{name} draws {scene_id} as the correct renderer does"
    if first:
        np.testing.assert_array_equal(image, entry.draw(scene_of(scene_id)))


@pytest.mark.parametrize("case", JSON_CASES, ids=lambda c: f"zoo-{c[0]}-{c[1]}-json")
def test_zoo_candidate_reads_resolved_json(
    case: tuple[str, str], images: dict[tuple[str, str, str], Pixels | str]
) -> None:
    name, scene_id = case
    np.testing.assert_array_equal(_image(images, name, scene_id, how="json"), ZOO[name].draw(scene_of(scene_id)))


def test_zoo_candidate_through_the_harness() -> None:
    from crosscheck.candidate import run_candidate

    scene = scene_of("lines/lab_fig4_interpolated")
    frame = run_candidate(f"{sys.executable} -m crosscheck.zoo swapped-channels {{scene_json}} {{out}}", scene, 60)
    np.testing.assert_array_equal(frame.color, correct("lines/lab_fig4_interpolated")[:, :, ::-1])


# --- the shape of each mistake ----------------------------------------------------------------------------------


@pytest.mark.parametrize("path", library_paths(["triangles"]), ids=lambda p: f"zoo-correct-d3d-triangles/{p.stem}")
def test_zoo_d3d_differs_only_on_horizontal_edges(path: Path) -> None:
    scene = load_scene(path)
    differing = _differing(ZOO["correct-d3d"].draw(scene), correct(f"triangles/{path.stem}"))
    assert not (differing & ~_ties_2d(scene, horizontal_only=True)).any()
    if path.stem == "fan":
        assert differing.any()


@pytest.mark.parametrize("path", library_paths(["triangles"]), ids=lambda p: f"zoo-crack-triangles/{p.stem}")
def test_zoo_crack_only_uncovers_edge_centres(path: Path) -> None:
    scene = load_scene(path)
    image = ZOO["crack"].draw(scene)
    differing = _differing(image, correct(f"triangles/{path.stem}"))
    assert not (differing & ~_ties_2d(scene)).any()
    if path.stem in ("fan", "shared_edge"):
        assert differing.any()


def test_zoo_crack_interpolation_shared_edge() -> None:
    image = _image_in_process("crack", "interpolation/shared_edge_colors")
    differing = _differing(image, correct("interpolation/shared_edge_colors"))
    assert differing.any() and not (differing & ~_ties_2d(scene_of("interpolation/shared_edge_colors"))).any()
    # On a shared edge neither triangle covers the centre: it shows the background.
    assert (image[differing] == np.array(scene_of("interpolation/shared_edge_colors").background)).all()


def _image_in_process(name: str, scene_id: str) -> Pixels:
    return ZOO[name].draw(scene_of(scene_id))


def test_zoo_swapped_channels_and_rows_flipped_shapes(images: dict[tuple[str, str, str], Pixels | str]) -> None:
    swapped = _image(images, "swapped-channels", "lines/lab_fig4_interpolated")
    np.testing.assert_array_equal(swapped, correct("lines/lab_fig4_interpolated")[:, :, ::-1])
    flipped = _image(images, "rows-flipped", "triangles/fan")
    np.testing.assert_array_equal(flipped, correct("triangles/fan")[::-1])


@pytest.mark.parametrize(
    ("name", "end", "scene_id"),
    [
        ("missing-line-endpoint", 1, "lines/octants"),
        ("missing-line-endpoint", 1, "lines/axis_and_diagonal"),
        ("missing-first-pixel", 0, "lines/lab_fig4_interpolated"),
        ("missing-first-pixel", 0, "lines/axis_and_diagonal"),
    ],
    ids=lambda v: str(v),
)
def test_zoo_line_end_missing_one_pixel_per_line(name: str, end: int, scene_id: str) -> None:
    scene = scene_of(scene_id)
    image = _image_in_process(name, scene_id)
    differing = _differing(image, correct(scene_id))
    ends = np.zeros_like(differing)
    for line in scene.lines:
        x, y = (line.start, line.end)[end]
        if 0 <= x < scene.width and 0 <= y < scene.height:
            ends[y, x] = True
    assert differing.any() and not (differing & ~ends).any()
    assert differing.sum() <= len(scene.lines)
    # The lost pixel shows what lies beneath: here, the background.
    assert (image[differing] == np.array(scene.background)).all()


def test_zoo_missing_line_endpoint_3d_lines() -> None:
    scene_id = "zbuffer/lines_through_triangles"
    differing = _differing(_image_in_process("missing-line-endpoint", scene_id), correct(scene_id))
    assert 1 <= differing.sum() <= len(scene_of(scene_id).lines_3d)


def test_zoo_half_pixel_shift_moves_only_edges() -> None:
    scene_id = "triangles/lab_flat"
    image, good = _image_in_process("half-pixel-shift", scene_id), correct(scene_id)
    differing = _differing(image, good)
    # A flat triangle keeps its inside: only pixels next to a colour change of the correct image move.
    padded = np.pad(good, ((1, 1), (1, 1), (0, 0)), mode="edge")
    edge = np.zeros(differing.shape, bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            edge |= (padded[dy : dy + good.shape[0], dx : dx + good.shape[1]] != good).any(axis=2)
    assert differing.any() and not (differing & ~edge).any()


def test_zoo_depth_test_mistakes_change_the_winner() -> None:
    scene_id = "zbuffer/draw_order"
    scene, good = scene_of(scene_id), correct(scene_id)
    painter = _image_in_process("no-depth-test", scene_id)
    farthest = _image_in_process("reversed-depth-test", scene_id)
    background = np.array(scene.background)
    # Same coverage, other colours where primitives overlap.
    for image in (painter, farthest):
        assert ((image == background).all(axis=2) == (good == background).all(axis=2)).all()
        assert _differing(image, good).any()


def test_zoo_wrong_interpolation_changes_colours_not_coverage() -> None:
    scene_id = "interpolation/lab_rgb_barycentric"
    image, good = _image_in_process("wrong-interpolation", scene_id), correct(scene_id)
    background = np.array(scene_of(scene_id).background)
    assert ((image == background).all(axis=2) == (good == background).all(axis=2)).all()
    assert _differing(image, good).any()


def test_zoo_shading_mistakes_are_large() -> None:
    for name, scene_id in (
        ("unnormalized-normals", "shading/lab_fig10_diffuse"),
        ("shading-not-clamped", "shading/lab_fig10_combined"),
    ):
        error = np.abs(_image_in_process(name, scene_id).astype(int) - correct(scene_id).astype(int))
        assert error.max() > 64, name


def test_zoo_correct_gl_reads_json_as_the_loader(tmp_path: Path) -> None:
    scene = scene_of("texture/floor_perspective")
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene.resolved()), encoding="utf-8")
    np.testing.assert_array_equal(
        ZOO["correct-gl"].draw(load_candidate_scene(path)), correct("texture/floor_perspective")
    )


def test_zoo_d3d_rule_keeps_a_subpixel_mesh_whole() -> None:
    """extremes/subpixel_mesh snaps a row of latitude edges onto pixel centres; under the D3D rule the triangles
    below them take those centres, though they draw no pixel alone (the zoo once painted them background: a
    crack the judge rightly failed). The correct D3D renderer draws every pixel GL draws, within the stage's
    LSB of GL's colour there (the same surface across the shared edge)."""
    scene = load_scene(next(p for p in library_paths(["extremes"]) if p.stem == "subpixel_mesh"))
    gl = np.asarray(render_scene(scene, MODES["gl-exact"]).color, np.int16)
    d3d = np.asarray(ZOO["correct-d3d"].draw(scene), np.int16)
    background = np.array(scene.background)
    drawn_gl, drawn_d3d = (np.any(image != background, axis=2) for image in (gl, d3d))
    assert np.array_equal(drawn_gl, drawn_d3d)
    from crosscheck.zoo.ties import changed_pixels

    changed, _ = changed_pixels(scene, "d3d")
    assert len(changed) >= 20  # the rule does change the owners of a row of centres here
