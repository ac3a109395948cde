"""An external program under test behind the Renderer contract (`--candidate "CMD {scene} {out}"`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from crosscheck.renderers import Support
from scenes.model import Scene


@dataclass(frozen=True)
class CandidateInfo:
    template: str

    def as_dict(self) -> dict[str, Any]:
        return {"renderer": "candidate", "command": self.template}


class CandidateRenderer:
    """Runs the candidate's command once per scene; the knobs are the CPU renderer's and do not reach it."""

    name = "candidate"

    def __init__(self, template: str, timeout: float) -> None:
        from crosscheck.candidate import check_template

        check_template(template)
        self.template = template
        self.timeout = timeout
        self.info = CandidateInfo(template)

    def supports(self, scene: Scene) -> Support:
        return Support.full()

    def render(self, scene: Scene, *, knobs: RenderKnobs = DEFAULT_KNOBS) -> Frame:
        from crosscheck.candidate import run_candidate

        return run_candidate(self.template, scene, self.timeout)

    def release(self) -> None:
        pass
