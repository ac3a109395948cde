"""Shared fixtures. The GL platform comes from CROSSCHECK_PLATFORM (egl by default, or osmesa)."""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import pytest

PLATFORM = os.environ.get("CROSSCHECK_PLATFORM", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", PLATFORM)  # before anything imports PyOpenGL


@pytest.fixture(scope="session")
def moderngl_renderer() -> Iterator[Any]:
    from crosscheck.renderers import RendererConfig, create_renderer

    renderer = create_renderer("moderngl", RendererConfig(PLATFORM))
    yield renderer
    renderer.release()


@pytest.fixture(scope="session")
def pyrender_renderer() -> Iterator[Any]:
    from crosscheck.renderers import RendererConfig, create_renderer

    renderer = create_renderer("pyrender", RendererConfig(PLATFORM))
    yield renderer
    renderer.release()
