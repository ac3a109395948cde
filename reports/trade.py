"""The `trade` page: time against distance to GL for every combination of knobs, per stage, with the Pareto
front marked, and the cost of meshes of growing size. Charts are matplotlib SVG, inlined."""

from __future__ import annotations

import html
import io
import json
import math
import re
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: render to files only
import matplotlib.pyplot as plt
import matplotlib.text
import matplotlib.transforms

from reports.html import _environment, _gl_line, _json_safe


def _svg(figure: Any) -> str:
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight")
    plt.close(figure)
    text = buffer.getvalue()
    return text[text.index("<svg") :]  # drop the XML prolog: the SVG is inlined in HTML


def _text_box(annotation: Any, renderer: Any) -> Any:
    # The text's own box (an annotation's window extent includes its leader line), a little padded; the text's
    # position follows its offset only once the annotation updates it.
    annotation.update_positions(renderer)
    return matplotlib.text.Text.get_window_extent(annotation, renderer).expanded(1.3, 1.35)


def _overlaps(box: Any, boxes: list[Any]) -> bool:
    return any(box.overlaps(other) for other in boxes)


def _point_clusters(display: list[tuple[float, float]], radius: float) -> list[list[int]]:
    """Points whose markers overlap (centres within `radius` display units of a cluster's first), in order."""
    clusters: list[list[int]] = []
    for i, (x, y) in enumerate(display):
        for cluster in clusters:
            cx, cy = display[cluster[0]]
            if (x - cx) ** 2 + (y - cy) ** 2 <= radius**2:
                cluster.append(i)
                break
        else:
            clusters.append([i])
    return clusters


# Where a label may go, in points from its point: beside it first, then on rings further out (with a leader line).
_NEAR_OFFSETS = ((6, 3), (6, -11), (-6, 3), (-6, -11), (0, 9), (0, -17))
_RINGS = tuple(
    (round(r * math.cos(math.radians(a))), round(r * math.sin(math.radians(a))))
    for r in (22, 34, 48, 64)
    for a in range(0, 360, 30)
)


def place_labels(figure: Any, axes: Any, xs: list[float], ys: list[float], texts: list[str]) -> list[Any]:
    """Number labels placed so that none overlaps another label, a marker or the axes' edge: points whose markers
    coincide share one label ("3,5"); each label takes the first free place beside its point, else on a ring
    further out joined to it by a thin line. Returns the annotations."""
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    display = [tuple(axes.transData.transform((x, y))) for x, y in zip(xs, ys, strict=True)]
    marker = 4.0 * figure.dpi / 72  # the marker's half-width in display units (s=46: about 7 points across)
    markers = [matplotlib.transforms.Bbox([[x - marker, y - marker], [x + marker, y + marker]]) for x, y in display]
    frame = axes.get_window_extent(renderer)
    placed: list[Any] = []
    annotations = []
    for cluster in _point_clusters(display, 1.5 * marker):
        text = ",".join(texts[i] for i in cluster)
        x, y = xs[cluster[0]], ys[cluster[0]]
        annotation = axes.annotate(
            text, (x, y), xytext=(0, 0), textcoords="offset points", fontsize=7.5, zorder=4,
            arrowprops={"arrowstyle": "-", "color": "#8c959f", "linewidth": 0.6, "shrinkA": 1, "shrinkB": 3},
        )  # fmt: skip
        chosen = None
        for dx, dy in (*_NEAR_OFFSETS, *_RINGS):
            annotation.set_horizontalalignment("right" if dx < 0 else "left" if dx > 0 else "center")
            annotation.xyann = (dx, dy)
            box = _text_box(annotation, renderer)
            inside = frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1)
            if inside and not _overlaps(box, placed) and not _overlaps(box, markers):
                chosen = (dx, dy, box)
                break
        if chosen is None:  # nowhere free: the nearest place, overlapping (never seen on the library's charts)
            annotation.set_horizontalalignment("left")
            annotation.xyann = _NEAR_OFFSETS[0]
            chosen = (*_NEAR_OFFSETS[0], _text_box(annotation, renderer))
        dx, dy, box = chosen
        if (dx, dy) in _NEAR_OFFSETS[:4] and annotation.arrow_patch is not None:
            annotation.arrow_patch.set_visible(False)  # at a corner of its point: no leader line needed
        placed.append(box)
        annotations.append(annotation)
    return annotations


def _svg_id(stage: str, number: int) -> str:
    return "trade-" + re.sub(r"[^A-Za-z0-9_-]", "-", stage) + f"-{number}"


def _with_titles(svg: str, titles: dict[str, str]) -> str:
    """Hover text: an SVG <title> inside each point's group (matplotlib writes an artist's gid as its group id)."""
    for gid, title in titles.items():
        svg = svg.replace(f'<g id="{gid}">', f'<g id="{gid}"><title>{html.escape(title)}</title>', 1)
    return svg


def point_title(number: int, row: dict[str, Any]) -> str:
    """A trade chart point's hover text: its number and combination, the time with its noise, the distance."""
    also = f" (= {', '.join(row['also'])})" if row.get("also") else ""
    return (
        f"{number}. {row['label']}{also}: {1000 * row['cpu_s']:.2f} ms median "
        f"({1000 * row['cpu_min_s']:.2f}-{1000 * row['cpu_max_s']:.2f}), {row['differing_pixels']} px differ, "
        f"{row['passed']}/{row['scenes']} pass" + (", Pareto front" if row["pareto"] else "")
    )


def trade_chart(stage: str, rows: list[dict[str, Any]]) -> str:
    """CPU time per frame against differing pixels, one numbered point per distinct combination (the number is the
    table's row; hover for the details), its min..max run as a bar, the Pareto front joined."""
    figure, axes = plt.subplots(figsize=(7.2, 4.6))
    xs = [1000 * r["cpu_s"] for r in rows]
    ys = [r["differing_pixels"] for r in rows]
    titles = {}
    for number, (x, y, row) in enumerate(zip(xs, ys, rows, strict=True), start=1):
        colour = "#cf222e" if row["pareto"] else "#57606a"
        axes.plot([1000 * row["cpu_min_s"], 1000 * row["cpu_max_s"]], [y, y], color=colour, alpha=0.45,
                  linewidth=1.6, solid_capstyle="butt", zorder=2)  # fmt: skip
        marker = "o" if row["knobs"]["raster"] == "lab" else "s"
        point = axes.scatter([x], [y], marker=marker, s=46, color=colour, zorder=3)
        point.set_gid(_svg_id(stage, number))
        titles[_svg_id(stage, number)] = point_title(number, row)
    front = sorted((i for i, r in enumerate(rows) if r["pareto"]), key=lambda i: xs[i])
    axes.plot([xs[i] for i in front], [ys[i] for i in front], color="#cf222e", linewidth=1.2, label="Pareto front")
    gl_ms = 1000 * sorted(r["moderngl_s"] for r in rows)[len(rows) // 2]
    gl_label = f"moderngl GL path {gl_ms:.2f} ms"
    # The GL path is drawn where it lies unless it would squeeze the combinations into a corner: then it is named
    # at the edge it lies beyond.
    data_left = min(1000 * r["cpu_min_s"] for r in rows)
    data_right = max(1000 * r["cpu_max_s"] for r in rows)
    gl_inside = data_left / 2 <= gl_ms <= 2 * data_right
    if gl_inside:
        axes.axvline(gl_ms, color="#0969da", linestyle="--", linewidth=1, label=gl_label)
    axes.scatter([], [], marker="o", color="#57606a", label="lab raster")
    axes.scatter([], [], marker="s", color="#57606a", label="half-space raster")
    axes.plot([], [], color="#57606a", alpha=0.45, linewidth=1.6, label="quickest..slowest run")
    axes.set_yscale("symlog", linthresh=1)
    axes.set_ylim(bottom=-0.3, top=max(max(ys) * 6, 30))
    # The axis spans the measurements (not from 0): the combinations often lie within a few per cent of each other.
    left, right = (min(data_left, gl_ms), max(data_right, gl_ms)) if gl_inside else (data_left, data_right)
    margin = 0.08 * (right - left) or 0.1 * right
    axes.set_xlim(left=max(0.0, left - margin), right=right + margin)
    if not gl_inside:
        beyond_right = gl_ms > data_right
        axes.annotate(
            f"{gl_label} {'→' if beyond_right else '←'}", (1.0 if beyond_right else 0.0, 1.0), xycoords="axes fraction",
            xytext=(-4 if beyond_right else 4, -4), textcoords="offset points", fontsize=7, color="#0969da",
            ha="right" if beyond_right else "left", va="top",
        )  # fmt: skip
    axes.set_xlabel("CPU renderer time per frame, whole stage (ms, median)")
    axes.set_ylabel("pixels differing from GL")
    axes.set_title(f"{stage}: speed against distance to GL")
    axes.grid(True, which="major", alpha=0.25)
    axes.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    place_labels(figure, axes, xs, ys, [str(n) for n in range(1, len(rows) + 1)])
    return _with_titles(_svg(figure), titles)


def cost_chart(points: list[dict[str, Any]], cgal: list[dict[str, Any]] | None = None) -> str:
    """Time per frame against triangle count (log-log), a line per renderer over the spheres, its CGAL meshes
    as stars of the same colour."""
    figure, axes = plt.subplots(figsize=(6.4, 4.0))
    colours = {}
    for renderer in dict.fromkeys(p["renderer"] for p in points):
        mine = sorted((p for p in points if p["renderer"] == renderer), key=lambda p: p["triangles"])
        style = "--" if renderer.startswith(("llvmpipe", "moderngl")) else "-"
        (line,) = axes.plot([p["triangles"] for p in mine], [1000 * p["median_s"] for p in mine], marker="o",
                            markersize=4, linestyle=style, label=renderer)  # fmt: skip
        colours[renderer] = line.get_color()
    for renderer in dict.fromkeys(p["renderer"] for p in cgal or []):
        mine = [p for p in cgal or [] if p["renderer"] == renderer]
        axes.scatter([p["triangles"] for p in mine], [1000 * p["median_s"] for p in mine], marker="*", s=60,
                     color=colours.get(renderer), zorder=3)  # fmt: skip
    if cgal:
        axes.scatter([], [], marker="*", s=60, color="#57606a", label="CGAL meshes (each renderer's colour)")
    axes.set_xscale("log")
    axes.set_yscale("log")
    axes.set_xlabel("triangles (lit spheres and CGAL meshes, 500x500)")
    axes.set_ylabel("time per frame (ms, median)")
    axes.set_title("cost against mesh size")
    axes.grid(True, which="both", alpha=0.25)
    axes.legend(fontsize=6.5)
    return _svg(figure)


def depth_chart(rows: list[dict[str, Any]]) -> str:
    """Share of correctly ordered pixels against distance, one line per depth setting, GL dashed."""
    figure, axes = plt.subplots(figsize=(6.4, 4.0))
    for setting in dict.fromkeys(r["setting"] for r in rows):
        mine = sorted((r for r in rows if r["setting"] == setting), key=lambda r: r["distance"])
        (line,) = axes.plot([r["distance"] for r in mine], [100 * r["cpu_correct"] for r in mine], marker="o",
                            markersize=3, label=f"cpu {setting}")  # fmt: skip
        if mine[0]["gl_correct"] is not None:
            axes.plot([r["distance"] for r in mine], [100 * r["gl_correct"] for r in mine], linestyle="--",
                      color=line.get_color(), linewidth=1, label=f"moderngl, {setting.rsplit('/', 1)[0]}")  # fmt: skip
    axes.set_xscale("log")
    axes.set_ylim(-5, 105)
    axes.set_xlabel("distance (near = 0.01; the squares 0.01 apart)")
    axes.set_ylabel("pixels where the nearer square wins (%)")
    axes.set_title("depth precision: z-fighting")
    axes.grid(True, which="both", alpha=0.25)
    axes.legend(fontsize=6, ncol=2)
    return _svg(figure)


def write_trade_page(bench: dict[str, Any], out_dir: Path) -> Path:
    """Write DIR/bench.json and DIR/trade.html."""
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "bench.json").write_text(json.dumps(_json_safe(bench), indent=2), encoding="utf-8")
    charts = {stage: trade_chart(stage, rows) for stage, rows in bench["stages"].items()}
    headline = next((s for s in bench["scenes"] if s["id"] == "mesh/cgal_armadillo"), None)
    anchor = bench.get("anchor") or {"scenes": [], "threads": []}
    page = (
        _environment()
        .get_template("trade.html.j2")
        .render(
            bench=bench,
            charts=charts,
            cost=cost_chart(bench["cost_curve"], bench.get("cgal_points")) if bench["cost_curve"] else None,
            headline=headline,
            anchor=anchor,
            depth=depth_chart(bench["depth_precision"]) if bench.get("depth_precision") else None,
            gl_line=_gl_line(bench["gl"]),
        )
    )
    path = out_dir / "trade.html"
    path.write_text(page, encoding="utf-8")
    return path
