"""pyrender as a second, independent OpenGL reference where its model coincides with ours (unlit vertex colours).

pyrender draws with its own shaders, camera and buffers. Two of its defaults differ from the model under test
and are set here, openly: it renders with 4x multisampling (we sample once per pixel, at its centre), so
GL_MULTISAMPLE stays disabled; and it depth-tests every draw (we paint in order), so each primitive is placed
nearer the orthographic camera than the one drawn before it, which reproduces the painter's order exactly.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any

import numpy as np

from cpu_renderer.frame import Frame
from reference.context import APT_PACKAGES, GLInfo, GLUnavailableError, cpu_name, mesa_variables
from scenes.model import Scene


def _import_pyrender(platform: str) -> Any:
    current = os.environ.get("PYOPENGL_PLATFORM")
    if "OpenGL" in sys.modules and current != platform:
        raise GLUnavailableError(
            f"PyOpenGL was already imported for platform {current!r}; pyrender needs {platform!r} "
            "(set PYOPENGL_PLATFORM before anything imports OpenGL)"
        )
    os.environ["PYOPENGL_PLATFORM"] = platform
    try:
        import pyrender
        import pyrender.renderer
        from OpenGL.GL import GL_MULTISAMPLE, glDisable
    except Exception as error:
        raise GLUnavailableError(f"cannot import pyrender on {platform}: {error}") from error
    enable = pyrender.renderer.glEnable
    if not getattr(enable, "_single_sample", False):
        # GL_MULTISAMPLE is on by default, so pyrender's request to enable it becomes a disable.
        def single_sample_enable(capability: int) -> None:
            if capability == GL_MULTISAMPLE:
                glDisable(GL_MULTISAMPLE)
            else:
                enable(capability)

        single_sample_enable._single_sample = True  # type: ignore[attr-defined]
        pyrender.renderer.glEnable = single_sample_enable
    return pyrender


class PyrenderRenderer:
    """Draws 2D scenes as unlit vertex-coloured meshes under an orthographic camera."""

    name = "pyrender"

    def __init__(self, platform: str = "egl") -> None:
        self.platform = platform
        self._pyrender = _import_pyrender(platform)
        self._renderer: Any = None  # one context per process: pyrender's EGL teardown ends the display

    @staticmethod
    def supports(scene: Scene) -> tuple[bool, str]:
        if scene.needs_depth:
            return False, f"pyrender's model does not coincide with stage {scene.stage!r} yet"
        return True, ""

    def _offscreen(self, size: tuple[int, int]) -> Any:
        if self._renderer is None:
            try:
                self._renderer = self._pyrender.OffscreenRenderer(*size)
            except Exception as error:
                raise GLUnavailableError(
                    f"pyrender cannot create an offscreen context on {self.platform} ({error}); "
                    f"install it with: apt-get install {APT_PACKAGES[self.platform]}"
                ) from error
        self._renderer.viewport_width, self._renderer.viewport_height = size
        return self._renderer

    @property
    def info(self) -> GLInfo:
        """The implementation behind pyrender's own context (queried through PyOpenGL while it is current)."""
        from OpenGL.GL import GL_RENDERER, GL_VENDOR, GL_VERSION, glGetString

        renderer = self._offscreen((1, 1))
        renderer._platform.make_current()

        def text(name: int) -> str:
            value = glGetString(name)
            return value.decode() if isinstance(value, bytes) else str(value)

        return GLInfo(self.platform, text(GL_VENDOR), text(GL_RENDERER), text(GL_VERSION), mesa_variables(), cpu_name())

    def render(self, scene: Scene) -> Frame:
        ok, why = self.supports(scene)
        if not ok:
            raise NotImplementedError(f"{scene.id}: {why}")
        pr = self._pyrender
        width, height = scene.size
        started = time.perf_counter()
        count = scene.primitive_count
        world = pr.Scene(bg_color=[c / 255.0 for c in scene.background] + [1.0], ambient_light=[1.0, 1.0, 1.0])
        nodes = []
        xy, rgb = scene.triangle_arrays()
        line_xy, line_rgb = scene.line_arrays()
        material = pr.MetallicRoughnessMaterial(baseColorFactor=[1.0, 1.0, 1.0, 1.0], doubleSided=True)
        shapes = [(p, c, pr.constants.GLTF.TRIANGLES) for p, c in zip(xy, rgb, strict=True)]
        shapes += [(p, c, pr.constants.GLTF.LINES) for p, c in zip(line_xy, line_rgb, strict=True)]
        for primitive_id, (points, colors, mode) in enumerate(shapes):
            # Lab pixel (x, y) is the centre of pixel (x, y): world (x + 1/2 - W/2, H/2 - y - 1/2), and primitive
            # i at z = i so that later primitives are nearer the camera.
            positions = np.zeros((len(points), 3), dtype=np.float32)
            positions[:, 0] = points[:, 0] + 0.5 - width / 2.0
            positions[:, 1] = height / 2.0 - points[:, 1] - 0.5
            positions[:, 2] = float(primitive_id)
            if mode == pr.constants.GLTF.TRIANGLES and _signed_area(positions) < 0:
                # pyrender culls back faces in its segmentation pass whatever the material says: wind every
                # triangle counter-clockwise (the order of a triangle's vertices does not change its coverage).
                positions, colors = positions[[0, 2, 1]], colors[[0, 2, 1]]
            vertex_colors = np.hstack([colors / 255.0, np.ones((len(points), 1))]).astype(np.float32)
            primitive = pr.Primitive(positions=positions, color_0=vertex_colors, mode=mode, material=material)
            nodes.append(world.add(pr.Mesh([primitive])))
        camera = pr.OrthographicCamera(xmag=width / 2.0, ymag=height / 2.0, znear=0.5, zfar=count + 1.0)
        world.add(camera, pose=np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, count + 0.5], [0, 0, 0, 1]], float))
        renderer = self._offscreen((width, height))
        color, _ = renderer.render(world, flags=pr.RenderFlags.FLAT)
        draw_time = time.perf_counter() - started
        # A second pass in segmentation mode (single-sampled by pyrender itself) gives each pixel's primitive.
        seg_map = {node: _encode(i) for i, node in enumerate(nodes)}
        seg, _ = renderer.render(world, flags=pr.RenderFlags.SEG, seg_node_map=seg_map)
        seg = seg.astype(np.int32)
        primitive_ids = (seg[..., 0] | (seg[..., 1] << 8) | (seg[..., 2] << 16)) - 1
        return Frame(
            color=np.ascontiguousarray(color[..., :3], dtype=np.uint8),
            primitive_id=primitive_ids.astype(np.int32),
            timings={"render": draw_time},
        )

    def release(self) -> None:
        if self._renderer is not None:
            self._renderer.delete()
            self._renderer = None


def _signed_area(positions: np.ndarray) -> float:
    (x0, y0), (x1, y1), (x2, y2) = positions[:, :2].tolist()
    return float((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))


def _encode(primitive_id: int) -> list[int]:
    """Primitive id + 1 as an RGB colour (0 stays the empty background)."""
    value = primitive_id + 1
    return [value & 255, (value >> 8) & 255, (value >> 16) & 255]
