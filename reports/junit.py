"""JUnit XML for CI, in the form Jenkins (xunit's junit-10.xsd) and GitLab read in full.

- `testsuites` carries the totals (tests, failures, errors, time); each stage is a `testsuite` with tests,
  failures, errors, skipped, time, timestamp and hostname, and the run's provenance as properties;
- each scene gives one `testcase` per reference (`<id>[<reference>]`, classname `crosscheck.<stage>`), and a
  scene that could not be loaded one (`<id>`); a class run (several candidates) has a suite per candidate and
  stage (`<candidate>/<stage>`, classname `crosscheck.<candidate>.<stage>`), so every case's name is unique;
- an `error` is a scene or reference that could not be judged (status "error"), a `failure` a verdict judged
  wrong; both carry a `type` (not-judged, reference-error, candidate-<kind>, tolerance-<model>, or geometry: the
  candidate's image fails the scene's own geometry, a crack say, which fails the scene against every reference);
- a reference's case takes the reference's render time, and the scene's first case also the candidate's (so
  that the totals add up to the time spent drawing); both times are written in each case's system-out, with the
  scene's images and its stage page as `[[ATTACHMENT|path]]` lines (the convention of Jenkins' junit-attachments
  plugin and of GitLab's unit test reports). Paths are absolute (Jenkins), or relative to
  $CROSSCHECK_ATTACHMENTS_RELATIVE_TO or GitLab's $CI_PROJECT_DIR when set and the file lies inside it (GitLab
  resolves them inside the job's artifacts);
- whatever bytes a candidate printed, the document is XML 1.0: characters XML 1.0 cannot hold (control
  characters, lone surrogates, U+FFFE/U+FFFF) are written as visible escapes such as `\\x07`.
"""

from __future__ import annotations

import math
import os
import re
import socket
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

ATTACHMENT_ROOT_VARIABLES = ("CROSSCHECK_ATTACHMENTS_RELATIVE_TO", "CI_PROJECT_DIR")
# Characters outside XML 1.0's Char production: #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-].
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")
MESSAGE_LIMIT = 1000  # characters of a message attribute (the full text goes in the element's body)
_IMAGE_ORDER = ("candidate", "candidate_written", "reference", "diff", "classes", "ssim", "depth")


def xml_safe(text: object) -> str:
    """`text` with every character XML 1.0 cannot hold written as a visible escape (\\x07, \\ud800)."""

    def escape(match: re.Match[str]) -> str:
        code = ord(match.group())
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"

    return _NOT_XML.sub(escape, str(text))


def _element(tag: str, parent: ET.Element | None = None, text: str | None = None, **attributes: Any) -> ET.Element:
    values = {k: xml_safe(v) for k, v in attributes.items() if v is not None}
    element = ET.Element(tag, values) if parent is None else ET.SubElement(parent, tag, values)
    if text:
        element.text = xml_safe(text)
    return element


def _seconds(timings: Mapping[str, Any] | None) -> float:
    if not isinstance(timings, Mapping):
        return 0.0
    return sum(float(v) for v in timings.values() if isinstance(v, (int, float)) and math.isfinite(v) and v >= 0)


def _attachment(report_dir: Path, relative: str) -> str:
    path = (report_dir / relative).resolve()
    for variable in ATTACHMENT_ROOT_VARIABLES:
        root = os.environ.get(variable)
        if root and path.is_relative_to(Path(root).resolve()):
            return path.relative_to(Path(root).resolve()).as_posix()
    return str(path)


def _attachments(result: dict[str, Any], outcome: dict[str, Any] | None, report_dir: Path) -> list[str]:
    """The scene's images (the candidate's, and this reference's images when it drew) and its stage page."""
    images: dict[str, str] = {}
    for name, value in (result.get("images") or {}).items():
        if isinstance(value, str) and value:
            images[name] = value
    for name, value in ((outcome or {}).get("images") or {}).items():
        if isinstance(value, str) and value:
            images.setdefault(name, value)
    ordered = sorted(images, key=lambda n: (_IMAGE_ORDER.index(n) if n in _IMAGE_ORDER else len(_IMAGE_ORDER), n))
    files = [images[n] for n in ordered] + [_page_folder(result) + f"{result.get('stage', 'index')}.html"]
    return [f"[[ATTACHMENT|{_attachment(report_dir, f)}]]" for f in files]


def _candidate(result: dict[str, Any]) -> str:
    return str((result.get("candidate") or {}).get("name") or "candidate")


def _page_folder(result: dict[str, Any]) -> str:
    """Where the scene's stage page lies: a class run's candidate has its pages under by-candidate/<slug>/."""
    folder = result.get("_page_folder")
    return str(folder) if folder else ""


def _candidate_failure_type(result: dict[str, Any]) -> str:
    kind = (result.get("candidate") or {}).get("kind")
    return f"candidate-{kind}" if kind else "candidate-failed"


def _system_out(lines: list[str]) -> str:
    return "\n".join(lines) + "\n"


def _geometry_failure(result: dict[str, Any]) -> tuple[str, str] | None:
    """(summary, details) when the candidate's image fails the scene's own geometry (a crack, pixels outside)."""
    geometry = result.get("geometry")
    if not isinstance(geometry, dict) or geometry.get("passed", True):
        return None
    summary = str(geometry.get("summary") or "fails the scene's geometry")
    problems = [str(p.get("message", "")) for p in geometry.get("problems") or [] if isinstance(p, dict)]
    return summary, "\n".join([summary, *problems])


def _reference_case(
    result: dict[str, Any],
    reference: str,
    outcome: dict[str, Any],
    classname: str,
    report_dir: Path,
    with_candidate_time: bool,
) -> ET.Element:
    candidate = result.get("candidate") or {}
    candidate_seconds = _seconds(candidate.get("timings"))
    reference_seconds = _seconds(outcome.get("timings"))
    # The candidate's time is counted once per scene (in its first reference's case), so that the suites' times
    # add up to what was spent drawing.
    seconds = reference_seconds + (candidate_seconds if with_candidate_time else 0.0)
    case = _element("testcase", name=f"{result['id']}[{reference}]", classname=classname, time=f"{seconds:.6f}")
    verdict = str(outcome.get("verdict") or "")
    geometry = _geometry_failure(result)
    if outcome.get("skipped"):
        _element("skipped", case, message=str(outcome["skipped"])[:MESSAGE_LIMIT])
    elif outcome.get("status") == "error":  # could not be judged: an error, not a failure
        message = verdict or "error"
        _element(
            "error", case, outcome.get("error") or message, type="reference-error", message=message[:MESSAGE_LIMIT]
        )
    elif not outcome.get("passed") or geometry is not None:
        body: list[str] = []
        if candidate.get("error"):
            kind, message = _candidate_failure_type(result), verdict or "failed"
        elif not outcome.get("passed"):
            model = (outcome.get("tolerance") or result.get("tolerance") or {}).get("model")
            kind, message = f"tolerance-{model or 'verdict'}", verdict or "failed"
        else:
            assert geometry is not None
            # The candidate's image fails the scene's geometry (a crack): the scene fails whatever the reference
            # shows, so every reference's case says so.
            kind, message = "geometry", geometry[0]
        body.append(message)
        if geometry is not None and kind != "geometry":
            body.append(geometry[1])
        elif geometry is not None:
            body[-1] = geometry[1]
        body += [f"{stream}:\n{candidate[stream]}" for stream in ("stdout", "stderr") if candidate.get(stream)]
        if candidate.get("rerun"):
            body.append(f"rerun alone: {candidate['rerun']}")
        _element("failure", case, "\n".join(body), type=kind, message=message[:MESSAGE_LIMIT])
    lines = [
        f"candidate {candidate.get('name', 'candidate')}: {candidate_seconds:.6f} s",
        f"reference {reference}: {reference_seconds:.6f} s",
    ]
    if "differing_pixels" in outcome:
        lines.append(f"differing pixels: {outcome['differing_pixels']}, max error: {outcome.get('max_error')}")
    if verdict:
        lines.append(f"verdict: {verdict}")
    if not outcome.get("skipped"):
        lines += _attachments(result, outcome, report_dir)
    _element("system-out", case, _system_out(lines))
    return case


def _scene_cases(result: dict[str, Any], report_dir: Path, class_run: bool = False) -> list[ET.Element]:
    stage = str(result.get("stage", "unknown"))
    classname = f"crosscheck.{_candidate(result)}.{stage}" if class_run else f"crosscheck.{stage}"
    if result.get("error"):  # the scene could not be cross-checked at all
        case = _element("testcase", name=str(result["id"]), classname=classname, time="0")
        _element("error", case, result["error"], type="not-judged", message=str(result["error"])[:MESSAGE_LIMIT])
        _element("system-out", case, _system_out([f"scene file: {result.get('path', '')}"]))
        return [case]
    references = list((result.get("references") or {}).items())
    return [
        _reference_case(result, reference, outcome or {}, classname, report_dir, n == 0)
        for n, (reference, outcome) in enumerate(references)
    ]


def _properties(meta: Mapping[str, Any]) -> dict[str, str]:
    provenance = meta.get("provenance") or {}
    properties = {
        "candidate": meta.get("candidate"),
        "mode": meta.get("mode"),
        "references": ",".join(meta.get("references") or []) or None,
        "commit": provenance.get("commit"),
        "dirty": provenance.get("dirty"),
        "inputs_sha256": provenance.get("inputs_sha256"),
    }
    for name, value in (meta.get("knobs") or {}).items():
        properties[f"knob.{name}"] = value
    for reference, driver in (provenance.get("drivers") or {}).items():
        properties[f"driver.{reference}"] = " · ".join(str(v) for v in driver.values())
    if meta.get("shard"):
        properties["shard"] = f"{meta['shard'].get('index')}/{meta['shard'].get('count')}"
    return {k: str(v) for k, v in properties.items() if v is not None}


def junit_document(
    results: list[dict[str, Any]],
    report_dir: Path,
    meta: Mapping[str, Any] | None = None,
    timestamp: datetime | None = None,
) -> ET.Element:
    """The `testsuites` element of the run's results (image paths relative to `report_dir`)."""
    when = (timestamp or datetime.now(timezone.utc)).astimezone(timezone.utc).strftime("%Y-%m-%dT%H:%M:%S")
    hostname = socket.gethostname()
    properties = _properties(meta or {})
    suites = _element("testsuites", name="crosscheck")
    class_run = len({_candidate(r) for r in results if not r.get("error")}) > 1
    by_stage: dict[str, list[dict[str, Any]]] = {}
    for result in results:
        stage = str(result.get("stage", "unknown"))
        if class_run:
            from reports.html import CLASS_PAGES, safe_id

            result = {**result, "_page_folder": f"{CLASS_PAGES}/{safe_id(_candidate(result), {'index'})}/"}
            stage = f"{_candidate(result)}/{stage}"
        by_stage.setdefault(stage, []).append(result)
    totals = {"tests": 0, "failures": 0, "errors": 0, "time": 0.0}
    for stage, stage_results in by_stage.items():
        cases = [case for result in stage_results for case in _scene_cases(result, report_dir, class_run)]
        counts = {
            "tests": len(cases),
            "failures": sum(1 for c in cases if c.find("failure") is not None),
            "errors": sum(1 for c in cases if c.find("error") is not None),
            "skipped": sum(1 for c in cases if c.find("skipped") is not None),
        }
        seconds = sum(float(c.get("time", "0")) for c in cases)
        suite = _element(
            "testsuite", suites, name=stage, **{k: str(v) for k, v in counts.items()}, time=f"{seconds:.6f}",
            timestamp=when, hostname=hostname,
        )  # fmt: skip
        if properties:
            holder = _element("properties", suite)
            for name, value in properties.items():
                _element("property", holder, name=name, value=value)
        suite.extend(cases)
        for key in ("tests", "failures", "errors"):
            totals[key] += counts[key]
        totals["time"] += seconds
    for key in ("tests", "failures", "errors"):
        suites.set(key, str(totals[key]))
    suites.set("time", f"{totals['time']:.6f}")
    return suites


def write_junit(
    results: list[dict[str, Any]],
    path: Path,
    *,
    report_dir: Path | None = None,
    meta: Mapping[str, Any] | None = None,
) -> None:
    """Write the JUnit XML to `path`. `report_dir` is the report folder the results' image paths are relative to
    (its final place, for the attachments; default: the JUnit file's folder); `meta` the run's (results.json's
    meta: knobs, mode, provenance), written as each suite's properties."""
    document = junit_document(results, (report_dir or path.parent).resolve(), meta)
    ET.indent(document)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(document).write(path, encoding="utf-8", xml_declaration=True)
