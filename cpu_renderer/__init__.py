"""The CPU renderer under test: the lab's classes and stages, drawn by a C++ core.

Thread safety: the C++ core releases the GIL while it draws, so threads draw in parallel, and each image and each
RenderEngine carries a lock (a std::mutex) that every call writing it holds: draws (line, triangle, lines,
triangles, render_triangles, render_lines, render_mesh, ...), fill, set_pixel, the setters of its drawing state,
and export_ppm. Two threads drawing into ONE image therefore take turns, call by call: every primitive keeps its
own id (the order between the threads' primitives is whichever call took the lock first), nothing is lost or
torn. Separate images (each with its own engine) draw fully in parallel and give the same result as drawn one
after the other. The numpy views (`pixels`, `depth`, `primitive_ids`, `texcoords`) are not locked: read them
once the draws have returned. A Mesh is read-only while drawn; do not load into a mesh another thread draws.

Hostile input: file readers (Image.import_ppm, Mesh.load_off, io.load_image) check sizes before allocating
(MAX_PPM_PIXELS, and against the file's bytes), refuse paths holding a NUL byte (ValueError), and report every
malformed file as a ValueError naming it and its line; an out-of-memory or unwritable file is an OSError naming
it. OFF coordinates are finite and within +-MAX_WORLD_COORDINATE, the scene loader's limit.
"""

from __future__ import annotations

from cpu_renderer._core import (
    MAX_IMAGE_SIDE,
    MAX_PPM_PIXELS,
    MAX_WORLD_COORDINATE,
    V3,
    Camera,
    Color,
    Image,
    ImageDrawable,
    ImageDrawableZBuffer,
    LightParameters,
    Mesh,
    PixelInterp,
    Projection,
    RasterMode,
    RenderEngine,
    RenderOptions,
    ScanlineData,
    ShadingMode,
    ShadingParameters,
    Texture,
    TextureArithmetic,
    TextureFilter,
    TextureWrap,
    TriangleFill,
    bresenham,
    cartoon_color,
    interpolate,
    posterize_color,
    scanline_buffer,
    shading,
    triangle_scanline,
)
from cpu_renderer.io import load_image, save_image

__all__ = [
    "MAX_IMAGE_SIDE",
    "MAX_PPM_PIXELS",
    "MAX_WORLD_COORDINATE",
    "V3",
    "Camera",
    "Color",
    "Image",
    "ImageDrawable",
    "ImageDrawableZBuffer",
    "LightParameters",
    "Mesh",
    "PixelInterp",
    "Projection",
    "RasterMode",
    "RenderEngine",
    "RenderOptions",
    "ScanlineData",
    "ShadingMode",
    "ShadingParameters",
    "Texture",
    "TextureArithmetic",
    "TextureFilter",
    "TextureWrap",
    "TriangleFill",
    "bresenham",
    "cartoon_color",
    "interpolate",
    "load_image",
    "posterize_color",
    "save_image",
    "scanline_buffer",
    "shading",
    "triangle_scanline",
]
