"""
C++ core of the CPU renderer: the lab's classes, its 2D stages and its projective pipeline.
"""

from collections.abc import Sequence
import enum
from typing import Annotated, overload

import numpy
from numpy.typing import NDArray


MAX_IMAGE_SIDE: int = 16384

MAX_PPM_PIXELS: int = 67108864

class Color:
    """An (r, g, b) colour, each channel an integer in 0..255 (lab 2.2.4)."""

    def __init__(self, r: int, g: int, b: int) -> None: ...

    @property
    def r(self) -> int: ...

    @property
    def g(self) -> int: ...

    @property
    def b(self) -> int: ...

    @staticmethod
    def interpolate_linear(c0: Sequence[int], c1: Sequence[int], alpha: float) -> Color:
        """(1 - alpha) c0 + alpha c1 per channel, rounded to nearest."""

    def __len__(self) -> int: ...

    def __getitem__(self, arg: int, /) -> int: ...

    def __eq__(self, arg: object, /) -> bool: ...

    def __hash__(self) -> int: ...

    def __repr__(self) -> str: ...

class V3:
    """A 3D point or vector of doubles (lab 2.2.2)."""

    def __init__(self, x: float, y: float, z: float) -> None: ...

    @property
    def x(self) -> float: ...

    @x.setter
    def x(self, arg: float, /) -> None: ...

    @property
    def y(self) -> float: ...

    @y.setter
    def y(self, arg: float, /) -> None: ...

    @property
    def z(self) -> float: ...

    @z.setter
    def z(self, arg: float, /) -> None: ...

    def dot(self, other: V3) -> float: ...

    def cross(self, other: V3) -> V3: ...

    def norm(self) -> float: ...

    def normalized(self) -> V3:
        """The unit vector along this one; the zero vector stays zero."""

    def __add__(self, arg: V3, /) -> V3: ...

    def __sub__(self, arg: V3, /) -> V3: ...

    def __mul__(self, arg: float, /) -> V3: ...

    def __rmul__(self, arg: float, /) -> V3: ...

    def __neg__(self) -> V3: ...

    def __repr__(self) -> str: ...

class Image:
    """An RGB image, row 0 at the top (lab 2.2.5)."""

    @overload
    def __init__(self, width: int, height: int) -> None: ...

    @overload
    def __init__(self, side: int) -> None:
        """A square image, as the lab's image pic(500)."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    def fill(self, color: Sequence[int]) -> None: ...

    def set_pixel(self, u: Sequence[int], color: Sequence[int]) -> None: ...

    def get_pixel(self, u: Sequence[int]) -> tuple[int, int, int]: ...

    def export_ppm(self, path: str) -> None:
        """
        Writes the lab's ASCII PPM (P3); OSError naming the path and the system's reason when the bytes do not
        reach the disk, ValueError for a path holding a NUL byte.
        """

    @staticmethod
    def import_ppm(path: str) -> Image:
        """
        Reads a P3 or P6 PPM file of at most MAX_PPM_PIXELS pixels; ValueError naming the file and line.
        """

    @staticmethod
    def parse_ppm(data: bytes, source_name: str = '<bytes>') -> Image:
        """Parses P3 or P6 PPM data; errors name the source and line."""

    @property
    def pixels(self) -> Annotated[NDArray[numpy.uint8], dict(shape=(None, None, 3), order='C')]:
        """The colour buffer as a writable uint8 [H, W, 3] view (no copy)."""

class PixelInterp:
    """A pixel of a segment and its alpha along it (lab fig. 3)."""

    @property
    def u(self) -> list[int]: ...

    @property
    def alpha(self) -> float: ...

    def __repr__(self) -> str: ...

class ScanlineData:
    """One end of a scanline column: pixel, alpha, edge index."""

    @property
    def u(self) -> list[int]: ...

    @property
    def alpha(self) -> float: ...

    @property
    def line_index(self) -> int: ...

def bresenham(u0: Sequence[int], u1: Sequence[int], window: Sequence[int] | None = None) -> list[PixelInterp]:
    """
    The pixels of the segment u0-u1 from u0 to u1 with their alpha; window = (x_min, y_min, x_max, y_max)
    keeps only the pixels inside it.
    """

def scanline_buffer(u0: Sequence[int], u1: Sequence[int], u2: Sequence[int]) -> tuple[int, list[tuple[ScanlineData, ScanlineData]]]:
    """
    The lab's scanline buffer of a triangle: (x_min, [(y_min end, y_max end) per column]).
    """

def triangle_scanline(u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], x_first: int, x_last: int) -> list[tuple[ScanlineData, ScanlineData]]:
    """
    The scanline buffer for columns x_first..x_last, computed per column in closed form.
    """

class TriangleFill(enum.Enum):
    """How a triangle with per-vertex colours is filled (lab 4.2)."""

    FLAT = 0
    """one colour"""

    BARYCENTRIC = 1
    """direct barycentric coordinates (determinant ratios)"""

    INCREMENTAL = 2
    """two successive linear interpolations"""

    PERSPECTIVE = 3
    """perspective-correct (GL's smooth); needs clip w"""

class DepthMode(enum.Enum):
    """What the z-buffer tests."""

    VIEW_Z = 0
    """the lab's: view z, interpolated like colour"""

    WINDOW_Z = 1
    """GL's: NDC z mapped to [0, 1], interpolated affinely"""

class DepthFormat(enum.Enum):
    """How the z-buffer stores what it tests."""

    FLOAT32 = 0
    """the lab's float"""

    UNORM24 = 1
    """GL's usual 24-bit integer"""

class RasterMode(enum.Enum):
    """Which rasterizer fills triangles."""

    LAB = 0
    """the lab's Bresenham edges and column scanline, integer vertices"""

    HALFSPACE = 1
    """
    GL's: edge functions at pixel centres, fixed-point vertices, llvmpipe's fill rule
    """

class ShadingMode(enum.Enum):
    """Where the lab's lighting model is evaluated."""

    PER_VERTEX = 0
    """Gouraud: at the vertices (the lab)"""

    PER_FRAGMENT = 1
    """at every fragment, from interpolated normal and position"""

class RenderState:
    """
    Every knob of the pipeline (render_state): ImageDrawable.state and
    RenderEngine(camera, state) take it whole.
    """

    def __init__(self) -> None: ...

    def __copy__(self) -> RenderState: ...

    def validate(self) -> None:
        """Raises ValueError naming the first knob out of range."""

    @property
    def raster(self) -> RasterMode:
        """the rasterizer of triangles"""

    @raster.setter
    def raster(self, arg: RasterMode, /) -> None: ...

    @property
    def subpixel_bits(self) -> int:
        """the half-space rasterizer's fixed point, 0..16"""

    @subpixel_bits.setter
    def subpixel_bits(self, arg: int, /) -> None: ...

    @property
    def fill(self) -> TriangleFill:
        """the engine's fill of 3D triangles"""

    @fill.setter
    def fill(self, arg: TriangleFill, /) -> None: ...

    @property
    def depth_mode(self) -> DepthMode:
        """what the z-buffer tests"""

    @depth_mode.setter
    def depth_mode(self, arg: DepthMode, /) -> None: ...

    @property
    def depth_format(self) -> DepthFormat:
        """how the z-buffer stores it"""

    @depth_format.setter
    def depth_format(self, arg: DepthFormat, /) -> None: ...

    @property
    def far(self) -> float:
        """unorm24 of view z quantizes z / (z + far); positive, finite"""

    @far.setter
    def far(self, arg: float, /) -> None: ...

    @property
    def single_precision(self) -> bool:
        """set-up and interpolation in float"""

    @single_precision.setter
    def single_precision(self, arg: bool, /) -> None: ...

    @property
    def shading(self) -> ShadingMode:
        """the engine's lighting, per vertex or per fragment"""

    @shading.setter
    def shading(self, arg: ShadingMode, /) -> None: ...

    @property
    def cull_back_faces(self) -> bool:
        """the engine drops clockwise triangles"""

    @cull_back_faces.setter
    def cull_back_faces(self, arg: bool, /) -> None: ...

    @property
    def strict_ties(self) -> bool:
        """
        a diagnostic, never a mode's: the half-space rasterizer leaves every centre on an edge uncovered (cracks)
        """

    @strict_ties.setter
    def strict_ties(self, arg: bool, /) -> None: ...

    @property
    def texture_arithmetic(self) -> TextureArithmetic:
        """how the texture is sampled"""

    @texture_arithmetic.setter
    def texture_arithmetic(self, arg: TextureArithmetic, /) -> None: ...

    @property
    def interpolator(self) -> str:
        """the programmable interpolation: linear, step, cartoon or posterize"""

    @interpolator.setter
    def interpolator(self, arg: str, /) -> None: ...

    @property
    def bands(self) -> int:
        """cartoon, posterize: 2..256"""

    @bands.setter
    def bands(self, arg: int, /) -> None: ...

    @property
    def silhouette(self) -> float:
        """cartoon: the threshold on <n, to camera> of the dark band, 0..1"""

    @silhouette.setter
    def silhouette(self, arg: float, /) -> None: ...

    @property
    def dispatch(self) -> str:
        """inlined, function_pointer or std_function"""

    @dispatch.setter
    def dispatch(self, arg: str, /) -> None: ...

class RenderOptions:
    """The engine's knobs (a part of RenderState)."""

    def __init__(self, fill: TriangleFill = TriangleFill.BARYCENTRIC, cull_back_faces: bool = False, raster: RasterMode = RasterMode.LAB, subpixel_bits: int = 8, shading: ShadingMode = ShadingMode.PER_VERTEX) -> None: ...

    @property
    def shading(self) -> ShadingMode: ...

    @property
    def fill(self) -> TriangleFill: ...

    @property
    def cull_back_faces(self) -> bool: ...

    @property
    def raster(self) -> RasterMode: ...

    @property
    def subpixel_bits(self) -> int: ...

    @property
    def state(self) -> RenderState:
        """These knobs in a RenderState."""

def interpolate(name: str, c0: Sequence[int], c1: Sequence[int], alpha: float, bands: int = 4, silhouette: float = 0.0) -> tuple[int, int, int]:
    """The variant's lab signature: color operator()(c0, c1, alpha)."""

def cartoon_color(color: Sequence[int], bands: int = 4, silhouette: float = 0.0, facing: float = 1.0) -> tuple[int, int, int]:
    """
    The cartoon's fragment colour: intensity max(r, g, b) quantised into `bands` (each band at its brightest),
    a quarter of the colour where <n, to camera> = facing < silhouette.
    """

def posterize_color(color: Sequence[int], bands: int = 4) -> tuple[int, int, int]:
    """Each channel quantised to `bands` levels 0 .. 255."""

class TextureFilter(enum.Enum):
    """GL_NEAREST or GL_LINEAR (no mipmaps)."""

    NEAREST = 0

    LINEAR = 1

class TextureWrap(enum.Enum):
    """GL_REPEAT or GL_CLAMP_TO_EDGE."""

    REPEAT = 0

    CLAMP_TO_EDGE = 1

class TextureArithmetic(enum.Enum):
    """
    GL's formulas in double (EXACT) or llvmpipe's 8-bit fixed-point sampler (LLVMPIPE).
    """

    EXACT = 0

    LLVMPIPE = 1

class Texture:
    """An RGB texture: v = 0 at the image's bottom row, as GL uploads it."""

    def __init__(self, pixels: Annotated[NDArray[numpy.uint8], dict(shape=(None, None, 3), order='C', device='cpu', writable=False)], filter: TextureFilter = TextureFilter.NEAREST, wrap: TextureWrap = TextureWrap.REPEAT) -> None:
        """A copy of pixels uint8 [H, W, 3] (row 0 at the top of the image)."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    def sample(self, u: float, v: float, arithmetic: TextureArithmetic = TextureArithmetic.EXACT) -> tuple[int, int, int]:
        """The filtered texel at (u, v)."""

class ShadingParameters:
    """
    The lab's shading_parameters(ambient, diffuse, specular, specular_exponent):
    ka, kd scale the material colour; ks scales the light colour in 0..1, so it is
    in colour units (0..255); ns is the specular exponent.
    """

    def __init__(self, ambient: float, diffuse: float, specular: float, specular_exponent: float, *, unit_normals: bool = True, saturate: bool = True) -> None:
        """
        unit_normals=False (normals never normalised) and saturate=False (channels past 255 wrap modulo 256)
        are two classic mistakes, drawn only for the diagnoses' pictures.
        """

    @property
    def ambient(self) -> float: ...

    @property
    def diffuse(self) -> float: ...

    @property
    def specular(self) -> float: ...

    @property
    def specular_exponent(self) -> float: ...

    @property
    def unit_normals(self) -> bool: ...

    @property
    def saturate(self) -> bool: ...

class LightParameters:
    """
    A point light in the camera's frame (the lab's: x right, y down, z forward).
    """

    def __init__(self, position: Sequence[float], color: Sequence[int] = [255, 255, 255]) -> None: ...

    @property
    def position(self) -> list[float]: ...

    @property
    def color(self) -> tuple[int, int, int]: ...

def shading(position: Sequence[float], normal: Sequence[float], to_camera: Sequence[float], color: Sequence[int], shading: ShadingParameters, light: LightParameters) -> tuple[float, float, float]:
    """
    The lab's Gouraud colour of one vertex (question 8), channels in 0..255, not rounded.
    """

class SimdLevel(enum.Enum):
    """
    The instructions the Gouraud fill runs on; every level draws the same pixels bit for bit.
    """

    scalar = 0
    """One fragment at a time (the reference)."""

    sse2 = 1
    """Eight fragments per step in SSE2 (every x86-64 CPU)."""

    avx2 = 2
    """
    Eight fragments per step in AVX2, where the CPU has it (not the default).
    """

def best_simd_level() -> SimdLevel:
    """The widest SimdLevel this CPU runs."""

def default_simd_level() -> SimdLevel:
    """
    A new image's SimdLevel: the environment's CPU_RENDERER_SIMD (scalar, sse2 or avx2), else sse2 (avx2
    slowed a mesh of small faces on a Xeon); ValueError for another value or a level this CPU lacks.
    """

class ImageDrawable(Image):
    """An image the lab's lines and triangles are drawn into (lab 2.2.6)."""

    @overload
    def __init__(self, width: int, height: int) -> None: ...

    @overload
    def __init__(self, side: int) -> None:
        """A square image, as the lab's image_drawable im(50)."""

    @overload
    def line(self, u0: Sequence[int], u1: Sequence[int], color: Sequence[int]) -> None:
        """A Bresenham segment of one colour, both endpoints drawn."""

    @overload
    def line(self, u0: Sequence[int], u1: Sequence[int], c0: Sequence[int], c1: Sequence[int]) -> None:
        """A Bresenham segment, colour interpolated linearly by alpha."""

    @overload
    def triangle(self, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], color: Sequence[int]) -> None:
        """A triangle filled by column scanline between its Bresenham edges."""

    @overload
    def triangle(self, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], c0: Sequence[int], c1: Sequence[int], c2: Sequence[int], fill: TriangleFill = TriangleFill.BARYCENTRIC) -> None:
        """
        A triangle with per-vertex colours, interpolated barycentrically or incrementally.
        """

    def lines(self, xy: Annotated[NDArray[numpy.int32], dict(shape=(None, 2, 2), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 2, 3), order='C', device='cpu', writable=False)]) -> None:
        """Draws n segments: xy int32 [n, 2, 2], colors uint8 [n, 2, 3]."""

    def triangles(self, xy: Annotated[NDArray[numpy.int32], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 3, 3), order='C', device='cpu', writable=False)], fill: TriangleFill) -> None:
        """Draws n triangles: xy int32 [n, 3, 2], colors uint8 [n, 3, 3]."""

    @property
    def primitive_ids(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None, None), order='C')]:
        """The primitive id of each pixel, int32 [H, W], -1 where empty."""

    @property
    def next_primitive_id(self) -> int: ...

    def triangle_window(self, window: Sequence[Sequence[float]], c0: Sequence[int], c1: Sequence[int], c2: Sequence[int], subpixel_bits: int = 8) -> None:
        """
        A triangle through the half-space rasterizer at window positions ((x, y) * 3, float32; ours: y down,
        pixel (i, j) covering [i, i+1) x [j, j+1)), unclipped.
        """

    def set_raster(self, mode: RasterMode, subpixel_bits: int = 8) -> None:
        """
        The rasterizer of triangle() and triangles(): the lab's, or the half-space one with vertices in
        fixed point of subpixel_bits fractional bits (llvmpipe uses 8).
        """

    def set_interpolator(self, name: str, bands: int = 4, silhouette: float = 0.0, dispatch: str = 'inlined') -> None:
        """
        The programmable interpolation of every later primitive (lab part 6): linear, step, cartoon or
        posterize, compiled into the rasterizer as a template ('inlined'), or reached through a function
        pointer or std::function per call (to measure what the template buys).
        """

    @property
    def texcoords(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None, 2), writable=False)] | None:
        """
        With a texture, the (u, v) each pixel sampled, float64 [H, W, 2] (NaN where none); else None.
        """

    def line_with(self, interpolator: str, u0: Sequence[int], u1: Sequence[int], c0: Sequence[int], c1: Sequence[int], bands: int = 4) -> None:
        """
        The lab's template line<INTERP_COLOR>(u0, u1, c0, c1) with the named variant, whatever
        set_interpolator says.
        """

    def triangle_with(self, interpolator: str, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], c0: Sequence[int], c1: Sequence[int], c2: Sequence[int], fill: TriangleFill = TriangleFill.INCREMENTAL, bands: int = 4) -> None:
        """
        The lab's template triangle<INTERP_COLOR>(u0, u1, u2, c0, c1, c2) with the named variant.
        """

    @property
    def interpolator(self) -> str: ...

    def set_texture(self, texture: Texture | None, arithmetic: TextureArithmetic = TextureArithmetic.EXACT) -> None:
        """
        The texture later fragments are modulated by (texel x colour / 255), sampled at their interpolated
        (u, v); None for none.
        """

    def set_single_precision(self, single: bool) -> None:
        """
        The scalar knob: triangle set-up and interpolation in float (True) or double (False, the default).
        """

    @property
    def single_precision(self) -> bool: ...

    @property
    def simd(self) -> SimdLevel:
        """
        The SimdLevel of the Gouraud fill (default_simd_level() when made; ValueError for one this CPU
        lacks). No picture depends on it.
        """

    @simd.setter
    def simd(self, arg: SimdLevel, /) -> None: ...

    @property
    def raster(self) -> RasterMode: ...

    @property
    def subpixel_bits(self) -> int: ...

    @property
    def state(self) -> RenderState:
        """
        Every knob (a copy; assign a RenderState to change them all, checked). The setters above each write
        one knob of it.
        """

    @state.setter
    def state(self, arg: RenderState, /) -> None: ...

    def set_state(self, state: RenderState) -> None:
        """Every knob at once (as `image.state = state`)."""

class ImageDrawableZBuffer(ImageDrawable):
    """An image_drawable with the lab's z-buffer (lab 2.2.7, question 6)."""

    @overload
    def __init__(self, width: int, height: int) -> None: ...

    @overload
    def __init__(self, side: int) -> None: ...

    def line(self, u0: Sequence[int], u1: Sequence[int], c0: Sequence[int], c1: Sequence[int], z0: float, z1: float) -> None:
        """
        A Bresenham segment through the z-buffer, colour and depth interpolated by alpha.
        """

    def triangle(self, u0: Sequence[int], u1: Sequence[int], u2: Sequence[int], c0: Sequence[int], c1: Sequence[int], c2: Sequence[int], z0: float, z1: float, z2: float, fill: TriangleFill = TriangleFill.BARYCENTRIC) -> None:
        """
        A triangle through the z-buffer: a fragment is kept when 0 < z < zbuffer(u).
        """

    def set_depth_model(self, mode: DepthMode, format: DepthFormat, far: float) -> None:
        """
        What the z-buffer tests (view z or window z) and in which format (float32 or unorm24; for view z
        the 24-bit key quantizes z / (z + far), as the GL reference writes it).
        """

    @property
    def depth(self) -> Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C')]:
        """
        The z-buffer as a float32 [H, W] view: the view z of the nearest fragment, +inf where none.
        """

class Projection(enum.Enum):
    PERSPECTIVE = 0
    """u = (x/z, y/z), scaled by the field of view"""

    ORTHOGRAPHIC = 1
    """u = (x, y), scaled by the visible height"""

class Camera:
    """
    A camera in the lab's frame. The default is the lab's: at the origin, x right, y down,
    looking along +z.
    """

    def __init__(self, projection: Projection = Projection.PERSPECTIVE, fov_y: float = 60.0, height: float = 2.0, near: float = 0.1, far: float = 100.0) -> None: ...

    @staticmethod
    def look_at(eye: Sequence[float], target: Sequence[float], up: Sequence[float], projection: Projection = Projection.PERSPECTIVE, fov_y: float = 60.0, height: float = 2.0, near: float = 0.1, far: float = 100.0) -> Camera:
        """A camera at eye looking at target, up up in the image."""

    @property
    def eye(self) -> list[float]: ...

    @property
    def right(self) -> list[float]: ...

    @property
    def down(self) -> list[float]: ...

    @property
    def forward(self) -> list[float]: ...

    @property
    def projection(self) -> Projection: ...

    @property
    def fov_y(self) -> float: ...

    @property
    def height(self) -> float: ...

    @property
    def near(self) -> float: ...

    @property
    def far(self) -> float: ...

    def focal_pixels(self, image_height: int) -> float: ...

    def to_view(self, world: Sequence[float]) -> list[float]:
        """A world point in the camera's frame."""

    def project(self, view: Sequence[float], width: int, height: int) -> list[float]:
        """
        Window coordinates (x, y) and the view z of a point in the camera's frame.
        """

MAX_WORLD_COORDINATE: float = 1e+18

class Mesh:
    """A triangulated surface read from ASCII OFF (lab 5.4)."""

    def __init__(self) -> None: ...

    def load_off(self, path: str) -> None:
        """Reads ASCII OFF; errors name the file and line."""

    @overload
    @staticmethod
    def parse_off(text: str, source_name: str = '<string>') -> Mesh: ...

    @overload
    @staticmethod
    def parse_off(data: bytes, source_name: str = '<bytes>') -> Mesh:
        """The same parser on raw bytes."""

    @staticmethod
    def from_arrays(vertices: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], faces: Annotated[NDArray[numpy.int32], dict(shape=(None, 3), order='C', device='cpu', writable=False)]) -> Mesh:
        """A mesh from float64 [V, 3] vertices and int32 [F, 3] faces."""

    def compute_normal(self) -> None:
        """Area-weighted vertex normals."""

    def fill_color(self, color: Sequence[int]) -> None: ...

    def auto_scale(self, size: float) -> None:
        """
        Centres the bounding box on the origin; its largest side becomes `size`.
        """

    @property
    def vertices(self) -> NDArray[numpy.float64]: ...

    @property
    def normals(self) -> NDArray[numpy.float64]: ...

    @property
    def colors(self) -> NDArray[numpy.uint8]: ...

    @property
    def face_colors(self) -> NDArray[numpy.uint8]: ...

    @property
    def faces(self) -> NDArray[numpy.int32]: ...

    @property
    def face_source(self) -> NDArray[numpy.int32]: ...

class RenderEngine:
    """
    The lab's projective pipeline: shading and projection per vertex, clipping, the
    z-buffered scanline fill (lab 2.2.8).
    """

    @overload
    def __init__(self, camera: Camera, options: RenderOptions = ...) -> None: ...

    @overload
    def __init__(self, camera: Camera, state: RenderState) -> None:
        """
        An engine drawing with the state's raster, subpixel_bits, fill, cull_back_faces and shading (the image's
        own state says how depth is tested, in which scalar type, with which program and texture arithmetic).
        """

    @property
    def state(self) -> RenderState:
        """The engine's knobs (a copy)."""

    @staticmethod
    def project(x: Sequence[float]) -> list[float]:
        """The lab's question 7: (x/z, y/z, z) for z > 0."""

    def render_triangles(self, image: ImageDrawableZBuffer, positions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 3), order='C', device='cpu', writable=False)], faces: Annotated[NDArray[numpy.int32], dict(shape=(None, 3), order='C', device='cpu', writable=False)], normals: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None = None, face_colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 3), order='C', device='cpu', writable=False)] | None = None, shading: ShadingParameters | None = None, light: LightParameters | None = None, uvs: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)] | None = None) -> None:
        """
        Draws indexed triangles: positions float64 [V, 3] (world), colors uint8 [V, 3], faces int32 [F, 3];
        lit when `shading` is given (then `normals` float64 [V, 3] is required); `uvs` float64 [V, 2] are the
        texture coordinates the image's texture is sampled at.
        """

    def render_lines(self, image: ImageDrawableZBuffer, positions: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu', writable=False)], colors: Annotated[NDArray[numpy.uint8], dict(shape=(None, 2, 3), order='C', device='cpu', writable=False)]) -> None:
        """
        Draws segments: positions float64 [n, 2, 3] (world), colors uint8 [n, 2, 3].
        """

    def clip_coordinates(self, positions: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], width: int, height: int) -> NDArray[numpy.float32]:
        """
        The float32 clip coordinates [V, 4] of world positions float64 [V, 3] that the half-space path
        rasterizes (GL's reference draws the same values in that mode).
        """

    def render_mesh(self, mesh: Mesh, shading: ShadingParameters, light: LightParameters, image: ImageDrawableZBuffer) -> None:
        """The lab's render_mesh (question 9)."""

    @property
    def record_outlines(self) -> bool:
        """
        Whether each primitive's outline is recorded (False by default: a picture alone does not need them;
        the comparison turns it on).
        """

    @record_outlines.setter
    def record_outlines(self, arg: bool, /) -> None: ...

    @property
    def threads(self) -> int:
        """
        How many threads fill the triangles (in bands of rows, or of columns for the lab's scanline): 1 by
        default, 0 for every core. The picture is the same for any number.
        """

    @threads.setter
    def threads(self, arg: int, /) -> None: ...

    @property
    def outlines(self) -> NDArray[numpy.float64]:
        """
        Per primitive drawn, the outline of its clipped part in integer pixel coordinates: float64
        [P, 9, 2], padded with its first point; NaN where nothing was drawn.
        """
