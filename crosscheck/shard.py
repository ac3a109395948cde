"""`crosscheck run --shard K/N`: the selected scenes split into N shards of about equal cost, shard K drawn.

The split is consistent hashing with bounded loads (Mirrokni, Thorup and Zadimoghaddam, "Consistent Hashing with
Bounded Loads", SODA 2018) over the scene ids:
- each scene ranks the N shards by a hash of (scene id, shard) (rendezvous hashing): its first choice depends on
  nothing but its own id, so adding or removing a scene leaves the others where they were;
- scenes are placed costliest first, each on the first shard of its ranking whose load stays within
  (1 + SLACK) x total / N, or on the least loaded shard when none has room (a scene costlier than the bound).

Pure rendezvous hashing balances scene counts, not costs: on the library (five CGAL meshes take two thirds of the
time) it leaves one of three shards with 1.34x the mean load. Greedy longest-first (LPT) balances best (1.00x
with exact costs) but moves a third of the scenes when one is added, since every later placement shifts. The
bounded loads keep within 1.1x the mean with exact costs and move about 5% of the scenes when one is added or
removed (measured on the library, each scene left out in turn, N = 2, 3, 4).

A scene's cost is its measured time from a previous report (`--shard-costs results.json`), else an estimate:
pixels + TRIANGLE_WEIGHT x triangles + SCENE_OVERHEAD, in pixel units; a least-squares fit of the library's
per-scene wall times (one process, lab mode) gave a triangle about 2.5 pixels' worth of work. Measured times are
brought into the estimate's units by the median ratio over the scenes both know, so that a scene new since that
report still gets a comparable cost.
"""

from __future__ import annotations

import hashlib
import json
import math
import statistics
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scenes.model import MeshInstance, Scene

SLACK = 0.1
TRIANGLE_WEIGHT = 2.5
SCENE_OVERHEAD = 5000.0  # a small scene still starts its renderers, writes images and pages: ~5000 pixels' worth
UNKNOWN_MESH_TRIANGLES = 10_000  # a mesh file whose header cannot be read (the run reports it as an error)
_HEADER_BYTES = 4096


MAX_SHARDS = 10_000  # far beyond any CI matrix; the split's cost grows with the count


class ShardError(ValueError):
    """A bad --shard or --shard-costs: exit 2 with this message."""


@dataclass(frozen=True)
class Shard:
    """Shard `index` (1-based, as on the command line) of `count`."""

    index: int
    count: int

    def __str__(self) -> str:
        return f"{self.index}/{self.count}"


def parse_shard(text: str) -> Shard:
    """ "K/N" with 1 <= K <= N."""
    index_text, slash, count_text = text.partition("/")
    digits = index_text.strip(), count_text.strip()
    if slash and all(d.isdigit() for d in digits) and any(len(d) > 9 for d in digits):
        raise ShardError(f"--shard {text[:40]!r}: at most {MAX_SHARDS} shards")
    if not slash or not all(d.isdigit() for d in digits):
        raise ShardError(f"--shard {text!r}: expected K/N, e.g. 2/3 (the second of three shards)")
    index, count = int(index_text), int(count_text)
    if count < 1 or not 1 <= index <= count:
        raise ShardError(f"--shard {text!r}: K must be between 1 and N, and N at least 1")
    if count > MAX_SHARDS:
        raise ShardError(f"--shard {text!r}: at most {MAX_SHARDS} shards")
    return Shard(index, count)


def _rank(key: str, shard: int) -> int:
    digest = hashlib.sha256(f"{key}\0{shard}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def assign(costs: Mapping[str, float], count: int, slack: float = SLACK) -> dict[str, int]:
    """The shard (0-based) of every key: consistent hashing with bounded loads (see the module's docstring).
    Depends only on the keys and their costs, not on their order."""
    if count < 1:
        raise ValueError(f"shard count must be at least 1, got {count}")
    total = sum(costs.values())
    bound = (1.0 + slack) * total / count
    loads = [0.0] * count
    shards: dict[str, int] = {}
    # Costliest first (ties by key), so that what is left to place at the end is small and fits somewhere.
    for key in sorted(costs, key=lambda k: (-costs[k], k)):
        cost = costs[key]
        ranking = sorted(range(count), key=lambda s: _rank(key, s), reverse=True)
        chosen = next((s for s in ranking if loads[s] + cost <= bound), None)
        if chosen is None:
            chosen = min(ranking, key=lambda s: loads[s])  # ties: the scene's own preference (min keeps the first)
        shards[key] = chosen
        loads[chosen] += cost
    return shards


def _off_faces(path: Path) -> int:
    """The face count in an OFF file's header (the first lines), without reading the rest."""
    from scenes.geometry import OffError, _off_header

    try:
        with path.open("rb") as file:
            head = file.read(_HEADER_BYTES).decode("utf-8", errors="replace")
        return _off_header(head, str(path))[2]
    except (OSError, OffError):
        return UNKNOWN_MESH_TRIANGLES


def _mesh_triangles(mesh: MeshInstance) -> int:
    if mesh.path is not None:
        return _off_faces(mesh.path)
    from scenes.geometry import procedural_mesh

    return len(procedural_mesh(mesh)[1])


def estimated_cost(scene: Scene) -> float:
    """Pixels + TRIANGLE_WEIGHT x triangles (a mesh's faces counted from its file's header) + SCENE_OVERHEAD."""
    triangles = scene.primitive_count - len(scene.meshes) + sum(_mesh_triangles(m) for m in scene.meshes)
    return scene.width * scene.height + TRIANGLE_WEIGHT * triangles + SCENE_OVERHEAD


def _result_seconds(result: dict[str, Any]) -> float | None:
    """A scene's measured time: its wall time where the report has one ("seconds"), else the sum of the
    candidate's and the references' timings."""
    seconds = result.get("seconds")
    if isinstance(seconds, (int, float)) and math.isfinite(seconds) and seconds > 0:
        return float(seconds)
    parts = [(result.get("candidate") or {}).get("timings") or {}]
    parts += [(o or {}).get("timings") or {} for o in (result.get("references") or {}).values()]
    total = sum(v for part in parts for v in part.values() if isinstance(v, (int, float)) and math.isfinite(v))
    return total if total > 0 else None


def measured_seconds(report: Path) -> dict[str, float]:
    """Each scene's measured time in a previous report's results.json (the file, or its folder), by id."""
    path = report / "results.json" if report.is_dir() else report
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ShardError(f"--shard-costs {path}: cannot read it as a report's results.json ({error})") from None
    scenes = document.get("scenes") if isinstance(document, dict) else None
    if not isinstance(scenes, list):
        raise ShardError(f"--shard-costs {path}: no 'scenes' list: not a crosscheck results.json")
    out: dict[str, float] = {}
    for result in scenes:
        if isinstance(result, dict) and isinstance(result.get("id"), str):
            seconds = _result_seconds(result)
            if seconds is not None:
                out[result["id"]] = seconds
    return out


def scene_costs(
    ids: Sequence[str], estimates: Sequence[float], measured: Mapping[str, float] | None = None
) -> dict[str, float]:
    """Each scene's cost in the estimate's units: measured where known (scaled by the median measured/estimated
    ratio of the scenes both know), estimated elsewhere."""
    costs = dict(zip(ids, estimates, strict=True))
    known = [i for i in ids if measured and i in measured]
    if not known or measured is None:
        return costs
    scale = statistics.median(costs[i] / measured[i] for i in known)
    return {i: measured[i] * scale if i in known else costs[i] for i in ids}


def _cost_of(path: Path, load: Callable[[Path], Scene]) -> float:
    """A scene's estimated cost; one that does not load costs the overhead (its verdict is the error)."""
    try:
        return estimated_cost(load(path))
    except (ValueError, OSError):
        return float(SCENE_OVERHEAD)


def select(
    paths: Sequence[Path], ids: Sequence[str], shard: Shard, costs_from: Path | None = None
) -> tuple[tuple[Path, ...], tuple[str, ...], dict[str, Any]]:
    """The paths and ids of shard `shard`, in the selection's order, and what the report records about the split
    (meta["shard"]: which shard, of which selection, by which costs)."""
    from scenes.loader import load_scene

    measured = measured_seconds(costs_from) if costs_from is not None else None
    costs = scene_costs(ids, [_cost_of(p, load_scene) for p in paths], measured)
    shards = assign(costs, shard.count)
    chosen = [n for n, scene_id in enumerate(ids) if shards[scene_id] == shard.index - 1]
    meta = {
        "index": shard.index,
        "count": shard.count,
        "selection": list(ids),
        "scenes": [ids[n] for n in chosen],
        "cost": round(sum(costs[ids[n]] for n in chosen), 1),
        "total_cost": round(sum(costs.values()), 1),
        "costs": "estimated" if measured is None else f"measured in {costs_from}",
    }
    return tuple(paths[n] for n in chosen), tuple(ids[n] for n in chosen), meta
