"""The `trade` page: time against distance to GL for every combination of knobs, per stage, with the Pareto
front marked, and the cost of meshes of growing size. Charts are matplotlib SVG, inlined."""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # no display: render to files only
import matplotlib.pyplot as plt

from reports.html import _environment, _gl_line, _json_safe


def _svg(figure: Any) -> str:
    buffer = io.StringIO()
    figure.savefig(buffer, format="svg", bbox_inches="tight")
    plt.close(figure)
    text = buffer.getvalue()
    return text[text.index("<svg") :]  # drop the XML prolog: the SVG is inlined in HTML


def trade_chart(stage: str, rows: list[dict[str, Any]]) -> str:
    """CPU time per frame against differing pixels, one numbered point per combination (the number is the
    table's row), the Pareto front joined."""
    figure, axes = plt.subplots(figsize=(6.4, 4.0))
    xs = [1000 * r["cpu_s"] for r in rows]
    ys = [r["differing_pixels"] for r in rows]
    for number, (x, y, row) in enumerate(zip(xs, ys, rows, strict=True), start=1):
        marker = "o" if row["knobs"]["raster"] == "lab" else "s"
        axes.scatter([x], [y], marker=marker, s=46, color="#cf222e" if row["pareto"] else "#57606a", zorder=3)
        axes.annotate(str(number), (x, y), textcoords="offset points", xytext=(4, 3), fontsize=8)
    front = sorted((i for i, r in enumerate(rows) if r["pareto"]), key=lambda i: xs[i])
    axes.plot([xs[i] for i in front], [ys[i] for i in front], color="#cf222e", linewidth=1.2, label="Pareto front")
    gl_ms = 1000 * sorted(r["moderngl_s"] for r in rows)[len(rows) // 2]
    axes.axvline(gl_ms, color="#0969da", linestyle="--", linewidth=1, label=f"moderngl {gl_ms:.2f} ms")
    axes.scatter([], [], marker="o", color="#57606a", label="lab raster")
    axes.scatter([], [], marker="s", color="#57606a", label="half-space raster")
    axes.set_yscale("symlog", linthresh=1)
    axes.set_ylim(bottom=0, top=max(max(ys) * 3, 10))
    axes.set_xlim(left=0, right=max(max(xs), gl_ms) * 1.15)
    axes.set_xlabel("CPU renderer time per frame, whole stage (ms, median)")
    axes.set_ylabel("pixels differing from GL")
    axes.set_title(f"{stage}: speed against distance to GL")
    axes.grid(True, which="major", alpha=0.25)
    axes.legend(fontsize=7, loc="lower right")
    return _svg(figure)


def cost_chart(points: list[dict[str, Any]], cgal: list[dict[str, Any]] | None = None) -> str:
    figure, axes = plt.subplots(figsize=(6.4, 4.0))
    colours = {}
    for renderer in dict.fromkeys(p["renderer"] for p in points):
        mine = sorted((p for p in points if p["renderer"] == renderer), key=lambda p: p["triangles"])
        (line,) = axes.plot([p["triangles"] for p in mine], [1000 * p["median_s"] for p in mine], marker="o",
                            label=f"{renderer} (spheres)")  # fmt: skip
        colours[renderer] = line.get_color()
    for renderer in dict.fromkeys(p["renderer"] for p in cgal or []):
        mine = [p for p in cgal or [] if p["renderer"] == renderer]
        axes.scatter([p["triangles"] for p in mine], [1000 * p["median_s"] for p in mine], marker="*", s=70,
                     color=colours.get(renderer), label=f"{renderer} (CGAL meshes)")  # fmt: skip
    axes.set_xscale("log")
    axes.set_yscale("log")
    axes.set_xlabel("triangles (lit spheres and CGAL meshes, 500x500)")
    axes.set_ylabel("time per frame (ms, median)")
    axes.set_title("cost against mesh size")
    axes.grid(True, which="both", alpha=0.25)
    axes.legend(fontsize=7)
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
    page = (
        _environment()
        .get_template("trade.html.j2")
        .render(
            bench=bench,
            charts=charts,
            cost=cost_chart(bench["cost_curve"], bench.get("cgal_points")) if bench["cost_curve"] else None,
            headline=headline,
            depth=depth_chart(bench["depth_precision"]) if bench.get("depth_precision") else None,
            gl_line=_gl_line(bench["gl"]),
        )
    )
    path = out_dir / "trade.html"
    path.write_text(page, encoding="utf-8")
    return path
