"""Scenes: the model, the validating loader and the built-in library (one folder per stage)."""

from __future__ import annotations

from scenes.loader import SceneError, library_paths, load_library, load_scene, parse_scene
from scenes.model import STAGES, TOLERANCE_MODELS, Line2D, Scene, Tolerance, Triangle2D

__all__ = [
    "STAGES",
    "TOLERANCE_MODELS",
    "Line2D",
    "Scene",
    "SceneError",
    "Tolerance",
    "Triangle2D",
    "library_paths",
    "load_library",
    "load_scene",
    "parse_scene",
]
