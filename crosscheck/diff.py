"""`crosscheck diff OLD NEW [--out DIR]`: what changed between two runs' reports.

Scenes are keyed by id (and candidate, in a class run). For each scene: the verdict on both sides (regressed:
passed before, failed or not judged now; fixed: the other way), per reference the differing pixels, the largest
channel error and the pixel classes, the candidate's own image against itself (how many pixels changed, by how
much), the times, and whether the scene's inputs changed (the provenance's content hashes). Provenance that
differs (commit, knobs, mode, drivers, package versions) is listed first: it says whether the comparison is of the
renderer or of its surroundings.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from reports.compare import CLASSES

REGRESSED, FIXED, CHANGED, ADDED, REMOVED, SAME = "regressed", "fixed", "changed", "added", "removed", "same"


class DiffError(ValueError):
    """A report that cannot be read: exit 2 with this message."""


@dataclass(frozen=True)
class Run:
    """One side of the comparison: its report folder and results.json."""

    folder: Path
    document: dict[str, Any]

    @property
    def scenes(self) -> dict[tuple[str, str], dict[str, Any]]:
        return {_key(r): r for r in self.document["scenes"]}


def _key(result: dict[str, Any]) -> tuple[str, str]:
    return str(result["id"]), str((result.get("candidate") or {}).get("name", ""))


def read_run(path: Path, side: str) -> Run:
    """A report folder (or its results.json)."""
    folder, file = (path, path / "results.json") if path.is_dir() else (path.parent, path)
    try:
        document = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DiffError(f"{side} {file}: no such file (expected a report folder holding results.json)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise DiffError(f"{side} {file}: cannot read it as a report's results.json ({error})") from None
    if not isinstance(document, dict) or not isinstance(document.get("scenes"), list):
        raise DiffError(f"{side} {file}: no 'scenes' list: not a crosscheck results.json")
    for n, result in enumerate(document["scenes"]):
        if not isinstance(result, dict) or not isinstance(result.get("id"), str):
            raise DiffError(f"{side} {file}: scenes[{n}]: expected a scene result with an 'id'")
    return Run(folder.resolve(), document)


def status(result: dict[str, Any] | None) -> str:
    """passed, failed, error, or absent."""
    if result is None:
        return "absent"
    if result.get("status") in ("passed", "failed", "error"):
        return str(result["status"])
    return "passed" if result.get("passed") else "failed"


def _seconds(timings: Any) -> float | None:
    if not isinstance(timings, dict):
        return None
    values = [float(v) for v in timings.values() if isinstance(v, (int, float)) and math.isfinite(v)]
    return sum(values) if values else None


@dataclass
class ReferenceChange:
    """One reference's numbers on both sides (None where that side did not compare)."""

    name: str
    old_status: str
    new_status: str
    old_pixels: int | None
    new_pixels: int | None
    old_max_error: float | None
    new_max_error: float | None
    classes: dict[str, tuple[int, int]]  # class -> (old, new), the classes that changed
    old_seconds: float | None
    new_seconds: float | None

    @property
    def changed(self) -> bool:
        return (
            self.old_status != self.new_status
            or self.old_pixels != self.new_pixels
            or self.old_max_error != self.new_max_error
            or bool(self.classes)
        )


@dataclass
class ImageChange:
    """The candidate's image of the scene, old against new: pixels differing in any channel, and the largest
    channel difference; `note` when they could not be compared."""

    pixels: int | None = None
    max_error: int | None = None
    note: str | None = None


@dataclass
class SceneChange:
    id: str
    candidate: str
    stage: str
    kind: str  # regressed, fixed, changed, added, removed, same
    old_status: str
    new_status: str
    old: dict[str, Any] | None
    new: dict[str, Any] | None
    references: list[ReferenceChange] = field(default_factory=list)
    image: ImageChange = field(default_factory=ImageChange)
    old_seconds: float | None = None
    new_seconds: float | None = None
    inputs_changed: bool | None = None  # the scene file or a file it loads has another hash (None: unknown)

    @property
    def name(self) -> str:
        return str((self.new or self.old or {}).get("name") or self.id)


@dataclass
class RunDiff:
    old: Run
    new: Run
    scenes: list[SceneChange]
    provenance: list[tuple[str, Any, Any]]  # (what, old, new) for what differs

    @property
    def changed(self) -> list[SceneChange]:
        return [s for s in self.scenes if s.kind != SAME]

    @property
    def regressed(self) -> list[SceneChange]:
        return [s for s in self.scenes if s.kind == REGRESSED]

    def count(self, kind: str) -> int:
        return sum(1 for s in self.scenes if s.kind == kind)


def _number(value: Any) -> float | None:
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def _reference_change(name: str, old: dict[str, Any] | None, new: dict[str, Any] | None) -> ReferenceChange:
    def outcome_status(o: dict[str, Any] | None) -> str:
        if o is None:
            return "absent"
        if o.get("skipped"):
            return "skipped"
        if o.get("status") == "error":
            return "error"
        return "passed" if o.get("passed") else "failed"

    old_classes = (old or {}).get("classes") or {}
    new_classes = (new or {}).get("classes") or {}
    classes = {
        c: (int(old_classes.get(c, 0)), int(new_classes.get(c, 0)))
        for c in dict.fromkeys([*CLASSES, *old_classes, *new_classes])
        if old_classes.get(c, 0) != new_classes.get(c, 0)
    }
    pixels = [(o or {}).get("differing_pixels") for o in (old, new)]
    return ReferenceChange(
        name=name,
        old_status=outcome_status(old),
        new_status=outcome_status(new),
        old_pixels=int(pixels[0]) if isinstance(pixels[0], int) else None,
        new_pixels=int(pixels[1]) if isinstance(pixels[1], int) else None,
        old_max_error=_number((old or {}).get("max_error")),
        new_max_error=_number((new or {}).get("max_error")),
        classes=classes,
        old_seconds=_seconds((old or {}).get("timings")),
        new_seconds=_seconds((new or {}).get("timings")),
    )


def _read_rgb(folder: Path, relative: Any) -> npt.NDArray[np.uint8] | None:
    if not isinstance(relative, str) or not relative:
        return None
    path = (folder / relative).resolve()
    if not path.is_relative_to(folder) or not path.is_file():
        return None
    from PIL import Image

    try:
        with Image.open(path) as image:
            return np.asarray(image.convert("RGB"), dtype=np.uint8)
    except (OSError, ValueError):
        return None


def image_change(old: Run, new: Run, old_result: dict[str, Any], new_result: dict[str, Any]) -> ImageChange:
    """The candidate's image on both sides, compared pixel by pixel."""
    before = _read_rgb(old.folder, (old_result.get("images") or {}).get("candidate"))
    after = _read_rgb(new.folder, (new_result.get("images") or {}).get("candidate"))
    if before is None or after is None:
        return ImageChange(note="no candidate image on " + ("both sides" if before is after else "one side"))
    if before.shape != after.shape:
        return ImageChange(
            note=f"sizes differ: {before.shape[1]}x{before.shape[0]} → {after.shape[1]}x{after.shape[0]}"
        )
    delta = np.abs(before.astype(np.int16) - after.astype(np.int16))
    return ImageChange(pixels=int(np.count_nonzero(delta.max(axis=2))), max_error=int(delta.max(initial=0)))


def _scene_inputs(document: dict[str, Any]) -> dict[str, Any]:
    return dict((document.get("provenance") or {}).get("scenes") or {})


def _inputs_changed(old: Run, new: Run, scene_id: str) -> bool | None:
    before, after = _scene_inputs(old.document).get(scene_id), _scene_inputs(new.document).get(scene_id)
    if not isinstance(before, dict) or not isinstance(after, dict):
        return None
    return bool(before.get("sha256") != after.get("sha256") or before.get("loads") != after.get("loads"))


def _kind(old_status: str, new_status: str, changed: bool) -> str:
    if old_status == "absent":
        return ADDED
    if new_status == "absent":
        return REMOVED
    if old_status == "passed" and new_status != "passed":
        return REGRESSED
    if old_status != "passed" and new_status == "passed":
        return FIXED
    return CHANGED if changed or old_status != new_status else SAME


def scene_change(old: Run, new: Run, key: tuple[str, str]) -> SceneChange:
    before, after = old.scenes.get(key), new.scenes.get(key)
    either = after or before
    assert either is not None
    old_refs: dict[str, Any] = (before or {}).get("references") or {}
    new_refs: dict[str, Any] = (after or {}).get("references") or {}
    names = dict.fromkeys([*old_refs, *new_refs])
    references = [_reference_change(name, old_refs.get(name), new_refs.get(name)) for name in names]
    image = image_change(old, new, before, after) if before and after else ImageChange()
    old_status, new_status = status(before), status(after)
    changed = any(r.changed for r in references) or bool(image.pixels)
    return SceneChange(
        id=key[0],
        candidate=key[1],
        stage=str(either.get("stage", "")),
        kind=_kind(old_status, new_status, changed),
        old_status=old_status,
        new_status=new_status,
        old=before,
        new=after,
        references=references,
        image=image,
        old_seconds=_seconds(((before or {}).get("candidate") or {}).get("timings")),
        new_seconds=_seconds(((after or {}).get("candidate") or {}).get("timings")),
        inputs_changed=_inputs_changed(old, new, key[0]),
    )


def provenance_differences(old: dict[str, Any], new: dict[str, Any]) -> list[tuple[str, Any, Any]]:
    """(what, old, new) for each thing of the runs' surroundings that differs."""
    before, after = old.get("provenance") or {}, new.get("provenance") or {}
    rows: list[tuple[str, Any, Any]] = []
    for what, a, b in (
        ("commit", before.get("commit"), after.get("commit")),
        ("dirty tree", before.get("dirty"), after.get("dirty")),
        ("mode", old.get("mode"), new.get("mode")),
        ("candidate", old.get("candidate"), new.get("candidate")),
        ("references", old.get("references"), new.get("references")),
        ("platform", old.get("platform"), new.get("platform")),
    ):
        if a != b:
            rows.append((what, a, b))
    for group, a_map, b_map in (
        ("knob", old.get("knobs") or {}, new.get("knobs") or {}),
        ("package", before.get("packages") or {}, after.get("packages") or {}),
    ):
        for name in dict.fromkeys([*a_map, *b_map]):
            if a_map.get(name) != b_map.get(name):
                rows.append((f"{group} {name}", a_map.get(name), b_map.get(name)))
    drivers_a, drivers_b = before.get("drivers") or {}, after.get("drivers") or {}
    for name in dict.fromkeys([*drivers_a, *drivers_b]):
        if drivers_a.get(name) != drivers_b.get(name):
            rows.append((f"driver {name}", drivers_a.get(name), drivers_b.get(name)))
    return rows


def compare_runs(old: Run, new: Run) -> RunDiff:
    keys = list(dict.fromkeys([*old.scenes, *new.scenes]))
    return RunDiff(
        old, new, [scene_change(old, new, key) for key in keys], provenance_differences(old.document, new.document)
    )


def _fmt(value: float | None, digits: int = 0) -> str:
    if value is None:
        return "—"
    return f"{value:.{digits}f}" if digits else str(round(value))


def _arrow(before: float | None, after: float | None, digits: int = 0) -> str:
    if before == after:
        return _fmt(after, digits)
    return f"{_fmt(before, digits)} → {_fmt(after, digits)}"


def reference_cell(ref: ReferenceChange) -> str:
    """A reference's change in one cell: pixels (old → new), max error, the classes that moved."""
    text = f"{_arrow(ref.old_pixels, ref.new_pixels)} px, max {_arrow(ref.old_max_error, ref.new_max_error)}"
    if ref.classes:
        text += " (" + ", ".join(f"{c} {a}→{b}" for c, (a, b) in ref.classes.items()) + ")"
    if ref.old_status != ref.new_status:
        text += f" [{ref.old_status}→{ref.new_status}]"
    return text


def image_cell(image: ImageChange) -> str:
    if image.note:
        return image.note
    if image.pixels is None:
        return "—"
    return f"{image.pixels} px (max {image.max_error})" if image.pixels else "identical"


def milliseconds(seconds: float | None) -> float | None:
    return None if seconds is None else 1000 * seconds


def print_diff(diff: RunDiff, console: Any) -> None:
    """The comparison as rich tables: what of the surroundings differs, then each changed scene."""
    from rich.console import Console
    from rich.table import Table

    if diff.provenance:
        surroundings = Table(title="what differs besides the scenes")
        for column in ("", "old", "new"):
            surroundings.add_column(column)
        for what, before, after in diff.provenance:
            surroundings.add_row(what, json.dumps(before), json.dumps(after))
        console.print(surroundings)
    references = list(dict.fromkeys(r.name for s in diff.scenes for r in s.references))
    table = Table(title=f"{len(diff.changed)} of {len(diff.scenes)} scenes changed")
    table.add_column("scene", no_wrap=True)  # ids whole, so that they can be searched for and copied
    for column in ("verdict", "candidate image", *(f"vs {r}" for r in references), "candidate ms"):
        table.add_column(column)
    style = {REGRESSED: "red", FIXED: "green", ADDED: "cyan", REMOVED: "yellow", CHANGED: ""}
    for scene in diff.changed:
        by_name = {r.name: r for r in scene.references}
        verdict = scene.kind if scene.old_status == scene.new_status else f"{scene.old_status} → {scene.new_status}"
        if scene.kind in (REGRESSED, FIXED):
            verdict = f"{scene.kind.upper()}: {scene.old_status} → {scene.new_status}"
        name = scene.id + (f" ({scene.candidate})" if scene.candidate not in ("", "cpu_renderer") else "")
        if scene.inputs_changed:
            name += " [inputs changed]"
        table.add_row(
            name,
            f"[{style[scene.kind]}]{verdict}[/]" if style[scene.kind] else verdict,
            image_cell(scene.image),
            *(reference_cell(by_name[r]) if r in by_name and by_name[r].changed else "" for r in references),
            _arrow(milliseconds(scene.old_seconds), milliseconds(scene.new_seconds), 1),
        )
    # Piped into a file or a CI log, rich would fold the table into 80 columns: give it room instead.
    wide = console if console.is_terminal else Console(file=console.file, width=max(console.width, 240))
    wide.print(table)
    old_seconds = diff.old.document.get("run_seconds")
    new_seconds = diff.new.document.get("run_seconds")
    counts = ", ".join(f"{diff.count(k)} {k}" for k in (REGRESSED, FIXED, CHANGED, ADDED, REMOVED) if diff.count(k))
    console.print(
        f"{counts or 'nothing changed'}; run time {_arrow(_number(old_seconds), _number(new_seconds), 1)} s",
        highlight=False,
    )
