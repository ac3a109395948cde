"""The CPU renderer under test: the lab's classes and stages, drawn by a C++ core."""

from __future__ import annotations

from cpu_renderer._core import (
    MAX_IMAGE_SIDE,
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
    TriangleFill,
    bresenham,
    scanline_buffer,
    shading,
    triangle_scanline,
)
from cpu_renderer.frame import Frame
from cpu_renderer.io import load_image, save_image

__all__ = [
    "MAX_IMAGE_SIDE",
    "V3",
    "Camera",
    "Color",
    "Frame",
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
    "TriangleFill",
    "bresenham",
    "load_image",
    "save_image",
    "scanline_buffer",
    "shading",
    "triangle_scanline",
]
