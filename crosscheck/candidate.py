"""An external program under test: `--candidate "CMD {scene} {out}"` draws a scene into a PPM or PNG file."""

from __future__ import annotations

import json
import shlex
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from crosscheck.frame import Frame
from cpu_renderer.io import load_image
from scenes.model import Scene

PLACEHOLDERS = ("{scene}", "{out}", "{scene_json}")


class CandidateError(RuntimeError):
    """The candidate failed, hung or wrote something unusable; the message says which."""


def check_template(template: str) -> None:
    if "{out}" not in template:
        raise ValueError(f"--candidate {template!r}: the command must contain {{out}}, the image it writes")


def run_candidate(template: str, scene: Scene, timeout: float) -> Frame:
    with tempfile.TemporaryDirectory(prefix="crosscheck-candidate-") as tmp:
        out = Path(tmp) / "candidate.ppm"
        scene_json = Path(tmp) / "scene.json"
        scene_json.write_text(json.dumps(scene.resolved(), indent=2), encoding="utf-8")
        scene_path = str(scene.path.resolve()) if scene.path else str(scene_json)
        command = (
            template.replace("{scene_json}", shlex.quote(str(scene_json)))
            .replace("{scene}", shlex.quote(scene_path))
            .replace("{out}", shlex.quote(str(out)))
        )
        started = time.perf_counter()
        try:
            completed = subprocess.run(
                command, shell=True, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL
            )
        except subprocess.TimeoutExpired:
            raise CandidateError(f"timed out after {timeout:g} s: {command}") from None
        elapsed = time.perf_counter() - started
        if completed.returncode != 0:
            tail = (completed.stderr or completed.stdout).strip().splitlines()[-3:]
            raise CandidateError(f"exited with status {completed.returncode}: {' | '.join(tail) or 'no output'}")
        if not out.exists():
            raise CandidateError(f"wrote no image at {{out}} ({out.name})")
        try:
            pixels = _load_any(out)
        except (ValueError, OSError) as error:
            raise CandidateError(f"wrote an unreadable image: {error}") from error
        if pixels.shape[:2] != (scene.height, scene.width):
            raise CandidateError(
                f"wrote a {pixels.shape[1]}x{pixels.shape[0]} image; the scene is {scene.width}x{scene.height}"
            )
        return Frame(color=pixels, timings={"render": elapsed})


def _load_any(path: Path) -> np.ndarray:
    """PPM or PNG whatever the file is called: the first bytes decide."""
    head = path.read_bytes()[:2]
    if head in (b"P3", b"P6"):
        return load_image(path)
    png = path.with_suffix(".png")
    path.rename(png)
    return load_image(png)
