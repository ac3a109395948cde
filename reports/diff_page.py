"""The page of `crosscheck diff --out DIR`: each changed scene with both runs' images side by side.

DIR gets diff.html, diff.json (the comparison as data), and under old/ and new/ copies of the images it shows
(each run's candidate image, and per changed reference its image, difference and classes), at their paths in
their reports, so that the page stands alone once the two reports are gone (a CI artifact). Each scene also gets
changes/<id>-<candidate>.png: the new candidate image, grey where it equals the old one, magenta where it differs.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from crosscheck.diff import SAME, RunDiff, SceneChange, image_cell, milliseconds, reference_cell
from reports.html import _environment, display_size, url

CHANGE_COLOR = (255, 0, 255)
_SHOWN = ("reference", "diff", "classes")


def _copy(run_folder: Path, relative: Any, target_root: Path, side: str) -> str | None:
    """Copy one image of a report into target_root/side/; its path relative to target_root, or None."""
    if not isinstance(relative, str) or not relative:
        return None
    source = (run_folder / relative).resolve()
    if not source.is_relative_to(run_folder) or not source.is_file():
        return None
    destination = target_root / side / relative
    if not destination.resolve().is_relative_to(target_root.resolve()):
        return None
    destination.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(source, destination)
    return f"{side}/{relative}"


def _change_image(diff: RunDiff, scene: SceneChange, out: Path) -> str | None:
    """changes/<id>-<candidate>.png: the new candidate image in grey, magenta where the old one differs."""
    from PIL import Image

    from crosscheck.diff import _read_rgb

    if scene.old is None or scene.new is None or not scene.image.pixels:
        return None
    before = _read_rgb(diff.old.folder, (scene.old.get("images") or {}).get("candidate"))
    after = _read_rgb(diff.new.folder, (scene.new.get("images") or {}).get("candidate"))
    if before is None or after is None or before.shape != after.shape:
        return None
    grey = after.astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)
    faded = np.repeat((160 + grey * (95 / 255)).astype(np.uint8)[:, :, None], 3, axis=2)
    faded[np.any(before != after, axis=2)] = CHANGE_COLOR
    relative = f"changes/{scene.id}-{scene.candidate or 'candidate'}.png"
    path = out / relative
    if not path.resolve().is_relative_to(out.resolve()):
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(faded).save(path)
    return relative


def _scene_view(diff: RunDiff, scene: SceneChange, out: Path) -> dict[str, Any]:
    old_images = (scene.old or {}).get("images") or {}
    new_images = (scene.new or {}).get("images") or {}
    either = scene.new or scene.old or {}
    references = []
    for ref in scene.references:
        if not ref.changed:
            continue
        old_outcome = ((scene.old or {}).get("references") or {}).get(ref.name) or {}
        new_outcome = ((scene.new or {}).get("references") or {}).get(ref.name) or {}
        images = []
        for what in _SHOWN:
            before = _copy(diff.old.folder, (old_outcome.get("images") or {}).get(what), out, "old")
            after = _copy(diff.new.folder, (new_outcome.get("images") or {}).get(what), out, "new")
            if before or after:
                images.append(
                    {"what": what, "old": url(before) if before else None, "new": url(after) if after else None}
                )
        references.append(
            {
                "name": ref.name,
                "cell": reference_cell(ref),
                "old_verdict": old_outcome.get("verdict") or old_outcome.get("skipped") or "",
                "new_verdict": new_outcome.get("verdict") or new_outcome.get("skipped") or "",
                "images": images,
            }
        )
    old_candidate = _copy(diff.old.folder, old_images.get("candidate"), out, "old")
    new_candidate = _copy(diff.new.folder, new_images.get("candidate"), out, "new")
    change = _change_image(diff, scene, out)
    return {
        "s": scene,
        "name": scene.name,
        "display": display_size(either.get("size") or [1, 1]),
        "old_candidate": url(old_candidate) if old_candidate else None,
        "new_candidate": url(new_candidate) if new_candidate else None,
        "change": url(change) if change else None,
        "image": image_cell(scene.image),
        "references": references,
        "seconds": (milliseconds(scene.old_seconds), milliseconds(scene.new_seconds)),
    }


def diff_document(diff: RunDiff) -> dict[str, Any]:
    """The comparison as JSON: both folders, what differs around the runs, and each changed scene."""

    def scene(s: SceneChange) -> dict[str, Any]:
        return {
            "id": s.id,
            "candidate": s.candidate,
            "stage": s.stage,
            "kind": s.kind,
            "old_status": s.old_status,
            "new_status": s.new_status,
            "image": asdict(s.image),
            "references": [asdict(r) for r in s.references if r.changed],
            "old_seconds": s.old_seconds,
            "new_seconds": s.new_seconds,
            "inputs_changed": s.inputs_changed,
        }

    return {
        "old": str(diff.old.folder),
        "new": str(diff.new.folder),
        "provenance": [{"what": w, "old": a, "new": b} for w, a, b in diff.provenance],
        "counts": {k: diff.count(k) for k in ("regressed", "fixed", "changed", "added", "removed", SAME)},
        "scenes": [scene(s) for s in diff.changed],
    }


def write_diff_page(diff: RunDiff, out: Path) -> Path:
    """Write diff.html (and diff.json, and the images it shows) into `out`; returns the page's path."""
    out.mkdir(parents=True, exist_ok=True)
    views = [_scene_view(diff, s, out) for s in diff.changed]
    order = {"regressed": 0, "fixed": 1, "changed": 2, "added": 3, "removed": 4}
    views.sort(key=lambda v: order.get(v["s"].kind, 5))
    html = (
        _environment()
        .get_template("diff.html.j2")
        .render(
            diff=diff,
            views=views,
            root="",
            gl_line=f"{diff.old.folder} → {diff.new.folder}",
            counts={k: diff.count(k) for k in ("regressed", "fixed", "changed", "added", "removed", SAME)},
            old_generated=diff.old.document.get("generated", ""),
            new_generated=diff.new.document.get("generated", ""),
        )
    )
    page = out / "diff.html"
    page.write_text(html, encoding="utf-8")
    (out / "diff.json").write_text(json.dumps(diff_document(diff), indent=2, default=str), encoding="utf-8")
    return page
