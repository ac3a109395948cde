"""The real CPU renderer as the zoo's candidates need it: the correct image (gl-exact) and outlines. A 3D scene
drawn from geometry a candidate has changed, or one primitive at a time (for the candidates that get the depth
test wrong), is crosscheck.renderers.cpu_drawer's. The zoo is candidates, not the judge: it may use the renderer
under test freely."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.renderers.cpu import render_scene, render_scene_3d
from crosscheck.renderers.cpu_drawer import GL_EXACT, Pixels
from scenes.model import Scene

# The zoo draws as llvmpipe does (GL_EXACT): its correct candidate is the project's renderer in gl-exact mode.


def correct_image(scene: Scene) -> Pixels:
    """The correct candidate's image: the CPU renderer in gl-exact mode."""
    return np.array(render_scene(scene, GL_EXACT).color, np.uint8)


def correct_frame(scene: Scene) -> Frame:
    return render_scene(scene, GL_EXACT)


def outlines(scene: Scene) -> npt.NDArray[np.float64]:
    """The clipped outline of every 3D primitive in pixels [P, 9, 2] (NaN where nothing was drawn)."""
    return render_scene_3d(scene, GL_EXACT).outlines
