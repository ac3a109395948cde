"""The judge proves itself: `crosscheck selftest` on a few zoo renderers and stages (the whole zoo is
`crosscheck selftest`, minutes long). Every bug must be caught and diagnosed, every correct renderer pass."""

from __future__ import annotations

import pytest

from crosscheck.selftest import selftest
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl

CASES = {
    # In 3D the ties lie within llvmpipe's snapping of the exact edges: the picture of a strict fill rule names it.
    "crack": ("triangles", "shading", "extremes"),
    "correct-d3d": ("triangles", "interpolation", "shading"),
    "correct-gl": ("lines", "zbuffer"),
    "swapped-channels": ("triangles", "zbuffer"),
    "missing-line-endpoint": ("lines", "zbuffer"),  # a 3D segment: GL's diamond-exit rule drops the end too
    # In 3D the lab's snapped vertices fit a shift with few cracks; on a banded surface the background beyond the
    # silhouette is no band border (its neighbours inside, left undrawn, show the shift).
    "half-pixel-shift": ("triangles", "shading", "programmable", "projection"),
    "rows-flipped": ("interpolation",),
    "no-depth-test": ("zbuffer", "shading"),  # on a mesh: its faces drawn one at a time, composited
    "reversed-depth-test": ("projection",),
    "no-near-clipping": ("projection",),
    "unnormalized-normals": ("shading",),  # a triangle's normals 1 % short: 2 LSB, nearer the picture
    "shading-not-clamped": ("shading",),
}


@pytest.mark.parametrize("entry", CASES, ids=[f"{e}-{'+'.join(s)}" for e, s in CASES.items()])
def test_selftest_zoo_renderer_is_judged_right(entry: str) -> None:
    cells = selftest([entry], per_stage=1, jobs=1, platform=PLATFORM, stages=CASES[entry])
    assert cells, f"{entry}: no scene of {CASES[entry]} can show it"
    for cell in cells:
        if cell.correct:
            assert not cell.failed, f"{entry} on {cell.stage}: a correct renderer failed {cell.failed}"
        else:
            assert cell.caught, f"{entry} on {cell.stage}: missed on {set(cell.scenes) - set(cell.failed)}"
            assert cell.right, f"{entry} on {cell.stage}: diagnosed as {cell.diagnoses}, not {cell.bug}"
