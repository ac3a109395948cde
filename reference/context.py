"""Headless OpenGL contexts for moderngl: EGL (surfaceless) or OSMesa, with errors that say what to install."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import platform as platform_module
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import moderngl

if TYPE_CHECKING:
    from reference.profile import DriverProfile

PLATFORMS = ("egl", "osmesa")

# What to install when a platform cannot start (Debian package names).
APT_PACKAGES = {
    "egl": "libegl1 libegl-mesa0 libgl1-mesa-dri",
    "osmesa": "libosmesa6",
}


class GLUnavailableError(RuntimeError):
    """No OpenGL context could be created on the requested platform."""


@dataclass(frozen=True)
class GLInfo:
    """What every result records about the OpenGL implementation it was compared against; `profile` where it
    was measured (the moderngl reference's own context: reference.profile)."""

    platform: str
    vendor: str
    renderer: str
    version: str
    lp_variables: dict[str, str]
    cpu: str
    profile: DriverProfile | None = None

    def as_dict(self) -> dict[str, Any]:
        info: dict[str, Any] = {
            "platform": self.platform,
            "vendor": self.vendor,
            "renderer": self.renderer,
            "version": self.version,
            "lp_variables": dict(self.lp_variables),
            "cpu": self.cpu,
        }
        if self.profile is not None:
            info["profile"] = self.profile.as_dict()
        return info


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform_module.processor() or platform_module.machine()


def mesa_variables() -> dict[str, str]:
    """Mesa's llvmpipe (LP_*) and GALLIUM/LIBGL settings, which change what the reference computes."""
    prefixes = ("LP_", "GALLIUM_", "LIBGL_", "MESA_")
    return {k: v for k, v in sorted(os.environ.items()) if k.startswith(prefixes)}


class _OSMesaLoader:
    """A moderngl loader over an OSMesa context made with ctypes (glcontext has no OSMesa backend)."""

    _OSMESA_FORMAT = 0x22
    _OSMESA_RGBA = 0x1908
    _OSMESA_DEPTH_BITS = 0x30
    _OSMESA_PROFILE = 0x33
    _OSMESA_CORE_PROFILE = 0x34
    _OSMESA_CONTEXT_MAJOR_VERSION = 0x36
    _OSMESA_CONTEXT_MINOR_VERSION = 0x37
    _GL_UNSIGNED_BYTE = 0x1401

    def __init__(self) -> None:
        name = ctypes.util.find_library("OSMesa") or "libOSMesa.so.8"
        try:
            self._lib = ctypes.CDLL(name)
        except OSError as error:
            raise GLUnavailableError(
                f"OSMesa is not available ({error}); install it with: apt-get install {APT_PACKAGES['osmesa']}"
            ) from error
        lib = self._lib
        lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int), ctypes.c_void_p]
        lib.OSMesaMakeCurrent.restype = ctypes.c_int
        lib.OSMesaMakeCurrent.argtypes = [
            ctypes.c_void_p,
            ctypes.c_void_p,
            ctypes.c_int,
            ctypes.c_int,
            ctypes.c_int,
        ]
        lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        attributes = [
            self._OSMESA_FORMAT, self._OSMESA_RGBA,
            self._OSMESA_DEPTH_BITS, 24,
            self._OSMESA_PROFILE, self._OSMESA_CORE_PROFILE,
            self._OSMESA_CONTEXT_MAJOR_VERSION, 3,
            self._OSMESA_CONTEXT_MINOR_VERSION, 3,
            0,
        ]  # fmt: skip
        self._context = lib.OSMesaCreateContextAttribs((ctypes.c_int * len(attributes))(*attributes), None)
        if not self._context:
            raise GLUnavailableError("OSMesaCreateContextAttribs failed to create an OpenGL 3.3 core context")
        # OSMesa renders into a client buffer; ours is a 1x1 placeholder since moderngl draws into FBOs.
        self._buffer = (ctypes.c_ubyte * 4)()
        self.__enter__()

    def load_opengl_function(self, name: str) -> int:
        return int(self._lib.OSMesaGetProcAddress(name.encode()) or 0)

    def __enter__(self) -> None:
        if not self._lib.OSMesaMakeCurrent(self._context, self._buffer, self._GL_UNSIGNED_BYTE, 1, 1):
            raise GLUnavailableError("OSMesaMakeCurrent failed")

    def __exit__(self, *args: object) -> None:
        pass

    def release(self) -> None:
        if self._context:
            self._lib.OSMesaDestroyContext(self._context)
            self._context = None


def create_context(platform: str) -> moderngl.Context:
    """A standalone moderngl context on `platform` ('egl' or 'osmesa')."""
    if platform not in PLATFORMS:
        raise ValueError(f"unknown GL platform {platform!r}; expected one of {', '.join(PLATFORMS)}")
    try:
        if platform == "egl":
            return moderngl.create_standalone_context(backend="egl", require=330)  # type: ignore[arg-type]
        loader = _OSMesaLoader()
        return _context_from_loader(loader)
    except GLUnavailableError:
        raise
    except Exception as error:
        raise GLUnavailableError(
            f"cannot create an OpenGL 3.3 context on {platform} ({error}); "
            f"install it with: apt-get install {APT_PACKAGES[platform]}"
        ) from error


def _context_from_loader(loader: _OSMesaLoader) -> moderngl.Context:
    # moderngl.init_context() does this too but installs the result as the process-wide default context.
    from moderngl import mgl  # type: ignore[attr-defined]

    ctx: Any = moderngl.Context.__new__(moderngl.Context)  # moderngl's private fields: untyped on purpose
    ctx.mglo, ctx.version_code = mgl.create_context(context=loader)
    ctx._info = None
    ctx._extensions = None
    ctx.extra = None
    ctx._gc_mode = None
    ctx._objects = deque()
    ctx._screen = ctx.detect_framebuffer(0)
    ctx.fbo = ctx.detect_framebuffer()
    ctx.mglo.fbo = ctx.fbo.mglo
    return ctx  # type: ignore[no-any-return]


def gl_info(ctx: moderngl.Context, platform: str, profile: DriverProfile | None = None) -> GLInfo:
    info = ctx.info
    return GLInfo(
        platform=platform,
        vendor=str(info["GL_VENDOR"]),
        renderer=str(info["GL_RENDERER"]),
        version=str(info["GL_VERSION"]),
        lp_variables=mesa_variables(),
        cpu=cpu_name(),
        profile=profile,
    )
