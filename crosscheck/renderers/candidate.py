"""An external program under test behind the Renderer contract (`--candidate "CMD {scene} {out}"`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from crosscheck.renderers import Support
from scenes.model import Scene

if TYPE_CHECKING:
    from crosscheck.candidate import CandidateRun


@dataclass(frozen=True)
class CandidateInfo:
    template: str

    def as_dict(self) -> dict[str, Any]:
        return {"renderer": "candidate", "command": self.template}


class CandidateRenderer:
    """Runs the candidate's command once per scene; the knobs are the CPU renderer's and do not reach it."""

    name = "candidate"

    def __init__(
        self,
        template: str,
        timeout: float,
        name: str = "candidate",
        deadline: float | None = None,
        keep_dir: Path | None = None,
    ) -> None:
        from crosscheck.candidate import check_template

        check_template(template)
        self.template = template
        self.timeout = timeout
        self.name = name
        self.deadline = deadline
        self.keep_dir = keep_dir
        self.info = CandidateInfo(template)
        self.last_run: CandidateRun | None = None  # its output and rerun line, for the report

    def supports(self, scene: Scene) -> Support:
        return Support.full()

    def render(self, scene: Scene, *, knobs: RenderKnobs = DEFAULT_KNOBS) -> Frame:
        from crosscheck.candidate import run_candidate_contained

        self.last_run = None
        self.last_run = run_candidate_contained(
            self.template, scene, self.timeout, deadline=self.deadline, name=self.name, keep_dir=self.keep_dir
        )
        return self.last_run.frame

    def release(self) -> None:
        pass
