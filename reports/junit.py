"""JUnit XML for CI: one test suite per stage, one test case per scene and reference."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any


def write_junit(results: list[dict[str, Any]], path: Path) -> None:
    suites = ET.Element("testsuites", name="crosscheck")
    by_stage: dict[str, list[dict[str, Any]]] = {}
    for result in results:
        by_stage.setdefault(result["stage"], []).append(result)
    for stage, stage_results in by_stage.items():
        cases = []
        for result in stage_results:
            if result.get("error"):
                case = ET.Element("testcase", classname=f"crosscheck.{stage}", name=result["id"], time="0")
                ET.SubElement(case, "error", message=result["error"]).text = result["error"]
                cases.append(case)
            for reference, outcome in result["references"].items():
                case = ET.Element(
                    "testcase",
                    classname=f"crosscheck.{stage}",
                    name=f"{result['id']}[{reference}]",
                    time=f"{outcome.get('timings', {}).get('render', 0.0):.4f}",
                )
                if outcome.get("skipped"):
                    ET.SubElement(case, "skipped", message=outcome["skipped"])
                elif outcome.get("status") == "error":  # could not be judged: an error, not a failure
                    error = ET.SubElement(case, "error", message=outcome.get("verdict", "error"))
                    error.text = outcome.get("error") or ""
                elif not outcome.get("passed"):
                    failure = ET.SubElement(case, "failure", message=outcome.get("verdict", "failed"))
                    failure.text = outcome.get("error") or outcome.get("verdict", "")
                cases.append(case)
        failures = sum(1 for c in cases if c.find("failure") is not None)
        skipped = sum(1 for c in cases if c.find("skipped") is not None)
        errors = sum(1 for c in cases if c.find("error") is not None)
        suite = ET.SubElement(
            suites,
            "testsuite",
            name=stage,
            tests=str(len(cases)),
            failures=str(failures),
            errors=str(errors),
            skipped=str(skipped),
        )
        suite.extend(cases)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(suites).write(path, encoding="utf-8", xml_declaration=True)
