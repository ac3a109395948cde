"""The Renderer contract every side of the cross-check follows, and the one registry the CLI, the runner and the
bench create renderers from: the CPU renderer, the OpenGL references (moderngl, pyrender), the numpy oracle of
the lab's step, and external candidate programs.

The registry imports each renderer only when it is created: the GL references import this module for `Support`,
and a process that never draws with pyrender never imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from crosscheck.frame import Frame
    from crosscheck.knobs import RenderKnobs
    from scenes.model import Scene


@dataclass(frozen=True)
class Support:
    """Whether a renderer draws a scene, and how its image may be judged.

    drawn: False when the renderer cannot draw the scene at all (`reason` says why; the report shows it).
    geometry_only: the renderer draws by its own model (pyrender's lighting): only its silhouette and depth map
        are judged, its colour image is shown for information (`reason` says why, as the report says it).
    """

    drawn: bool
    reason: str = ""
    geometry_only: bool = False

    @staticmethod
    def full() -> Support:
        return Support(True)

    @staticmethod
    def not_drawn(reason: str) -> Support:
        return Support(False, reason)


class Info(Protocol):
    def as_dict(self) -> dict[str, Any]: ...


@runtime_checkable
class Renderer(Protocol):
    """What the runner, the CLI and the bench need of a renderer."""

    name: str

    @property
    def info(self) -> Info: ...

    def supports(self, scene: Scene) -> Support: ...

    def render(self, scene: Scene, *, knobs: RenderKnobs) -> Frame: ...

    def release(self) -> None: ...


@dataclass(frozen=True)
class RendererConfig:
    """What creating a renderer may need: the GL platform, and for a candidate its command, name, time limit per
    scene, the run's deadline (a time.monotonic() instant) and the folder its reruns and leftovers go to."""

    platform: str = "egl"
    candidate: str | None = None
    candidate_timeout: float = 60.0
    candidate_name: str = "candidate"
    deadline: float | None = None
    keep_dir: Path | None = None
    threads: int = 1  # the CPU renderer's (0: every core); the pictures are the same for any number


REFERENCES = ("moderngl", "pyrender")
# A candidate is judged by the lab's rules too, by default: against this project's renderer in the lab's mode.
CANDIDATE_REFERENCES = ("lab", "moderngl", "pyrender")
RENDERERS = ("cpu", "lab", "moderngl", "pyrender", "oracle", "candidate")


def create_renderer(name: str, config: RendererConfig | None = None) -> Renderer:
    """A new renderer by its registry name (see RENDERERS)."""
    config = config or RendererConfig()
    if name == "cpu":
        from crosscheck.renderers.cpu import CpuRenderer

        return CpuRenderer(threads=config.threads)
    if name == "lab":
        from crosscheck.renderers.cpu import LabRenderer

        return LabRenderer(threads=config.threads)
    if name == "moderngl":
        from crosscheck.renderers.cpu import clip_coordinates
        from reference.moderngl_renderer import ModernGLRenderer

        # In the half-space modes GL is handed the CPU renderer's own float32 clip coordinates, to compare
        # rasterization alone (an explicit choice, recorded in the renderer's info); the lab's mode lets GL
        # transform the vertices itself.
        return ModernGLRenderer(config.platform, clip_source=clip_coordinates)
    if name == "pyrender":
        from reference.pyrender_renderer import PyrenderRenderer

        return PyrenderRenderer(config.platform)
    if name == "oracle":
        from reference.oracle import OracleRenderer

        return OracleRenderer()
    if name == "candidate":
        from crosscheck.renderers.candidate import CandidateRenderer

        if config.candidate is None:
            raise ValueError("the candidate renderer needs a command (--candidate)")
        return CandidateRenderer(
            config.candidate, config.candidate_timeout, config.candidate_name, config.deadline, config.keep_dir
        )
    raise ValueError(f"unknown renderer {name!r}; expected one of {', '.join(RENDERERS)}")


__all__ = [
    "CANDIDATE_REFERENCES",
    "REFERENCES",
    "RENDERERS",
    "Renderer",
    "RendererConfig",
    "Support",
    "create_renderer",
]
