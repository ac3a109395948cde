"""`crosscheck selftest`: the judge proves itself on the bug zoo (crosscheck.zoo).

Every zoo renderer runs as an external candidate, exactly as a student's would, over library scenes of its
stages where its mistake can show. A known-bad renderer must be caught (the scene fails) and diagnosed (its bug
among the scene's diagnoses); a correct one (each legal fill convention) must pass. The run compares with
moderngl in the gl-exact mode (the zoo draws on exact vertices, as GL does) and with the lab by the lab's rules
(on the 3D stages its rule for segments alone). Exit 0 only when every cell of the matrix is right.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from crosscheck.knobs import MODES
from crosscheck.run import RunOptions, run
from scenes import library_paths, load_scene
from scenes.model import STAGES

TWO_D = ("lines", "triangles", "interpolation")


@dataclass
class Cell:
    """One zoo renderer on one stage."""

    entry: str
    stage: str
    correct: bool
    bug: str | None
    scenes: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    diagnosed: list[str] = field(default_factory=list)
    diagnoses: dict[str, list[str]] = field(default_factory=dict)

    @property
    def caught(self) -> bool:
        return bool(self.scenes) and len(self.failed) == len(self.scenes)

    @property
    def right(self) -> bool:
        if self.correct:
            return not self.failed
        return self.caught and len(self.diagnosed) == len(self.scenes)

    def to_json(self) -> dict[str, Any]:
        return {
            "entry": self.entry, "stage": self.stage, "correct": self.correct, "bug": self.bug,
            "scenes": self.scenes, "failed": self.failed, "diagnosed": self.diagnosed,
            "diagnoses": self.diagnoses, "right": self.right,
        }  # fmt: skip


def _matches(bug: str, diagnosis: str) -> bool:
    """A diagnosis names the bug: the same id, or the same kind with its detail (swapped-channels:red-blue)."""
    return diagnosis == bug or diagnosis.split(":")[0] == bug.split(":")[0]


def selftest(
    entries: list[str] | None = None,
    *,
    per_stage: int = 2,
    jobs: int = 2,
    platform: str = "egl",
    stages: tuple[str, ...] = STAGES,
) -> list[Cell]:
    """Run the zoo (or the named entries, on the given stages) and return its detection matrix."""
    from crosscheck.zoo import ZOO

    names = entries or list(ZOO)
    cells: list[Cell] = []
    for name in names:
        entry = ZOO[name]
        chosen_stages = [s for s in stages if entry.correct or s in entry.stages]
        template = f"{sys.executable} -m crosscheck.zoo {name} {{scene}} {{out}}"
        chosen: dict[str, list[Path]] = {}
        for stage in chosen_stages:
            # A correct renderer must pass everywhere; a bug is looked for where it can show.
            # (Visibility costs a render of the bug, so it is asked only until enough scenes are found.)
            paths: list[Path] = []
            for path in library_paths([stage]):
                if len(paths) == per_stage:
                    break
                if entry.correct or entry.visible_on(load_scene(path)):
                    paths.append(path)
            if paths:
                chosen[stage] = paths
        for group, references in ((TWO_D, ("lab", "moderngl")), (None, ("lab", "moderngl"))):
            paths = [p for s, ps in chosen.items() if (s in TWO_D) == (group is not None) for p in ps]
            if not paths:
                continue
            with tempfile.TemporaryDirectory(prefix="crosscheck-selftest-") as out:
                options = RunOptions(
                    scene_paths=tuple(p.resolve() for p in paths), out_dir=Path(out), references=references,
                    platform=platform, jobs=max(1, min(jobs, len(paths))), candidate=template,
                    candidate_timeout=120.0, knobs=MODES["gl-exact"],
                )  # fmt: skip
                results = run(options)
            for result in results:
                cell = next((c for c in cells if c.entry == name and c.stage == result.stage), None)
                if cell is None:
                    cell = Cell(name, result.stage, entry.correct, entry.bug)
                    cells.append(cell)
                cell.scenes.append(result.id)
                bugs = [d["bug"] for d in result.diagnoses]
                cell.diagnoses[result.id] = bugs
                if not result.passed:
                    cell.failed.append(result.id)
                if entry.bug is not None and any(_matches(entry.bug, b) for b in bugs):
                    cell.diagnosed.append(result.id)
    return cells


def print_matrix(cells: list[Cell]) -> None:
    from rich.console import Console
    from rich.table import Table

    stages = [s for s in STAGES if any(c.stage == s for c in cells)]
    table = Table(title="selftest: the bug zoo against the judge")
    table.add_column("renderer")
    for stage in stages:
        table.add_column(stage, justify="center")
    for name in dict.fromkeys(c.entry for c in cells):
        row = [name]
        for stage in stages:
            cell = next((c for c in cells if c.entry == name and c.stage == stage), None)
            if cell is None:
                row.append("")
            elif cell.correct:
                row.append("[green]pass[/green]" if cell.right else f"[red]FAILED {len(cell.failed)}[/red]")
            elif cell.right:
                row.append("[green]caught+diag[/green]")
            elif cell.caught:
                row.append("[yellow]caught, diag wrong[/yellow]")
            else:
                row.append(f"[red]MISSED {len(cell.scenes) - len(cell.failed)}/{len(cell.scenes)}[/red]")
        table.add_row(*row)
    Console(stderr=True).print(table)


def command_selftest(entries: list[str] | None, per_stage: int, jobs: int, platform: str, out: Path | None) -> int:
    started = time.perf_counter()
    cells = selftest(entries, per_stage=per_stage, jobs=jobs, platform=platform)
    print_matrix(cells)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        document = {"seconds": time.perf_counter() - started, "cells": [c.to_json() for c in cells]}
        (out / "selftest.json").write_text(json.dumps(document, indent=2), encoding="utf-8")
    return 0 if all(c.right for c in cells) else 1
