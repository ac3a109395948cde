"""The HTML report: index.html (summary), one page per stage, and results.json beside them."""

from __future__ import annotations

import json
import math
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from jinja2 import Environment, PackageLoader, select_autoescape

from crosscheck.knobs import RenderKnobs
from reports.compare import CLASSES
from reports.images import CLASS_COLORS
from reports.tolerance import HALFSPACE_DEFAULT, HALFSPACE_DEFAULTS, STAGE_DEFAULTS
from scenes.model import STAGES

# Small scenes are shown enlarged by an integer factor so that single pixels stay visible.
TARGET_DISPLAY = 200


def display_size(size: list[int]) -> tuple[int, int]:
    width, height = size
    zoom = max(1, TARGET_DISPLAY // max(width, height))
    return width * zoom, height * zoom


def _environment() -> Environment:
    return Environment(loader=PackageLoader("reports", "templates"), autoescape=select_autoescape(["j2"]))


def _gl_line(gl: dict[str, Any]) -> str:
    if not gl:
        return "no OpenGL reference"
    return f"{gl['renderer']} · OpenGL {gl['version']} · {gl['platform'].upper()} · {gl['cpu']}"


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def write_report(results: list[dict[str, Any]], out_dir: Path, meta: dict[str, Any]) -> Path:
    """Write the report into out_dir; returns the path of index.html."""
    out_dir.mkdir(parents=True, exist_ok=True)
    env = _environment()
    gl: dict[str, Any] = next(
        (o["gl"] for r in results for o in r["references"].values() if "version" in (o.get("gl") or {})),
        {},
    )
    references = list(meta.get("references", []))
    knobs = RenderKnobs(**meta["knobs"]) if "knobs" in meta else RenderKnobs()
    common = {
        "mode": f"{meta.get('mode', 'lab')} ({knobs.describe()})",
        "gl_line": _gl_line(gl),
        "class_colors": CLASS_COLORS,
        "classes": CLASSES,
    }
    stages_present = [s for s in STAGES if any(r["stage"] == s for r in results)]
    for result in results:
        result["display"] = display_size(result["size"])
    summary = []
    for stage in stages_present:
        stage_results = [r for r in results if r["stage"] == stage]
        differing: dict[str, dict[str, int]] = {}
        for ref in references:
            outcomes = [r["references"].get(ref, {}) for r in stage_results]
            drawn = [o for o in outcomes if "classes" in o]
            if drawn:
                totals = {c: sum(o["classes"][c] for o in drawn) for c in CLASSES}
                differing[ref] = {"total": sum(o["differing_pixels"] for o in drawn), **totals}
        default = STAGE_DEFAULTS.get(stage)
        if knobs.raster == "halfspace" and knobs.subpixel_bits == 8 and stage != "lines":
            default = HALFSPACE_DEFAULTS.get(stage, HALFSPACE_DEFAULT)
        summary.append(
            {
                "name": stage,
                "count": len(stage_results),
                "passed": sum(1 for r in stage_results if r["passed"]),
                "failed": sum(1 for r in stage_results if not r["passed"]),
                "differing": differing,
                "tolerance": default.describe() if default else "per scene",
            }
        )
        page = env.get_template("stage.html.j2").render(
            stage=stage,
            all_stages=stages_present,
            scenes=stage_results,
            passed=sum(1 for r in stage_results if r["passed"]),
            **common,
        )
        (out_dir / f"{stage}.html").write_text(page, encoding="utf-8")
    generated = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    index = env.get_template("index.html.j2").render(
        stages=summary,
        references=references,
        all_passed=all(r["passed"] for r in results),
        total=len(results),
        total_passed=sum(1 for r in results if r["passed"]),
        candidate=meta.get("candidate", "cpu_renderer"),
        generated=generated,
        run_seconds=meta.get("run_seconds", 0.0),
        gl=gl,
        trade=(out_dir / "trade.html").exists(),
        oracle_count=sum(1 for r in results if "oracle" in r["references"]),
        **common,
    )
    (out_dir / "index.html").write_text(index, encoding="utf-8")
    document = {"generated": generated, **meta, "gl": gl, "summary": summary, "scenes": results}
    (out_dir / "results.json").write_text(json.dumps(_json_safe(document), indent=2), encoding="utf-8")
    return out_dir / "index.html"
