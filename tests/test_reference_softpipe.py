"""Both references draw every stage on Mesa's softpipe (GL 3.3, no doubles, no gl_PrimitiveID in a fragment
shader without a geometry shader, no multisampled renderbuffers): in a subprocess under softpipe's environment,
a few library scenes of each stage are drawn by moderngl and pyrender, and each image must cover about what
llvmpipe's covers here (softpipe's tie rule and unsnapped vertices move edge pixels only), with the same
primitive ids on most of it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from crosscheck.knobs import MODES, RenderKnobs
from scenes import load_scene
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[1]
SOFTPIPE_ENV = {"GALLIUM_DRIVER": "softpipe", "LIBGL_ALWAYS_SOFTWARE": "1"}
# One or two scenes a stage, 2D and 3D, lit, clipped, textured, programmable; each in the lab's mode, and two in
# gl-exact, where moderngl is handed the CPU renderer's clip coordinates.
CASES = [
    ("lines/lab_fig4_interpolated", "lab"),
    ("triangles/lab_flat", "lab"),
    ("interpolation/lab_rgb_barycentric", "lab"),
    ("zbuffer/lines_through_triangles", "lab"),
    ("projection/near_plane_clipping", "lab"),
    ("projection/perspective_cube", "gl-exact"),
    ("shading/lab_fig10_combined", "lab"),
    ("mesh/procedural_torus_cube", "lab"),
    ("mesh/back_face_culling", "gl-exact"),
    ("programmable/cartoon_sphere", "lab"),
    ("texture/quad_bilinear_png", "lab"),
    ("extremes/near_plane_limits", "lab"),
]
IDS = [f"{scene}-{mode}" for scene, mode in CASES]
# softpipe moves edge pixels only: its drawn area and ids stay this close to llvmpipe's.
MIN_SHARE = 0.9
# The ids differ beyond a pixel's neighbour only where the lab's snapping made mesh faces overlap at equal depth
# (GL_LESS keeps whichever the tie rule let draw first) or a sliver a pixel wide moved: 1% of the torus and cube.
ID_SHARE = 0.98

# Run under softpipe: draws every case with both references and saves colour and ids per (case, renderer).
_DRAW = """
import json, sys
import numpy as np
from crosscheck.knobs import MODES
from crosscheck.renderers import RendererConfig, create_renderer
from scenes import load_scene
platform, out, cases = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
renderers = {name: create_renderer(name, RendererConfig(platform)) for name in ("moderngl", "pyrender")}
for index, (path, mode) in enumerate(cases):
    scene = load_scene(path)
    for name, renderer in renderers.items():
        if renderer.supports(scene).drawn:
            frame = renderer.render(scene, knobs=MODES[mode])
            np.savez(f"{out}/{index}-{name}.npz", color=frame.color, primitive_id=frame.primitive_id)
print(json.dumps({name: r.info.as_dict() for name, r in renderers.items()}))
# pyrender first: after moderngl's EGL context is released, pyrender's GL objects can no longer be deleted.
for name in ("pyrender", "moderngl"):
    renderers[name].release()
"""


@pytest.fixture(scope="module")
def softpipe_frames(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("softpipe")
    cases = [(str(ROOT / "scenes" / f"{scene}.toml"), mode) for scene, mode in CASES]
    env = {**os.environ, **SOFTPIPE_ENV, "PYOPENGL_PLATFORM": PLATFORM}
    process = subprocess.run(
        [sys.executable, "-c", _DRAW, PLATFORM, str(out), json.dumps(cases)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert process.returncode == 0, process.stderr[-3000:]
    info: dict[str, Any] = json.loads(process.stdout.strip().splitlines()[-1])
    if info["moderngl"]["renderer"] != "softpipe":
        pytest.skip(f"softpipe is not available here (GL_RENDERER {info['moderngl']['renderer']!r})")
    return out, info


def test_reference_softpipe_runs_on_softpipe(softpipe_frames: tuple[Path, dict[str, Any]]) -> None:
    _, info = softpipe_frames
    assert info["pyrender"]["renderer"] == "softpipe" and info["pyrender"]["version"].startswith("3.3")
    assert info["moderngl"]["profile"]["glsl_version"] == 330  # the 3.30 path was taken


@pytest.mark.parametrize(("index", "case"), list(enumerate(CASES)), ids=IDS)
def test_reference_softpipe_draws_where_llvmpipe_does(
    index: int,
    case: tuple[str, str],
    softpipe_frames: tuple[Path, dict[str, Any]],
    moderngl_renderer: Any,
    pyrender_renderer: Any,
) -> None:
    out, _ = softpipe_frames
    scene = load_scene(ROOT / "scenes" / f"{case[0]}.toml")
    knobs: RenderKnobs = MODES[case[1]]
    for name, renderer in (("moderngl", moderngl_renderer), ("pyrender", pyrender_renderer)):
        if not renderer.supports(scene).drawn:
            assert not (out / f"{index}-{name}.npz").exists()
            continue
        here = renderer.render(scene, knobs=knobs)
        soft = np.load(out / f"{index}-{name}.npz")
        drawn_here, drawn_soft = here.primitive_id != -1, soft["primitive_id"] != -1
        assert drawn_here.any(), f"{scene.id}: llvmpipe's {name} image is blank"
        # Drawn, and drawn in colour: softpipe dropped no draw (blank images) nor lost the ids.
        assert (drawn_soft & drawn_here).sum() >= MIN_SHARE * drawn_here.sum(), f"{scene.id}: {name}"
        background = np.array(scene.background, np.uint8)
        coloured = np.any(soft["color"] != background, axis=2)
        assert (coloured & drawn_here).sum() >= MIN_SHARE * (np.any(here.color != background, axis=2)).sum()
        # The ids are right (not shifted, not lost): each one softpipe wrote is llvmpipe's there or at a
        # neighbour (an edge pixel that the other tie rule gives to the triangle across the edge).
        near = _in_neighbourhood(soft["primitive_id"], here.primitive_id) & drawn_soft & drawn_here
        assert near.sum() >= ID_SHARE * (drawn_soft & drawn_here).sum(), f"{scene.id}: {name} primitive ids"


def _in_neighbourhood(ids: np.ndarray, around: np.ndarray) -> np.ndarray:
    """Where ids[y, x] equals `around` at (y, x) or one of its eight neighbours."""
    padded = np.pad(around, 1, constant_values=-1)
    height, width = ids.shape
    found = np.zeros(ids.shape, bool)
    for dy in range(3):
        for dx in range(3):
            found |= padded[dy : dy + height, dx : dx + width] == ids
    return found


def test_reference_softpipe_samples_a_texture_off_the_centre_legally(tmp_path: Path) -> None:
    """softpipe, in gl-exact, samples the quad's top row of texture/uv_outside_repeat as at the quad's edge (its
    centres lie 0.047 px inside it), across GL_REPEAT's seam: up to 49 LSB off the centre's texel on 5 pixels. A
    driver with its own subpixel grid may (reports.classify.SAMPLE_POSITION_SLACK): the scene passes, and the
    verdict counts those pixels."""
    env = {**os.environ, **SOFTPIPE_ENV}
    scene = ROOT / "scenes" / "texture" / "uv_outside_repeat.toml"
    command = [sys.executable, "-m", "crosscheck", "run", "--platform", PLATFORM, "--mode", "gl-exact"]
    command += ["--reference", "moderngl", "--scene", str(scene), "--out", str(tmp_path / "out")]
    process = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    if results["gl"]["renderer"] != "softpipe":
        pytest.skip("softpipe is not available here")
    assert process.returncode == 0, process.stdout[-3000:]
    verdict = results["scenes"][0]["references"]["moderngl"]["verdict"]
    assert "bilinear texels within the texture's variation" in verdict, verdict
    assert "softpipe's rasterizer: judged by the stage's conformance model" in verdict
