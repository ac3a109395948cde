"""The driver profile: the implementation named from GL_RENDERER, its tie rule and subpixel grid measured on the
probe pattern -- llvmpipe's here, softpipe's in a subprocess where Mesa has it."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from reference.profile import DriverProfile, classify_ties, identify
from tests.conftest import PLATFORM

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[1]
SOFTPIPE_ENV = {"GALLIUM_DRIVER": "softpipe", "LIBGL_ALWAYS_SOFTWARE": "1"}
LLVMPIPE_TIES = {"horizontal": "above", "vertical": "right", "diagonal": "right", "antidiagonal": "right"}


def _run_profile(env: dict[str, str]) -> dict[str, Any]:
    """`python -m reference.profile` under `env`: its JSON, or a skip saying why it could not run."""
    process = subprocess.run(
        [sys.executable, "-m", "reference.profile", PLATFORM],
        cwd=ROOT,
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        timeout=120,
    )
    if process.returncode != 0:
        pytest.skip(f"no context under {env}: {process.stderr.strip().splitlines()[-1:]}")
    profile: dict[str, Any] = json.loads(process.stdout)
    return profile


@pytest.mark.parametrize(
    ("renderer", "expected"),
    [
        ("llvmpipe (LLVM 15.0.6, 256 bits)", ("llvmpipe", "llvmpipe")),
        ("softpipe", ("softpipe", "softpipe")),
        ("zink (llvmpipe (LLVM 15.0.6, 256 bits))", ("zink", "llvmpipe")),
        ("zink Vulkan 1.3(llvmpipe (LLVM 15.0.6, 256 bits) (MESA_LLVMPIPE))", ("zink", "llvmpipe")),
        ("zink (NVIDIA GeForce RTX 3080)", ("zink", "other")),
        ("NVIDIA GeForce RTX 3080/PCIe/SSE2", ("other", "other")),
        ("AMD Radeon RX 6800 (navi21, LLVM 15.0.6, DRM 3.49, 6.1.0)", ("other", "other")),
        ("Mesa Intel(R) UHD Graphics 620 (KBL GT2)", ("other", "other")),
    ],
)
def test_driver_profile_identifies_the_implementation(renderer: str, expected: tuple[str, str]) -> None:
    assert identify(renderer) == expected


def test_driver_profile_classifies_tie_patterns() -> None:
    assert classify_ties(LLVMPIPE_TIES) == "gl-llvmpipe"
    assert classify_ties({**LLVMPIPE_TIES, "horizontal": "below"}) == "d3d-top-left"
    assert classify_ties({**LLVMPIPE_TIES, "vertical": "both"}) == "unknown"


def test_driver_profile_of_the_current_context_is_llvmpipe(moderngl_renderer: Any) -> None:
    if os.environ.get("GALLIUM_DRIVER", "llvmpipe") != "llvmpipe":
        pytest.skip(f"GALLIUM_DRIVER={os.environ['GALLIUM_DRIVER']} selects another implementation")
    profile: DriverProfile = moderngl_renderer.profile
    assert (profile.driver, profile.rasterizer) == ("llvmpipe", "llvmpipe")
    assert profile.tie_rule == "gl-llvmpipe" and dict(profile.ties) == LLVMPIPE_TIES and profile.ties_legal
    # lp_setup_tri.c: vertices in 24.8 fixed point.
    assert profile.subpixel_bits == 8 and profile.snaps
    assert profile.doubles and profile.fragment_primitive_id and profile.max_samples >= 4


def test_driver_profile_is_recorded_in_the_info(moderngl_renderer: Any) -> None:
    info = moderngl_renderer.info.as_dict()
    assert info["profile"] == moderngl_renderer.profile.as_dict()
    assert info["profile"]["renderer"] == info["renderer"] and info["profile"]["snaps"] is True
    json.dumps(info)  # results.json takes it as it is


def test_driver_profile_of_softpipe() -> None:
    profile = _run_profile(SOFTPIPE_ENV)
    if profile["driver"] != "softpipe":
        pytest.skip(f"softpipe is not available here (GL_RENDERER {profile['renderer']!r})")
    assert profile["rasterizer"] == "softpipe" and profile["glsl_version"] == 330
    # softpipe's rule, measured: a horizontal edge's centres go to the triangle above it (as llvmpipe's), the
    # others' to the triangle on their left (sp_setup.c starts a span at the centre right of x + 1/2, so a
    # right edge takes its centres and a left edge does not). Legal, but neither llvmpipe's nor D3D's.
    assert profile["ties"] == {"horizontal": "above", "vertical": "left", "diagonal": "left", "antidiagonal": "left"}
    assert profile["tie_rule"] == "unknown" and profile["ties_legal"]
    assert profile["subpixel_bits"] is None and not profile["snaps"]  # float positions, no fixed-point grid
    assert not profile["fragment_primitive_id"] and profile["max_samples"] == 1
