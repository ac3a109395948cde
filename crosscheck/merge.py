"""`crosscheck merge DIR... --out DIR`: one report from the reports of a run's shards (`crosscheck run --shard K/N`).

The shards must be the N shards of one selection, each once, and must agree on what makes their verdicts
comparable: the commit (and a clean tree), the knobs and mode, the candidate, the references and the GL drivers.
`force=True` merges shards that disagree (the merged provenance lists what differed); missing, repeated or
overlapping shards are always refused. The merged report is written by reports.html.write_report from the shards'
results, in the selection's order, with every shard's images (img/) and candidates' files (candidates/) copied in,
so its pages are the ordinary ones and its results.json equals an unsharded run's but for timings.
"""

from __future__ import annotations

import json
import shutil
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from crosscheck.provenance import inputs_digest

COPIED = ("img", "candidates")  # what a run writes besides its pages and results.json (sidecars are re-written)
# What two shards must agree on, as (what the message calls it, how to read it from results.json).
_AGREEMENT: tuple[tuple[str, Callable[[dict[str, Any]], Any]], ...] = (
    ("commit", lambda d: (d.get("provenance") or {}).get("commit")),
    ("uncommitted changes (dirty tree)", lambda d: (d.get("provenance") or {}).get("dirty")),
    ("knobs", lambda d: d.get("knobs")),
    ("mode", lambda d: d.get("mode")),
    ("candidate", lambda d: d.get("candidates") or d.get("candidate")),
    ("references", lambda d: d.get("references")),
    ("platform", lambda d: d.get("platform")),
)


class MergeError(ValueError):
    """Shards that cannot be merged (or a folder that is no shard's report): exit 2 with this message."""


@dataclass(frozen=True)
class ShardReport:
    folder: Path
    document: dict[str, Any]

    @property
    def shard(self) -> dict[str, Any]:
        return dict(self.document["shard"])

    @property
    def results(self) -> list[dict[str, Any]]:
        return list(self.document["scenes"])

    @property
    def label(self) -> str:
        return f"{self.folder} (shard {self.shard['index']}/{self.shard['count']})"


def _drivers(document: dict[str, Any]) -> dict[str, Any]:
    """Each reference's GL driver strings (provenance), or the report's one GL line where it has no provenance."""
    recorded = (document.get("provenance") or {}).get("drivers")
    if isinstance(recorded, dict):
        return recorded
    gl = document.get("gl") or {}
    return {"gl": {k: gl.get(k) for k in ("vendor", "renderer", "version", "platform")}} if gl.get("renderer") else {}


def read_shard(folder: Path) -> ShardReport:
    """A shard's report folder, its results.json checked for what merging needs."""
    path = folder / "results.json"
    if not folder.is_dir():
        raise MergeError(f"{folder}: not a folder (expected a shard's report folder, written by run --shard K/N)")
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MergeError(f"{path}: missing: {folder} is not a report folder") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise MergeError(f"{path}: cannot read it ({error})") from None
    if not isinstance(document, dict) or not isinstance(document.get("scenes"), list):
        raise MergeError(f"{path}: no 'scenes' list: not a crosscheck results.json")
    shard = document.get("shard")
    if not isinstance(shard, dict):
        raise MergeError(f"{path}: not a shard's report (no 'shard' in it): write each with crosscheck run --shard K/N")
    for key, kind in (("index", int), ("count", int), ("selection", list), ("scenes", list)):
        if not isinstance(shard.get(key), kind):
            raise MergeError(f"{path}: shard.{key}: expected {kind.__name__}, got {type(shard.get(key)).__name__}")
    for n, result in enumerate(document["scenes"]):
        if not isinstance(result, dict) or not isinstance(result.get("id"), str):
            raise MergeError(f"{path}: scenes[{n}]: expected a scene result with an 'id'")
    return ShardReport(folder.resolve(), document)


def check_complete(shards: Sequence[ShardReport]) -> list[str]:
    """The selection's scene ids, in order, once shards 1..N of one selection are each there once and hold
    between them every scene of it, each once; MergeError saying what is missing or repeated otherwise."""
    counts = sorted({s.shard["count"] for s in shards})
    if len(counts) != 1:
        listed = ", ".join(s.label for s in shards)
        raise MergeError(f"shards of different splits (N = {', '.join(map(str, counts))}): {listed}")
    count = counts[0]
    seen: dict[int, ShardReport] = {}
    for report in shards:
        index = report.shard["index"]
        if not 1 <= index <= count:
            raise MergeError(f"{report.label}: shard index out of 1..{count}")
        if index in seen:
            raise MergeError(f"shard {index}/{count} given twice: {seen[index].folder} and {report.folder}")
        seen[index] = report
    missing = [str(k) for k in range(1, count + 1) if k not in seen]
    if missing:
        raise MergeError(
            f"missing shard(s) {', '.join(f'{k}/{count}' for k in missing)} (given: {len(seen)} of {count})"
        )
    selection = shards[0].shard["selection"]
    for report in shards[1:]:
        if report.shard["selection"] != selection:
            raise MergeError(
                f"{report.label} and {shards[0].label} split different scene selections: run every shard with the "
                "same --stage/--scene options"
            )
    owner: dict[str, ShardReport] = {}
    for report in shards:
        ids = list(dict.fromkeys(r["id"] for r in report.results))
        if set(ids) != set(report.shard["scenes"]):
            absent = sorted(set(report.shard["scenes"]) - set(ids))
            extra = sorted(set(ids) - set(report.shard["scenes"]))
            raise MergeError(
                f"{report.label}: its results are not the scenes its shard names"
                + (f"; missing {', '.join(absent[:5])}" if absent else "")
                + (f"; unexpected {', '.join(extra[:5])}" if extra else "")
            )
        for scene_id in ids:
            if scene_id in owner:
                raise MergeError(f"scene {scene_id} is in two shards: {owner[scene_id].label} and {report.label}")
            owner[scene_id] = report
    absent = [i for i in selection if i not in owner]
    if absent:
        raise MergeError(f"scenes of the selection in no shard: {', '.join(absent[:8])}")
    unexpected = [i for i in owner if i not in set(selection)]
    if unexpected:
        raise MergeError(f"scenes outside the selection: {', '.join(unexpected[:8])}")
    return list(selection)


def disagreements(shards: Sequence[ShardReport]) -> list[str]:
    """What the shards do not agree on (commit, dirty tree, knobs, mode, candidate, references, platform, GL
    drivers), one line each naming the shards' values."""

    def shown(pairs: list[tuple[ShardReport, Any]]) -> str:
        return "; ".join(f"{s.shard['index']}/{s.shard['count']}: {json.dumps(v)}" for s, v in pairs)

    lines = []
    for what, read in _AGREEMENT:
        pairs = [(s, read(s.document)) for s in shards]
        if any(v != pairs[0][1] for _, v in pairs[1:]):
            lines.append(f"{what} differ: {shown(pairs)}")
    # Each reference's driver among the shards that used it: a shard meets only the references its scenes need
    # (the numpy oracle draws the lab's step variants alone), and one that drew nothing meets none.
    drivers = [(s, _drivers(s.document)) for s in shards]
    for name in dict.fromkeys(n for _, d in drivers for n in d):
        pairs = [(s, d[name]) for s, d in drivers if name in d]
        if any(v != pairs[0][1] for _, v in pairs[1:]):
            lines.append(f"GL drivers differ ({name}): {shown(pairs)}")
    return lines


def _relocated(value: Any, old: str, new: str) -> Any:
    """`value` with every string naming folder `old` naming `new` instead (a candidate's rerun line)."""
    if isinstance(value, str):
        return value.replace(old, new)
    if isinstance(value, dict):
        return {k: _relocated(v, old, new) for k, v in value.items()}
    if isinstance(value, list):
        return [_relocated(v, old, new) for v in value]
    return value


def _copy_files(source: Path, target: Path) -> None:
    """Copy a shard's run files (img/, candidates/) into the merged report; the same path twice must hold the
    same bytes (scene ids are unique, so it never should not)."""
    for name in COPIED:
        top = source / name
        if not top.is_dir():
            continue
        for file in sorted(top.rglob("*")):
            if file.is_dir() or file.is_symlink():
                continue
            destination = target / file.relative_to(source)
            if destination.exists():
                if destination.read_bytes() != file.read_bytes():
                    raise MergeError(f"{file}: another shard wrote a different {file.relative_to(source)}")
                continue
            destination.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(file, destination)


def merged_meta(
    shards: Sequence[ShardReport], order: list[str], conflicts: list[str], argv: Sequence[str]
) -> dict[str, Any]:
    """The merged run's meta: the first shard's (they agree), times summed, and provenance over every scene."""
    first = shards[0].document
    skip = {"generated", "gl", "summary", "scenes", "shard", "provenance", "run_seconds"}
    meta = {k: v for k, v in first.items() if k not in skip}
    meta["run_seconds"] = sum(float(s.document.get("run_seconds") or 0.0) for s in shards)
    scenes: dict[str, Any] = {}
    for report in shards:
        scenes.update((report.document.get("provenance") or {}).get("scenes") or {})
    provenance = dict(first.get("provenance") or {})
    provenance["scenes"] = {i: scenes[i] for i in order if i in scenes}
    provenance["inputs_sha256"] = inputs_digest(provenance["scenes"])
    provenance["command"] = ["crosscheck", *argv]
    if conflicts:
        provenance["forced_despite"] = conflicts
    meta["provenance"] = provenance
    meta["merged_from"] = [
        {
            "shard": f"{s.shard['index']}/{s.shard['count']}",
            "folder": str(s.folder),
            "scenes": len(s.shard["scenes"]),
            "run_seconds": s.document.get("run_seconds"),
            "generated": s.document.get("generated"),
            "commit": (s.document.get("provenance") or {}).get("commit"),
            "command": (s.document.get("provenance") or {}).get("command"),
        }
        for s in sorted(shards, key=lambda s: int(s.shard["index"]))
    ]
    return meta


def merge_reports(
    folders: Sequence[Path],
    out: Path,
    *,
    force: bool = False,
    junit: Path | None = None,
    argv: Sequence[str] | None = None,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Merge the shards' reports into `out` (written whole, as a run writes it); returns the merged results and
    meta. MergeError when they cannot be merged."""
    from crosscheck.report_folder import ReportFolder
    from reports.html import write_report
    from reports.junit import write_junit

    if not folders:
        raise MergeError("no shard folders given")
    out = out.resolve()
    shards = [read_shard(folder) for folder in folders]
    for report in shards:
        if report.folder == out:
            raise MergeError(f"--out {out} is one of the shards: merge into another folder")
    order = check_complete(shards)
    conflicts = disagreements(shards)
    if conflicts and not force:
        raise MergeError(
            "the shards were not run alike, so their verdicts cannot be merged honestly:\n  "
            + "\n  ".join(conflicts)
            + "\n(merge --force merges them anyway and records what differed)"
        )
    position = {scene_id: n for n, scene_id in enumerate(order)}
    collected: list[tuple[int, int, dict[str, Any]]] = []
    for report in shards:
        for n, result in enumerate(report.results):
            collected.append((position[result["id"]], n, _relocated(result, str(report.folder), str(out))))
    # The selection's order; a class run's several results per scene keep the order their shard gave them.
    results = [result for _, _, result in sorted(collected, key=lambda c: (c[0], c[1]))]
    meta = merged_meta(shards, order, conflicts, sys.argv[1:] if argv is None else argv)
    with ReportFolder(out) as folder:
        for report in shards:
            _copy_files(report.folder, folder.staging)
        write_report(results, folder.staging, meta)
        junit_inside = junit is not None and junit.resolve().is_relative_to(out)
        if junit is not None and junit_inside:
            write_junit(results, folder.staging / junit.resolve().relative_to(out), report_dir=out, meta=meta)
        folder.publish()
    if junit is not None and not junit_inside:
        write_junit(results, junit, report_dir=out, meta=meta)
    return results, meta
