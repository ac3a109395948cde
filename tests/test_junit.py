"""The JUnit XML: valid against the schema Jenkins' xUnit plugin reads (tests/data/junit-10.xsd, MIT, source in the
file), totals, errors apart from failures, types, times, attachments, and XML 1.0 whatever a candidate printed."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
import xmlschema

from reports.junit import junit_document, write_junit, xml_safe

SCHEMA = Path(__file__).parent / "data" / "junit-10.xsd"


def _outcome(passed: bool, pixels: int, seconds: float, **extra: Any) -> dict[str, Any]:
    return {
        "passed": passed,
        "verdict": "edge: within" if passed else f"edge: {pixels} pixels beyond ±2 LSB",
        "differing_pixels": pixels,
        "max_error": 255 if pixels else 0,
        "classes": {"edge": pixels},
        "tolerance": {"model": "edge", "lsb": 2},
        "timings": {"render": seconds},
        "images": {"reference": "img/t/a-moderngl.png", "diff": "img/t/a-moderngl-diff.png"},
        **extra,
    }


def _scene(scene_id: str, stage: str = "triangles", **extra: Any) -> dict[str, Any]:
    result: dict[str, Any] = {
        "id": scene_id,
        "stage": stage,
        "path": f"/scenes/{scene_id}.toml",
        "tolerance": {"model": "edge", "lsb": 2},
        "candidate": {"name": "cpu_renderer", "timings": {"render": 0.25}},
        "geometry": {"passed": True, "judged": True, "summary": "geometry: every centre inside drawn"},
        "references": {"moderngl": _outcome(True, 0, 0.5), "pyrender": _outcome(True, 3, 1.0)},
        "images": {"candidate": f"img/{scene_id}-cpu_renderer.png"},
        "passed": True,
        "status": "passed",
    }
    result.update(extra)
    return result


def _results() -> list[dict[str, Any]]:
    failing = _scene("triangles/failing")
    failing["references"]["moderngl"] = _outcome(False, 40, 0.5)
    crashed = _scene("triangles/crashed")
    crashed["candidate"] = {
        "name": "cpu_renderer",  # one candidate's run: a crashed scene carries the same name
        "error": "exit status 3",
        "kind": "exit",
        "stdout": "bell\x07 nul\x00 escape\x1b[31m form\x0c lone\udcff fffe\ufffe done",
        "stderr": "Traceback\x08\x08",
        "rerun": "./student crashed.toml out.ppm",
    }
    for name in crashed["references"]:
        crashed["references"][name] = {"passed": False, "verdict": "candidate failed: exit status 3"}
    broken = _scene("triangles/broken_reference")
    broken["references"]["pyrender"] = {
        "passed": False, "verdict": "error: pyrender raised", "error": "GLError 1282", "status": "error",
    }  # fmt: skip
    cracked = _scene("triangles/cracked")
    cracked["geometry"] = {
        "passed": False, "judged": True, "summary": "geometry: crack: 12 pixels",
        "problems": [{"kind": "crack", "message": "crack: 12 pixels along shared edges"}],
    }  # fmt: skip
    skipped = _scene("lines/skipped", stage="lines")
    skipped["references"]["pyrender"] = {"skipped": "pyrender draws no 2D lines", "passed": True}
    unloadable = {"id": "lines/unloadable", "stage": "lines", "path": "/scenes/x.toml", "error": "x.toml: bad key",
                  "references": {}, "passed": False, "status": "error"}  # fmt: skip
    return [_scene("triangles/passing"), failing, crashed, broken, cracked, skipped, unloadable]


@pytest.fixture
def document(tmp_path: Path) -> ET.Element:
    path = tmp_path / "junit.xml"
    meta = {"mode": "lab", "candidate": "cpu_renderer", "knobs": {"raster": "lab"},
            "provenance": {"commit": "abc123", "dirty": False}}  # fmt: skip
    write_junit(_results(), path, report_dir=tmp_path / "report", meta=meta)
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(path))  # raises on any departure from the schema
    return ET.parse(path).getroot()


def _case(root: ET.Element, name: str) -> ET.Element:
    found = [c for c in root.iter("testcase") if c.get("name") == name]
    assert len(found) == 1, name
    return found[0]


def test_totals_on_testsuites_and_every_suite(document: ET.Element) -> None:
    suites = {s.get("name"): s for s in document.iter("testsuite")}
    assert set(suites) == {"triangles", "lines"}
    # triangles: 5 scenes x 2 references; lines: 1 x 2, and the unloadable scene's single case.
    assert (suites["triangles"].get("tests"), suites["lines"].get("tests")) == ("10", "3")
    # failures: failing[moderngl], crashed[both], cracked[both]; the error: broken_reference[pyrender]
    assert (suites["triangles"].get("failures"), suites["triangles"].get("errors")) == ("5", "1")
    assert (suites["lines"].get("failures"), suites["lines"].get("errors"), suites["lines"].get("skipped")) == (
        "0", "1", "1",
    )  # fmt: skip
    assert (document.get("tests"), document.get("failures"), document.get("errors")) == ("13", "5", "2")
    for suite in suites.values():
        assert suite.get("timestamp") and suite.get("hostname") and suite.get("time")
        properties = {p.get("name"): p.get("value") for p in suite.iter("property")}
        assert properties["commit"] == "abc123" and properties["knob.raster"] == "lab"
    total = sum(float(s.get("time", "0")) for s in suites.values())
    assert float(document.get("time", "0")) == pytest.approx(total, abs=1e-5)


def test_errors_apart_from_failures_with_types(document: ET.Element) -> None:
    failure = _case(document, "triangles/failing[moderngl]").find("failure")
    assert failure is not None and failure.get("type") == "tolerance-edge"
    assert failure.get("message") == "edge: 40 pixels beyond ±2 LSB"
    assert _case(document, "triangles/failing[pyrender]").find("failure") is None
    crashed = _case(document, "triangles/crashed[pyrender]").find("failure")
    assert crashed is not None and crashed.get("type") == "candidate-exit"
    assert "rerun alone: ./student crashed.toml out.ppm" in (crashed.text or "")
    error = _case(document, "triangles/broken_reference[pyrender]").find("error")
    assert error is not None and error.get("type") == "reference-error" and error.text == "GLError 1282"
    assert _case(document, "triangles/broken_reference[pyrender]").find("failure") is None
    not_judged = _case(document, "lines/unloadable").find("error")
    assert not_judged is not None and not_judged.get("type") == "not-judged"
    skipped = _case(document, "lines/skipped[pyrender]").find("skipped")
    assert skipped is not None and skipped.get("message") == "pyrender draws no 2D lines"


def test_a_crack_fails_the_scene_against_every_reference(document: ET.Element) -> None:
    """Both references pass the cracked scene's pixels, but its geometry fails it: so does every case."""
    for reference in ("moderngl", "pyrender"):
        failure = _case(document, f"triangles/cracked[{reference}]").find("failure")
        assert failure is not None and failure.get("type") == "geometry"
        assert failure.get("message") == "geometry: crack: 12 pixels"
        assert "crack: 12 pixels along shared edges" in (failure.text or "")


def test_times_of_candidate_and_reference(document: ET.Element) -> None:
    # The candidate's 0.25 s once per scene (its first case), each reference's own time in its case.
    assert float(_case(document, "triangles/passing[moderngl]").get("time", "")) == pytest.approx(0.75)
    assert float(_case(document, "triangles/passing[pyrender]").get("time", "")) == pytest.approx(1.0)
    out = _case(document, "triangles/passing[pyrender]").findtext("system-out") or ""
    assert "candidate cpu_renderer: 0.250000 s" in out and "reference pyrender: 1.000000 s" in out
    assert "differing pixels: 3, max error: 255" in out


def test_attachments_of_the_scene_images_and_page(document: ET.Element, tmp_path: Path) -> None:
    out = _case(document, "triangles/passing[moderngl]").findtext("system-out") or ""
    attachments = [line for line in out.splitlines() if line.startswith("[[ATTACHMENT|")]
    report = (tmp_path / "report").resolve()
    assert attachments == [
        f"[[ATTACHMENT|{report}/img/triangles/passing-cpu_renderer.png]]",
        f"[[ATTACHMENT|{report}/img/t/a-moderngl.png]]",
        f"[[ATTACHMENT|{report}/img/t/a-moderngl-diff.png]]",
        f"[[ATTACHMENT|{report}/triangles.html]]",
    ]


def test_attachments_relative_to_gitlab_project_dir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("CROSSCHECK_ATTACHMENTS_RELATIVE_TO", raising=False)
    monkeypatch.setenv("CI_PROJECT_DIR", str(tmp_path))
    root = junit_document([_scene("triangles/passing")], tmp_path / "reports" / "out")
    out = _case(root, "triangles/passing[moderngl]").findtext("system-out") or ""
    assert "[[ATTACHMENT|reports/out/img/triangles/passing-cpu_renderer.png]]" in out.splitlines()


def test_control_characters_from_a_candidate_stay_well_formed(document: ET.Element) -> None:
    failure = _case(document, "triangles/crashed[moderngl]").find("failure")
    assert failure is not None
    text = failure.text or ""
    assert "bell\\x07 nul\\x00 escape\\x1b[31m form\\x0c lone\\udcff fffe\\ufffe done" in text
    assert "Traceback\\x08\\x08" in text


@pytest.mark.parametrize(
    ("raw", "safe"),
    [
        ("tab\tnewline\ncr\r", "tab\tnewline\ncr\r"),
        ("\x00\x1f\x7f", "\\x00\\x1f\x7f"),
        ("\ud800\U0001f600", "\\ud800\U0001f600"),
        ("\uffff", "\\uffff"),
    ],
)
def test_xml_safe(raw: str, safe: str) -> None:
    assert xml_safe(raw) == safe


def test_the_schema_rejects_what_jenkins_would(tmp_path: Path) -> None:
    """The schema is a real check: a testsuite without its required counts fails it."""
    bad = tmp_path / "bad.xml"
    bad.write_text('<testsuites><testsuite name="x"><testcase name="a"/></testsuite></testsuites>', encoding="utf-8")
    with pytest.raises(xmlschema.XMLSchemaValidationError, match="tests"):
        xmlschema.XMLSchema(str(SCHEMA)).validate(str(bad))


def test_a_class_run_has_a_suite_per_candidate_and_stage_and_unique_case_names(tmp_path: Path) -> None:
    results = []
    for name in ("alice", "bob.v2"):
        for scene_id in ("triangles/fan", "lines/axis"):
            result = _scene(scene_id, stage=scene_id.split("/")[0])
            result["candidate"] = {"name": name, "timings": {"render": 0.1}}
            results.append(result)
    path = tmp_path / "junit.xml"
    write_junit(results, path, report_dir=tmp_path)
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(path))
    root = ET.parse(path).getroot()
    assert [s.get("name") for s in root.iter("testsuite")] == ["alice/triangles", "alice/lines", "bob.v2/triangles",
                                                               "bob.v2/lines"]  # fmt: skip
    cases = [(c.get("classname"), c.get("name")) for c in root.iter("testcase")]
    assert len(cases) == len(set(cases)) == 8
    assert ("crosscheck.bob.v2.lines", "lines/axis[moderngl]") in cases
    out = "".join(c.findtext("system-out") or "" for c in root.iter("testcase"))
    assert f"[[ATTACHMENT|{tmp_path}/by-candidate/bob-v2/triangles.html]]" in out  # the candidate's own page
