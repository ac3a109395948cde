"""pyrender as a second, independent OpenGL reference where its model coincides with ours (unlit vertex colours).

pyrender draws with its own shaders, camera and buffers. Two of its defaults differ from the model under test
and are set here, openly: it renders with 4x multisampling (we sample once per pixel, at its centre), so
GL_MULTISAMPLE stays disabled, and its renderbuffers are made single-sampled where that does not suffice; and it
depth-tests every draw (we paint in order), so each primitive is placed nearer the orthographic camera than the
one drawn before it, which reproduces the painter's order exactly.

Single-sampled renderbuffers on zink and softpipe: zink resolves its 4 samples whatever GL_MULTISAMPLE says
(Vulkan rasterizes a multisampled image at every sample), which blends every edge pixel, and softpipe has no
multisampled renderbuffer (GL_MAX_SAMPLES 1). llvmpipe keeps pyrender's 4 samples, which GL_MULTISAMPLE off makes
the centre's colour (a single-sampled buffer gives the same colours there, but depths a float rounding apart, and
llvmpipe's results stay as they were). And pyrender's EGL context asks for GL 4.1, which softpipe (GL 3.3)
refuses, while its shaders need only GLSL 3.30: a refused 4.1 context is asked again as 3.3 core.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from crosscheck.renderers import Support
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
    storage = pyrender.renderer.glRenderbufferStorageMultisample
    if not getattr(storage, "_single_sample", False):
        from OpenGL.GL import GL_MAX_SAMPLES, GL_RENDERER, glGetIntegerv, glGetString

        from reference.profile import identify

        def single_sample_storage(target: int, samples: int, *args: Any) -> None:
            # Zero samples is a plain renderbuffer (GL 4.5 9.2.4), which the resolving blit copies as it is.
            renderer = glGetString(GL_RENDERER)
            driver, _ = identify(renderer.decode() if isinstance(renderer, bytes) else str(renderer))
            if driver == "zink" or samples > int(glGetIntegerv(GL_MAX_SAMPLES)):
                samples = 0
            storage(target, samples, *args)

        single_sample_storage._single_sample = True  # type: ignore[attr-defined]
        pyrender.renderer.glRenderbufferStorageMultisample = single_sample_storage
    return pyrender


@contextmanager
def _egl_context_down_to_33(platform: str) -> Iterator[None]:
    """While pyrender makes its EGL context: a refused GL 4.1 request is made again for 3.3 core (pyrender's
    EGL platform imports eglCreateContext from OpenGL.EGL when it runs, so the wrapper is seen there)."""
    if platform != "egl":  # pyrender's OSMesa platform asks for 3.3 already
        yield
        return
    import OpenGL.EGL as egl

    create = egl.eglCreateContext

    def create_or_33(display: Any, config: Any, share: Any, attributes: Any) -> Any:
        try:
            return create(display, config, share, attributes)
        except egl.EGLError:
            from OpenGL import arrays

            core_33 = [
                egl.EGL_CONTEXT_MAJOR_VERSION, 3,
                egl.EGL_CONTEXT_MINOR_VERSION, 3,
                egl.EGL_CONTEXT_OPENGL_PROFILE_MASK, egl.EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                egl.EGL_NONE,
            ]  # fmt: skip
            return create(display, config, share, arrays.GLintArray.asArray(core_33))

    egl.eglCreateContext = create_or_33
    try:
        yield
    finally:
        egl.eglCreateContext = create


class PyrenderRenderer:
    """Draws 2D scenes as unlit vertex-coloured meshes under an orthographic camera."""

    name = "pyrender"

    def __init__(self, platform: str = "egl") -> None:
        self.platform = platform
        self._pyrender = _import_pyrender(platform)
        self._renderer: Any = None  # one context per process: pyrender's EGL teardown ends the display

    @classmethod
    def supports(cls, scene: Scene) -> Support:
        if scene.interpolator != "linear":
            return Support.not_drawn(
                f"pyrender has no programmable fragment stage: it cannot draw the {scene.interpolator} "
                "interpolation (moderngl draws it in GLSL where it is a function of the interpolated colour)"
            )
        if cls.geometry_only(scene):
            return Support(True, cls.geometry_note(scene), geometry_only=True)
        return Support.full()

    @staticmethod
    def geometry_note(scene: Scene) -> str:
        """Why only the silhouette is judged, as the report says it."""
        if scene.texture is not None and scene.lighting is None:
            return (
                "pyrender draws the texture with its own unlit material (texel × vertex colour, always "
                "perspective-correct, at its own unsnapped vertices): its image is shown for information; the "
                "verdict judges its silhouette against ours, and the depth maps are compared and reported."
            )
        return (
            "pyrender lights the scene by its own model: its image is shown for information; the verdict judges "
            "its silhouette against ours, and the depth maps are compared and reported."
        )

    @staticmethod
    def geometry_only(scene: Scene) -> bool:
        """3D stages: pyrender lights and interpolates by its own model, so only its silhouette and depth map
        are compared; its colour image is shown for information."""
        return scene.is_3d

    def _offscreen(self, size: tuple[int, int]) -> Any:
        if self._renderer is None:
            # pyrender picks its platform from the environment when the renderer is made: this one's, whatever
            # a run in the same process set since.
            os.environ["PYOPENGL_PLATFORM"] = self.platform
            try:
                with _egl_context_down_to_33(self.platform):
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

    def render(self, scene: Scene, knobs: RenderKnobs | None = None) -> Frame:
        """pyrender's own model whatever the CPU renderer's knobs (it has none of them)."""
        if scene.is_3d:
            return self._render_3d(scene)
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

    def _texture(self, scene: Scene) -> Any:
        """The scene's texture for pyrender's unlit (FLAT) material: texel x vertex colour, as GL_MODULATE. Its
        min and mag filters are set, so the mipmaps pyrender always builds are not sampled; uploaded as RGBA
        (pyrender leaves GL_UNPACK_ALIGNMENT at 4, which skews RGB rows of other widths); pyrender flips rows
        on upload, so v = 0 is the image's bottom as on the other sides."""
        if scene.texture is None:
            return None
        from scenes.textures import texture_pixels

        pr = self._pyrender
        gltf = pr.constants.GLTF
        pixels = texture_pixels(scene.texture)
        rgba = np.concatenate([pixels, np.full((*pixels.shape[:2], 1), 255, np.uint8)], axis=2)
        gl_filter = gltf.LINEAR if scene.texture.filter == "linear" else gltf.NEAREST
        wrap = gltf.REPEAT if scene.texture.wrap == "repeat" else gltf.CLAMP_TO_EDGE
        sampler = pr.Sampler(magFilter=gl_filter, minFilter=gl_filter, wrapS=wrap, wrapT=wrap)
        return pr.Texture(source=rgba, source_channels="RGBA", sampler=sampler)

    def _render_3d(self, scene: Scene) -> Frame:
        """The scene's world-space geometry under pyrender's own camera: an IntrinsicsCamera with the lab's focal
        length and principal point (perspective) or an OrthographicCamera, posed as the lab's camera."""
        from reference.moderngl_3d import camera_basis
        from scenes.geometry import scene_geometry

        pr = self._pyrender
        width, height = scene.size
        geometry = scene_geometry(scene)
        started = time.perf_counter()
        world = pr.Scene(bg_color=[c / 255.0 for c in scene.background] + [1.0], ambient_light=[0.3, 0.3, 0.3])
        material = pr.MetallicRoughnessMaterial(
            baseColorFactor=[1.0, 1.0, 1.0, 1.0], doubleSided=True, baseColorTexture=self._texture(scene)
        )
        uvs = None if geometry.uvs is None else geometry.uvs.astype(np.float32)
        seg_map: dict[Any, list[int]] = {}
        explicit = len(scene.triangles_3d)

        def add(faces: np.ndarray, code: int, mode: int, positions: np.ndarray, colors: np.ndarray) -> None:
            if mode == pr.constants.GLTF.TRIANGLES:
                # Both windings: pyrender's segmentation pass culls back faces whatever the material says.
                faces = np.vstack([faces, faces[:, ::-1]])
            rgba = np.hstack([colors / 255.0, np.ones((len(colors), 1))]).astype(np.float32)
            primitive = pr.Primitive(
                positions=positions.astype(np.float32),
                color_0=rgba,
                texcoord_0=uvs if mode == pr.constants.GLTF.TRIANGLES else None,
                indices=faces.astype(np.int32),
                mode=mode,
                material=material,
            )
            seg_map[world.add(pr.Mesh([primitive]))] = _encode(code)

        faces = geometry.faces
        for i in range(explicit):  # one node per scene triangle: its primitive id is known
            add(faces[i : i + 1], i, pr.constants.GLTF.TRIANGLES, geometry.positions, geometry.colors)
        if len(faces) > explicit:  # the meshes: one node, ids unknown inside it
            add(faces[explicit:], _MESH_CODE, pr.constants.GLTF.TRIANGLES, geometry.positions, geometry.colors)
        for i, (ends, colors) in enumerate(zip(geometry.line_positions, geometry.line_colors, strict=True)):
            add(np.array([[0, 1]]), len(faces) + i, pr.constants.GLTF.LINES, ends, colors)
        spec = scene.camera
        if spec.projection == "perspective":
            focal = 0.5 * height / np.tan(np.radians(spec.fov_y) / 2)
            camera = pr.IntrinsicsCamera(focal, focal, width / 2 + 0.5, height / 2 + 0.5, spec.near, spec.far)
        else:
            camera = pr.OrthographicCamera(spec.height / 2 * width / height, spec.height / 2, spec.near, spec.far)
        eye, rows = camera_basis(spec)
        pose = np.eye(4)
        pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = rows[0], -rows[1], -rows[2], eye
        world.add(camera, pose=pose)
        if scene.lighting is not None:
            light_world = eye + rows.T @ np.array(scene.lighting.light_position)
            light_pose = np.eye(4)
            light_pose[:3, 3] = light_world
            world.add(
                pr.PointLight(color=np.array(scene.lighting.light_color) / 255.0, intensity=20.0), pose=light_pose
            )
        renderer = self._offscreen((width, height))
        flags = pr.RenderFlags.NONE if scene.lighting is not None else pr.RenderFlags.FLAT
        color, depth = renderer.render(world, flags=flags)
        draw_time = time.perf_counter() - started
        if spec.projection == "orthographic":
            # pyrender linearises every depth buffer as if perspective: undo that, then map GL's window z
            # (linear in view z for an orthographic camera) back to the view z.
            n, f = spec.near, spec.far
            drawn = depth > 0
            ndc = np.zeros_like(depth, dtype=np.float64)
            ndc[drawn] = (f + n - 2.0 * n * f / depth[drawn]) / (f - n)
            depth = np.where(drawn, n + (ndc + 1.0) / 2.0 * (f - n), 0.0)
        seg, _ = renderer.render(world, flags=pr.RenderFlags.SEG, seg_node_map=seg_map)
        seg = seg.astype(np.int32)
        ids = (seg[..., 0] | (seg[..., 1] << 8) | (seg[..., 2] << 16)) - 1
        ids = np.where(ids == _MESH_CODE, -2, ids)  # drawn, by a mesh face pyrender does not name
        return Frame(
            color=np.ascontiguousarray(color[..., :3], dtype=np.uint8),
            depth=np.where(depth > 0, depth, np.inf).astype(np.float32),
            primitive_id=ids.astype(np.int32),
            timings={"render": draw_time},
        )

    def __del__(self) -> None:
        # A renderer dropped without release() (a run's worker) must not let pyrender's __del__ end the display.
        # Not contextlib.suppress: at interpreter shutdown module globals may already be None.
        try:  # noqa: SIM105
            self.release()
        except Exception:  # the modules release() needs may be gone at shutdown: nothing is left to free then
            pass

    def release(self) -> None:
        if self._renderer is None:
            return
        platform: Any = getattr(self._renderer, "_platform", None)
        display = getattr(platform, "_egl_display", None)
        if display is not None:
            # pyrender's own delete() ends with eglTerminate on the default display, which moderngl's EGL
            # contexts share: every GL context of the process made after it fails. Free its GL objects and
            # destroy its context only.
            from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglDestroyContext, eglMakeCurrent

            platform.make_current()
            self._renderer._renderer.delete()
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)
            eglDestroyContext(display, platform._egl_context)
            platform._egl_context = None
            platform._egl_display = None  # so that the renderer's __del__ terminates nothing either
        else:
            # pyrender deletes its programs and buffers by id in whichever context is current: its own first, or
            # it deletes another renderer's objects of the same ids (on OSMesa, the session's pyrender lost its
            # programs so).
            if platform is not None:
                platform.make_current()
            self._renderer.delete()
        self._renderer = None


_MESH_CODE = 2**24 - 2  # the segmentation code of the mesh node (the largest that fits in RGB)


def _signed_area(positions: np.ndarray) -> float:
    (x0, y0), (x1, y1), (x2, y2) = positions[:, :2].tolist()
    return float((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))


def _encode(primitive_id: int) -> list[int]:
    """Primitive id + 1 as an RGB colour (0 stays the empty background)."""
    value = primitive_id + 1
    return [value & 255, (value >> 8) & 255, (value >> 16) & 255]
