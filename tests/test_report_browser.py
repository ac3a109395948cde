"""The report in a real browser: Debian's Chromium driven by Playwright."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from crosscheck.cli import main
from tests.conftest import PLATFORM

pytestmark = [pytest.mark.gl, pytest.mark.browser]
CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    scenes = [
        ROOT / "scenes/lines/lab_fig4_interpolated.toml",
        ROOT / "scenes/triangles/shared_edge.toml",
        ROOT / "scenes/zbuffer/lab_fig8_three_triangles.toml",
    ]
    args = ["run", "--platform", PLATFORM, "--jobs", "1", "--out", str(out)]
    assert main(args + [a for s in scenes for a in ("--scene", str(s))]) == 0
    return out / "index.html"


@pytest.mark.skipif(not shutil.which(CHROMIUM), reason="Debian's chromium is not installed")
def test_report_opens_in_chromium_with_every_image_loaded(report: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        # Without a sanitizer runtime the sanitized test run preloads (Chromium is not built for it).
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True, env=env)
        page = browser.new_page()
        problems: list[str] = []
        page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(str(e)))
        page.on("requestfailed", lambda r: problems.append(f"failed: {r.url}"))
        page.goto(report.as_uri())
        assert "ALL PASSED" in page.inner_text("body")
        page.click("text=lines")
        page.wait_for_load_state("load")
        assert page.url.endswith("lines.html")
        images = page.eval_on_selector_all("img", "els => els.map(e => [e.src, e.complete && e.naturalWidth > 0])")
        assert len(images) >= 12
        assert all(ok for _, ok in images), [src for src, ok in images if not ok]
        assert all(src.startswith("file://") for src, _ in images)  # self-contained: no network
        # The swipe slider clips the candidate image over the reference.
        slider = page.locator(".swipe input").first
        slider.fill("20")
        clip = page.locator(".swipe .top").first.evaluate("e => e.style.clipPath")
        assert clip == "inset(0px 80% 0px 0px)"
        # A 3D stage page: a depth difference map for each reference, and pyrender's silhouette verdict.
        page.goto(report.as_uri())
        page.click("text=zbuffer")
        page.wait_for_load_state("load")
        depth = page.eval_on_selector_all(
            "img[alt='depth difference']", "els => els.map(e => e.complete && e.naturalWidth > 0)"
        )
        assert depth == [True, True]
        assert "silhouette" in page.inner_text("body")
        assert problems == []
        browser.close()
