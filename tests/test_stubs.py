"""The committed type stub of the extension is what nanobind generates from the current bindings."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

STUB = Path(__file__).resolve().parents[1] / "cpu_renderer" / "_core.pyi"


def test_stub_is_in_step_with_the_bindings(tmp_path: Path) -> None:
    fresh = tmp_path / "_core.pyi"
    subprocess.run(
        [sys.executable, "-m", "nanobind.stubgen", "-q", "-m", "cpu_renderer._core", "-o", str(fresh)],
        check=True,
    )
    assert fresh.read_text() == STUB.read_text(), "regenerate with: make stubs"
