"""The committed type stubs of the extensions are what nanobind generates from the current bindings."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    ("module", "stub"),
    [("cpu_renderer._core", "cpu_renderer/_core.pyi"), ("reports._oracle_kernel", "reports/_oracle_kernel.pyi")],
)
def test_stub_is_in_step_with_the_bindings(tmp_path: Path, module: str, stub: str) -> None:
    fresh = tmp_path / Path(stub).name
    subprocess.run([sys.executable, "-m", "nanobind.stubgen", "-q", "-m", module, "-o", str(fresh)], check=True)
    assert fresh.read_text() == (ROOT / stub).read_text(), "regenerate with: make stubs"
