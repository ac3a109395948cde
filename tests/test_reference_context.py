"""Headless GL contexts: both platforms start, and a missing library gives an error naming the apt package."""

from __future__ import annotations

import ctypes
import os
from pathlib import Path
from typing import Any

import pytest

from crosscheck.cli import main
from reference import context
from reference.context import GLUnavailableError, create_context, gl_info

pytestmark = pytest.mark.gl


@pytest.mark.parametrize("platform", ["egl", "osmesa"])
def test_reference_context_starts_and_reports_the_implementation(platform: str) -> None:
    ctx = create_context(platform)
    info = gl_info(ctx, platform)
    assert info.platform == platform and info.renderer and info.version.startswith(("3.", "4."))
    ctx.release()


def test_reference_missing_osmesa_names_the_package(monkeypatch: pytest.MonkeyPatch) -> None:
    def missing(name: str, *args: Any, **kwargs: Any) -> Any:
        raise OSError(f"{name}: cannot open shared object file")

    monkeypatch.setattr(context.ctypes.util, "find_library", lambda name: None)
    monkeypatch.setattr(ctypes, "CDLL", missing)
    with pytest.raises(GLUnavailableError, match=r"OSMesa is not available .*apt-get install libosmesa6"):
        create_context("osmesa")


def test_reference_failing_egl_names_the_packages(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_display(**kwargs: Any) -> Any:
        raise Exception("eglGetDisplay failed")

    monkeypatch.setattr(context.moderngl, "create_standalone_context", no_display)
    monkeypatch.setenv("PYOPENGL_PLATFORM", os.environ.get("PYOPENGL_PLATFORM", "egl"))  # the run sets it to egl
    with pytest.raises(GLUnavailableError, match=r"on egl \(eglGetDisplay failed\); .*libegl1 libegl-mesa0"):
        create_context("egl")


def test_reference_unknown_platform() -> None:
    with pytest.raises(ValueError, match="unknown GL platform 'glx'; expected one of egl, osmesa"):
        create_context("glx")


def test_reference_no_gl_makes_the_run_exit_2(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    def no_display(**kwargs: Any) -> Any:
        raise Exception("eglInitialize failed")

    monkeypatch.setattr(context.moderngl, "create_standalone_context", no_display)
    monkeypatch.setenv("PYOPENGL_PLATFORM", os.environ.get("PYOPENGL_PLATFORM", "egl"))  # the run sets it to egl
    scene = Path(__file__).resolve().parents[1] / "scenes" / "lines" / "lab_fig3_constant.toml"
    code = main(["run", "--jobs", "1", "--reference", "moderngl", "--scene", str(scene), "--out", str(tmp_path)])
    assert code == 2
    assert "apt-get install libegl1" in capsys.readouterr().err
