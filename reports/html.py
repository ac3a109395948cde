"""The HTML report: index.html (summary), one page per stage, and results.json beside them.

Pages to look with: every image of one comparison (candidate, reference, swipe, blend, difference, classes, SSIM,
depth) zooms and pans together, crisp (nearest neighbour); hovering a pixel shows its coordinates and both sides'
colours, read from a per-scene pixel sidecar this module writes beside the images (colours decoded from the PNGs
already written, so it needs nothing but results.json and the report folder).

Primitive ids, depth and barycentric weights cannot be read back from the PNGs. Where the runner leaves them, it
writes beside an image file of the report (the candidate's, a reference's) a NumPy archive named after it:

    <image path>.ids.npz            e.g. img/mesh/beetle-candidate.png.ids.npz, img/mesh/beetle-moderngl.png.ids.npz

holding, each optional, for an image of H rows and W columns:

    primitive_id   int32   [H, W]     the primitive drawn at the pixel, -1 where nothing was drawn
    depth          float32 [H, W]     the depth the pixel kept, +inf where nothing was drawn
    weights        float32 [H, W, 3]  the barycentric weights of the pixel centre in that primitive (NaN: none)

read with `numpy.load(allow_pickle=False)`. An archive that is missing, unreadable, or whose arrays have another
shape is ignored (the tooltip then shows colours only); other dtypes are converted.

The pixel sidecar (written here, read by the page's script): `<candidate image stem>-pixels.js` next to the
candidate's image (or the first reference's when the candidate drew nothing), a script calling
`crosscheckPixels(key, {width, height, layers})` so that it loads from file:// pages, where fetch() cannot. Each
layer ("candidate", and "ref:<name>" per reference) maps a field (rgb, classes, primitive_id, depth, weights) to
{dtype, shape, data: base64 of zlib-compressed little-endian bytes}; a reference's rgb is stored as its difference
to the candidate's (modulo 256, `delta`), which is mostly zeros and compresses to little.

A "class run" (results from several candidates: distinct `candidate.name`) gets a class overview as index.html
(candidates x stages) and each candidate its own pages under `by-candidate/<name>/` (index.html and one page per
stage); a run of one candidate keeps index.html and `<stage>.html` in the report folder.
"""

from __future__ import annotations

import base64
import json
import math
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np
import numpy.typing as npt
from jinja2 import Environment, FileSystemBytecodeCache, PackageLoader, select_autoescape

from crosscheck.knobs import RenderKnobs
from reports.compare import CLASSES
from reports.images import CLASS_COLORS
from reports.tolerance import HALFSPACE_DEFAULT, HALFSPACE_DEFAULTS, STAGE_DEFAULTS
from scenes.model import STAGES

# Small scenes are shown enlarged by an integer factor so that single pixels stay visible (120x120 at 2x).
TARGET_DISPLAY = 256
# The zoom factors offered over that display, shared by every image of a comparison.
ZOOMS = (1, 2, 4, 8, 16, 32, 64)
# Thumbnails on the index fit this box (CSS pixels).
THUMB = 64
IDS_SUFFIX = ".ids.npz"
CLASS_PAGES = "by-candidate"
_NO_CLASS = 255
_CONFIDENCE_ORDER = {"high": 0, "medium": 1, "low": 2}


def display_size(size: list[int] | tuple[int, int]) -> tuple[int, int]:
    width, height = size
    zoom = max(1, round(TARGET_DISPLAY / max(width, height, 1)))
    return width * zoom, height * zoom


def thumb_size(size: list[int] | tuple[int, int]) -> tuple[int, int]:
    width, height = (max(1, int(v)) for v in size)
    scale = THUMB / max(width, height)
    return max(1, round(width * scale)), max(1, round(height * scale))


def _environment() -> Environment:
    # Compiled templates kept between runs (Jinja's per-user folder in the temporary directory, keyed by each
    # template's source): compiling the six costs 0.6 s, a third of writing a report.
    return Environment(
        loader=PackageLoader("reports", "templates"),
        autoescape=select_autoescape(["j2"]),
        bytecode_cache=FileSystemBytecodeCache(),
    )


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


def url(path: str, root: str = "") -> str:
    """A path of the report folder as an href: each segment percent-encoded (so `#`, `?`, `%` and spaces in file
    names still load), behind `root` (the way back from the page's folder, e.g. "../../")."""
    return root + "/".join(quote(segment, safe="") for segment in path.replace("\\", "/").split("/"))


def safe_id(text: str, taken: set[str], prefix: str = "") -> str:
    """`text` made an HTML id (letters, digits, `-`, `_`), unique among `taken` (which it joins)."""
    base = prefix + (re.sub(r"[^A-Za-z0-9_-]+", "-", text).strip("-") or "x")
    candidate, n = base, 1
    while candidate in taken:
        n += 1
        candidate = f"{base}-{n}"
    taken.add(candidate)
    return candidate


def diagnoses(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The scene's diagnoses, surest first (confidence: high/medium/low, or a number)."""
    items = [d for d in result.get("diagnoses") or [] if isinstance(d, dict) and d.get("sentence")]

    def rank(d: dict[str, Any]) -> float:
        c = d.get("confidence")
        if isinstance(c, (int, float)):
            return -float(c)
        return float(_CONFIDENCE_ORDER.get(str(c), 3))

    return sorted(items, key=rank)


def sentence(result: dict[str, Any]) -> str:
    """What a reader should see first about a scene: its surest diagnosis, else the verdict that failed it."""
    found = diagnoses(result)
    if found:
        return str(found[0]["sentence"])
    if result.get("error"):
        return f"not judged: {result['error']}"
    candidate = result.get("candidate") or {}
    if candidate.get("error"):
        return f"{candidate.get('name', 'candidate')} failed: {candidate['error']}"
    geometry = result.get("geometry") or {}
    if geometry and not geometry.get("passed", True):
        return str(geometry.get("summary", "fails the scene's geometry"))
    failing = [(n, o) for n, o in result.get("references", {}).items() if not o.get("passed", True)]
    if failing:
        name, outcome = failing[0]
        return f"against {name}: {outcome.get('verdict') or outcome.get('error') or 'failed'}"
    passing = [o.get("verdict") for o in result.get("references", {}).values() if o.get("verdict")]
    return str(passing[0]) if passing else ""


def _candidate_name(result: dict[str, Any]) -> str:
    return str((result.get("candidate") or {}).get("name", "candidate"))


def _thumb_reference(result: dict[str, Any]) -> tuple[str, str] | None:
    """(reference name, image path) for the index's thumbnail: the first failing reference that drew, else any."""
    drawn = [(n, o) for n, o in result.get("references", {}).items() if (o.get("images") or {}).get("reference")]
    failing = [(n, o) for n, o in drawn if not o.get("passed", True)]
    for name, outcome in failing or drawn:
        return name, str(outcome["images"]["reference"])
    return None


# --- the pixel sidecar ---------------------------------------------------------------------------------------


def _pack(array: npt.NDArray[Any], delta: str | None = None) -> dict[str, Any]:
    dtype = {"u": "u1", "i": "i4", "f": "f4"}[array.dtype.kind]
    data = np.ascontiguousarray(array.astype("<" + dtype))
    packed = {
        "dtype": dtype,
        "shape": list(data.shape),
        # Level 1: two to three times faster than 6 on ids and depth, for files 5-15 % larger.
        "data": base64.b64encode(zlib.compress(data.tobytes(), 1)).decode("ascii"),
    }
    return packed | ({"delta": delta} if delta else {})


def _inside(out_dir: Path, relative: str) -> Path | None:
    path = (out_dir / relative).resolve()
    root = out_dir.resolve()
    return path if path == root or root in path.parents else None


def _read_rgb(
    out_dir: Path, relative: str | None, shape: tuple[int, int], written: Mapping[str, Any] | None = None
) -> npt.NDArray[np.uint8] | None:
    if not relative:
        return None
    if written is not None and relative in written:  # what the file holds, still in memory
        pixels = np.asarray(written[relative])
        return pixels if pixels.shape == (*shape, 3) and pixels.dtype == np.uint8 else None
    path = _inside(out_dir, relative)
    if path is None or not path.is_file():
        return None
    from PIL import Image

    try:
        with Image.open(path) as image:
            pixels = np.asarray(image.convert("RGB"), dtype=np.uint8)
    except (OSError, ValueError):
        return None
    return pixels if pixels.shape[:2] == shape else None


def _read_ids(
    out_dir: Path, image: str | None, shape: tuple[int, int], written: Mapping[str, Any] | None = None
) -> dict[str, npt.NDArray[Any]]:
    """The runner's optional archive beside an image (see the module's docstring); {} where there is none."""
    if not image:
        return {}
    wanted = {
        "primitive_id": (shape, np.int32),
        "depth": (shape, np.float32),
        "weights": ((*shape, 3), np.float32),
    }
    out: dict[str, npt.NDArray[Any]] = {}
    if written is not None and image + IDS_SUFFIX in written:  # what the archive holds, still in memory
        for name, array in written[image + IDS_SUFFIX].items():
            want_shape, dtype = wanted.get(name, ((), None))
            array = np.asarray(array)
            if dtype is not None and array.shape == want_shape and array.dtype.kind in "iuf":
                out[name] = array.astype(dtype)
        return out
    path = _inside(out_dir, image + IDS_SUFFIX)
    if path is None or not path.is_file():
        return {}
    try:
        with np.load(path, allow_pickle=False) as archive:
            for name, (want_shape, dtype) in wanted.items():
                if name in archive.files:
                    array = np.asarray(archive[name])
                    if array.shape == want_shape and array.dtype.kind in "iuf":
                        out[name] = array.astype(dtype)
    except (OSError, ValueError, zlib.error, EOFError):
        return {}
    return out


def _class_index(mask: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """The class of each pixel read back from a class mask (reports.images.class_mask): 255 where none."""
    rgb = mask.astype(np.uint32)
    code = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]  # one word per colour: one lookup per pixel
    colours = np.array([(r << 16) | (g << 8) | b for r, g, b in (CLASS_COLORS[name] for name in CLASSES)], np.uint32)
    order = np.argsort(colours)
    at = np.minimum(np.searchsorted(colours[order], code), len(colours) - 1)
    found = colours[order][at] == code
    return np.where(found, order[at], _NO_CLASS).astype(np.uint8)


def write_pixel_sidecar(result: dict[str, Any], out_dir: Path, written: Mapping[str, Any] | None = None) -> str | None:
    """Write the scene's pixel sidecar beside its images; its path relative to out_dir, or None where no image of
    the scene's size could be read. `written`: what files the caller has just written hold (by path relative to
    out_dir: an image's pixels, a side archive's arrays by name), used instead of reading them back."""
    size = result.get("size") or [0, 0]
    width, height = int(size[0]), int(size[1])
    if width <= 0 or height <= 0:
        return None
    shape = (height, width)
    layers: dict[str, dict[str, Any]] = {}
    candidate_image = (result.get("images") or {}).get("candidate")
    candidate = _read_rgb(out_dir, candidate_image, shape, written)
    if candidate is not None:
        layer = {"rgb": _pack(candidate)}
        layer.update({k: _pack(v) for k, v in _read_ids(out_dir, candidate_image, shape, written).items()})
        layers["candidate"] = layer
    anchor_image = candidate_image if candidate is not None else None
    for name, outcome in result.get("references", {}).items():
        images = outcome.get("images") or {}
        rgb = _read_rgb(out_dir, images.get("reference"), shape, written)
        if rgb is None:
            continue
        anchor_image = anchor_image or images["reference"]
        # Stored as the difference to the candidate (uint8 wraps: modulo 256), mostly zeros.
        layer = {"rgb": _pack(rgb) if candidate is None else _pack(rgb - candidate, delta="candidate")}
        mask = _read_rgb(out_dir, images.get("classes"), shape, written)
        if mask is not None:
            layer["classes"] = _pack(_class_index(mask))
        layer.update({k: _pack(v) for k, v in _read_ids(out_dir, images["reference"], shape, written).items()})
        layers[f"ref:{name}"] = layer
    if not layers or anchor_image is None:
        return None
    stem = anchor_image[: -len(".png")] if anchor_image.lower().endswith(".png") else anchor_image
    relative = f"{stem}-pixels.js"
    target = _inside(out_dir, relative)
    if target is None:
        return None
    document = {"width": width, "height": height, "classes": list(CLASSES), "layers": layers}
    payload = json.dumps(document, separators=(",", ":"))
    target.write_text(f"crosscheckPixels({json.dumps(relative)},{payload});\n", encoding="utf-8")
    return relative


def _pixel_sidecar(result: dict[str, Any], out_dir: Path) -> str | None:
    """The scene's pixel sidecar: the one its worker wrote (crosscheck.run), else written now (a merged or
    older results.json, or a worker that could not)."""
    written = result.get("pixels")
    if isinstance(written, str) and written.endswith("-pixels.js"):
        path = _inside(out_dir, written)
        if path is not None and path.is_file():
            return written
    return write_pixel_sidecar(result, out_dir)


# --- what the templates are given ----------------------------------------------------------------------------


@dataclass
class PageContext:
    """Where a page lies: `root` leads back to the report folder, `home` is its candidate's index."""

    root: str = ""
    home: str = "index.html"
    candidate: str | None = None  # set on a class run's per-candidate pages


def _scene_view(result: dict[str, Any], anchor: str, pixels: str | None, page: PageContext) -> dict[str, Any]:
    """A scene as the stage template shows it: the result itself (`r`) and every href already encoded."""
    images = result.get("images") or {}
    refs = []
    for name, outcome in result.get("references", {}).items():
        outcome_images = outcome.get("images") or {}
        refs.append(
            {
                "name": name,
                "o": outcome,
                "href": {k: url(v, page.root) for k, v in outcome_images.items() if v},
                "id": f"{anchor}--{re.sub(r'[^A-Za-z0-9_-]+', '-', name)}",
                "open": False,
            }
        )
    written_size = (result.get("candidate") or {}).get("written_size")
    display = display_size(result.get("size") or [1, 1])
    width = max(1, int((result.get("size") or [1, 1])[0]))
    per_pixel = display[0] / width
    expected = [ref for ref in refs if "reference" in ref["href"]]
    # Open what explains the verdict, the first failing reference (else the first one compared); the others show
    # their verdict folded, so that a page of large failing scenes stays short.
    failing = [ref for ref in refs if not ref["o"].get("passed", True)]
    compared = [ref for ref in refs if "differing_pixels" in ref["o"]] or refs
    for ref in (failing or compared)[:1]:
        ref["open"] = True
    return {
        "r": result,
        "anchor": anchor,
        "expected": expected,
        "expected_layers": [f"ref:{ref['name']}" for ref in expected],
        "display": display,
        "per_pixel": per_pixel,
        "href": {k: url(v, page.root) for k, v in images.items() if v},
        "written_display": (
            (round(written_size[0] * per_pixel), round(written_size[1] * per_pixel)) if written_size else None
        ),
        "refs": refs,
        "pixels": url(pixels, page.root) if pixels else None,
        "pixels_key": pixels,
        "diagnoses": diagnoses(result),
        "sentence": sentence(result),
        "passed": bool(result.get("passed")),
        "label": "PASS" if result.get("passed") else ("ERROR" if result.get("status") == "error" else "FAIL"),
    }


def _index_row(view: dict[str, Any], page: PageContext) -> dict[str, Any]:
    """A scene's row on the index: link, thumbnails (candidate | reference) and its sentence."""
    result = view["r"]
    images = result.get("images") or {}
    candidate = images.get("candidate") or images.get("candidate_written")
    reference = _thumb_reference(result)
    thumb = thumb_size(result.get("size") or [1, 1])
    return {
        "view": view,
        "href": url(f"{result['stage']}.html") + "#" + view["anchor"],
        "candidate": url(candidate, page.root) if candidate else None,
        "reference": (reference[0], url(reference[1], page.root)) if reference else None,
        "thumb": thumb,
    }


def _stage_summary(
    stage: str, stage_results: list[dict[str, Any]], references: list[str], knobs: RenderKnobs
) -> dict[str, Any]:
    differing: dict[str, dict[str, int]] = {}
    for ref in references:
        outcomes = [r["references"].get(ref, {}) for r in stage_results]
        drawn = [o for o in outcomes if "classes" in o]
        if drawn:
            totals = {c: sum(o["classes"].get(c, 0) for o in drawn) for c in CLASSES}
            differing[ref] = {"total": sum(o["differing_pixels"] for o in drawn), **totals}
    default = STAGE_DEFAULTS.get(stage)
    if knobs.raster == "halfspace" and knobs.subpixel_bits == 8 and stage != "lines":
        default = HALFSPACE_DEFAULTS.get(stage, HALFSPACE_DEFAULT)
    return {
        "name": stage,
        "count": len(stage_results),
        "passed": sum(1 for r in stage_results if r["passed"]),
        "failed": sum(1 for r in stage_results if not r["passed"]),
        "differing": differing,
        "tolerance": default.describe() if default else "per scene",
    }


def _failures_first(views: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return sorted(views, key=lambda v: (v["passed"], v["r"].get("status") != "error"))


def _write_pages(
    results: list[dict[str, Any]],
    folder: Path,
    out_dir: Path,
    page: PageContext,
    env: Environment,
    index_extra: dict[str, Any],
    common: dict[str, Any],
) -> tuple[list[dict[str, Any]], dict[int, str]]:
    """One candidate's index and stage pages into `folder`; returns the stage summary and each result's anchor
    (by the result's id())."""
    folder.mkdir(parents=True, exist_ok=True)
    references: list[str] = common["references"]
    knobs: RenderKnobs = common["knobs"]
    taken: set[str] = set()
    views = []
    for result in results:
        anchor = safe_id(str(result.get("id") or result.get("stem") or "scene"), taken, prefix="scene-")
        views.append(_scene_view(result, anchor, _pixel_sidecar(result, out_dir), page))
    stages_present = [s for s in STAGES if any(r["stage"] == s for r in results)]
    stages_present += [s for s in dict.fromkeys(r["stage"] for r in results) if s not in stages_present]
    summary = []
    shared = {**common, "root": page.root, "home": page.home, "page_candidate": page.candidate}
    for stage in stages_present:
        stage_views = [v for v in views if v["r"]["stage"] == stage]
        summary.append(_stage_summary(stage, [v["r"] for v in stage_views], references, knobs))
        html = env.get_template("stage.html.j2").render(
            stage=stage,
            all_stages=stages_present,
            scenes=stage_views,
            passed=sum(1 for v in stage_views if v["passed"]),
            zooms=ZOOMS,
            **shared,
        )
        (folder / f"{stage}.html").write_text(html, encoding="utf-8")
    rows = [_index_row(v, page) for v in _failures_first(views)]
    index = env.get_template("index.html.j2").render(
        stages=summary,
        rows=rows,
        all_passed=all(r["passed"] for r in results),
        total=len(results),
        total_passed=sum(1 for r in results if r["passed"]),
        oracle_count=sum(1 for r in results if "oracle" in r["references"]),
        **index_extra,
        **shared,
    )
    (folder / "index.html").write_text(index, encoding="utf-8")
    return summary, {id(v["r"]): v["anchor"] for v in views}


def _candidates(results: list[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """The results per candidate, in order of appearance. A scene that could not be loaded carries no real
    candidate name: it goes to every candidate whose name it does not have."""
    named = [r for r in results if not r.get("error")] or results
    names = list(dict.fromkeys(_candidate_name(r) for r in named))
    groups: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    for result in results:
        name = _candidate_name(result)
        for target in [name] if name in groups else names:
            groups[target].append(result)
    return groups


def _class_cell(results: list[dict[str, Any]], stage: str, slug: str, anchors: dict[int, str]) -> dict[str, Any]:
    rows = [r for r in results if r["stage"] == stage]
    failing = [r for r in rows if not r["passed"]]
    cell: dict[str, Any] = {"count": len(rows), "passed": len(rows) - len(failing), "failed": len(failing)}
    if failing:
        first = failing[0]
        images = first.get("images") or {}
        candidate = images.get("candidate") or images.get("candidate_written")
        reference = _thumb_reference(first)
        cell.update(
            sentence=sentence(first),
            scene=first.get("name") or first.get("id"),
            href=url(f"{CLASS_PAGES}/{slug}/{stage}.html") + "#" + anchors.get(id(first), ""),
            candidate=url(candidate) if candidate else None,
            reference=(reference[0], url(reference[1])) if reference else None,
            thumb=thumb_size(first.get("size") or [1, 1]),
        )
    return cell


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
    generated = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    common = {
        "mode": f"{meta.get('mode', 'lab')} ({knobs.describe()})",
        "gl_line": _gl_line(gl),
        "class_colors": CLASS_COLORS,
        "classes": CLASSES,
        "references": references,
        "knobs": knobs,
    }
    index_extra = {
        "candidate": meta.get("candidate", "cpu_renderer"),
        "generated": generated,
        "run_seconds": meta.get("run_seconds", 0.0),
        "gl": gl,
        "trade": (out_dir / "trade.html").exists(),
        "provenance": meta.get("provenance"),
    }
    groups = _candidates(results)
    if len(groups) <= 1:
        summary, _ = _write_pages(results, out_dir, out_dir, PageContext(), env, index_extra, common)
    else:
        summary = _write_class_report(groups, out_dir, env, index_extra, common)
    document = {"generated": generated, **meta, "gl": gl, "summary": summary, "scenes": results}
    (out_dir / "results.json").write_text(json.dumps(_json_safe(document), indent=2), encoding="utf-8")
    return out_dir / "index.html"


def _write_class_report(
    groups: dict[str, list[dict[str, Any]]],
    out_dir: Path,
    env: Environment,
    index_extra: dict[str, Any],
    common: dict[str, Any],
) -> list[dict[str, Any]]:
    """A class run: each candidate's pages under by-candidate/<name>/, and the overview as index.html."""
    taken: set[str] = {"index"}
    all_results = [r for rows in groups.values() for r in rows]
    stages = [s for s in STAGES if any(r["stage"] == s for r in all_results)]
    stages += [s for s in dict.fromkeys(r["stage"] for r in all_results) if s not in stages]
    candidates = []
    summary: list[dict[str, Any]] = []
    for name, rows in groups.items():
        slug = safe_id(name, taken)
        page = PageContext(root="../../", home="index.html", candidate=name)
        extra = {**index_extra, "candidate": name, "trade": False}
        stage_summary, anchors = _write_pages(rows, out_dir / CLASS_PAGES / slug, out_dir, page, env, extra, common)
        summary += [{"candidate": name, **s} for s in stage_summary]
        candidates.append(
            {
                "name": name,
                "href": url(f"{CLASS_PAGES}/{slug}/index.html"),
                "passed": sum(1 for r in rows if r["passed"]),
                "total": len(rows),
                "cells": {s: _class_cell(rows, s, slug, anchors) for s in stages},
            }
        )
    html = env.get_template("class.html.j2").render(
        stages=stages,
        candidates=candidates,
        total=len(all_results),
        total_passed=sum(1 for r in all_results if r["passed"]),
        all_passed=all(r["passed"] for r in all_results),
        root="",
        home="index.html",
        page_candidate=None,
        **index_extra,
        **common,
    )
    (out_dir / "index.html").write_text(html, encoding="utf-8")
    return summary
