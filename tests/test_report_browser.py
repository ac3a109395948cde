"""The report in a real browser: Debian's Chromium driven by Playwright. The first test runs the cross-check (GL);
the others open pages written from synthetic results (tests/test_report_pages.py), no GL needed."""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from reports.html import url
from tests.test_report_pages import ODD, class_report, single_report

pytestmark = [pytest.mark.browser, pytest.mark.skipif(not shutil.which("chromium"), reason="no Chromium")]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
ROOT = Path(__file__).resolve().parents[1]
LOAD_ALL = """() => {
  document.querySelectorAll("details").forEach(d => { d.open = true; });
  document.querySelectorAll("img").forEach(i => { i.loading = "eager"; });
}"""
ALL_LOADED = "() => Array.from(document.images).every(i => i.complete)"
IMAGES = "els => els.map(e => [e.getAttribute('src'), e.complete && e.naturalWidth > 0])"


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    playwright_api = pytest.importorskip("playwright.sync_api")
    with playwright_api.sync_playwright() as playwright:
        # Without a sanitizer runtime the sanitized test run preloads (Chromium is not built for it).
        env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True, env=env)
        yield browser
        browser.close()


class Page:
    """A page with every console error, page error and failed request collected."""

    def __init__(self, browser: Any) -> None:
        self.page = browser.new_page(viewport={"width": 1400, "height": 1000})
        self.problems: list[str] = []
        self.page.on("console", lambda m: self.problems.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.problems.append(str(e)))
        self.page.on("requestfailed", lambda r: self.problems.append(f"failed: {r.url}"))

    def open(self, path: Path, fragment: str = "") -> Any:
        self.page.goto(path.as_uri() + fragment)
        return self.page

    def load_everything(self) -> list[tuple[str, bool]]:
        self.page.evaluate(LOAD_ALL)
        self.page.wait_for_function(ALL_LOADED)
        images: list[tuple[str, bool]] = self.page.eval_on_selector_all("img", IMAGES)
        return images


@pytest.fixture(scope="module")
def single(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return single_report(tmp_path_factory.mktemp("single"))


@pytest.fixture(scope="module")
def klass(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return class_report(tmp_path_factory.mktemp("class"))


@pytest.mark.gl
def test_report_opens_in_chromium_with_every_image_loaded(browser: Any, tmp_path: Path) -> None:
    from crosscheck.cli import main
    from tests.conftest import PLATFORM

    scenes = [
        ROOT / "scenes/lines/lab_fig4_interpolated.toml",
        ROOT / "scenes/triangles/shared_edge.toml",
        ROOT / "scenes/zbuffer/lab_fig8_three_triangles.toml",
    ]
    args = ["run", "--platform", PLATFORM, "--jobs", "1", "--out", str(tmp_path)]
    assert main(args + [a for s in scenes for a in ("--scene", str(s))]) == 0
    view = Page(browser)
    page = view.open(tmp_path / "index.html")
    assert "ALL PASSED" in page.inner_text("body")
    page.click("table >> text=lines")
    page.wait_for_load_state("load")
    assert page.url.endswith("lines.html")
    images = view.load_everything()
    assert len(images) >= 12
    assert all(ok for _, ok in images), [src for src, ok in images if not ok]
    assert all(page.evaluate("s => new URL(s, location.href).protocol", src) == "file:" for src, _ in images)
    # The swipe slider clips the candidate image over the reference.
    page.locator(".swipe input").first.fill("20")
    assert page.locator(".swipe .top").first.evaluate("e => e.style.clipPath") == "inset(0px 80% 0px 0px)"
    # A 3D stage page: a depth difference map for each reference, and pyrender's silhouette verdict.
    page.goto((tmp_path / "zbuffer.html").as_uri())
    view.load_everything()
    depth = page.eval_on_selector_all(
        "img[alt='depth difference']", "els => els.map(e => e.complete && e.naturalWidth > 0)"
    )
    assert depth == [True, True]
    assert "silhouette" in page.inner_text("body")
    assert view.problems == []


def _transforms(group: Any) -> list[str]:
    transforms: list[str] = group.evaluate(
        "e => Array.from(e.querySelectorAll('.view img')).map(i => i.style.transform)"
    )
    return transforms


def test_report_zoom_moves_every_image_of_a_comparison_together(browser: Any, single: Path) -> None:
    view = Page(browser)
    page = view.open(single.parent / "triangles.html")
    groups = page.locator("details.scene[open] details.ref[open] .cmp")
    group, other = groups.nth(0), groups.nth(1)
    assert len(set(_transforms(group))) == 1
    group.locator("button[data-zoom='8']").click()
    zoomed = _transforms(group)
    assert len(zoomed) >= 8  # swipe (2), blend (2), candidate, reference, diff, classes, ssim
    assert len(set(zoomed)) == 1 and "scale(8)" in zoomed[0]
    assert all("scale(1)" in t for t in _transforms(other))  # another comparison keeps its own zoom
    assert "×8" in group.locator(".zinfo").inner_text()
    # A click zooms in at that spot, Ctrl+wheel zooms out, a drag pans: all images alike.
    box = group.locator(".view").nth(2).bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    assert len(set(_transforms(group))) == 1 and "scale(16)" in _transforms(group)[0]
    page.keyboard.down("Control")
    page.mouse.wheel(0, 100)
    page.keyboard.up("Control")
    assert "scale(8)" in _transforms(group)[0]
    before = _transforms(group)[0]
    page.mouse.move(box["x"] + 100, box["y"] + 100)
    page.mouse.down()
    page.mouse.move(box["x"] + 140, box["y"] + 120, steps=4)
    page.mouse.up()
    after = _transforms(group)
    assert len(set(after)) == 1 and after[0] != before and "scale(8)" in after[0]
    # The image stays crisp: nearest-neighbour magnification.
    assert group.locator(".view img").first.evaluate("e => getComputedStyle(e).imageRendering") == "pixelated"
    assert view.problems == []


def test_report_hover_shows_the_pixel_and_both_colours(browser: Any, single: Path) -> None:
    view = Page(browser)
    page = view.open(single.parent / "triangles.html")
    group = page.locator("details.scene[open] details.ref[open] .cmp").first
    target = group.locator(".view").nth(2)  # the candidate's image, 21 screen pixels per pixel
    box = target.bounding_box()
    scale = box["width"] / 12
    page.mouse.move(box["x"] + 3.5 * scale, box["y"] + 2.5 * scale)
    tip = page.locator(".tip")
    page.wait_for_function("() => document.querySelector('.tip').innerText.includes('lab')")
    text = tip.inner_text()
    assert "pixel (3, 2)" in text
    assert "67 50 128" in text  # the candidate's colour there
    assert "250 10 20" in text  # the reference's
    assert "shading" in text  # the pixel's class
    assert "id 3" in text and "z 0.25" in text and "w 0.5 0.25 0.25" in text  # from the runner's archive
    marks = group.locator(".mark").evaluate_all("els => els.map(m => m.style.display + m.style.left)")
    assert len(set(marks)) == 1 and marks[0].startswith("block")  # the same pixel marked on every image
    # Where no archive lies beside the images, colours only.
    page.mouse.move(0, 0)
    other = page.locator("details.scene[open] details.ref[open] .cmp").nth(1).locator(".view").nth(3)
    other.scroll_into_view_if_needed()
    box = other.bounding_box()
    page.mouse.move(box["x"] + 1, box["y"] + 1)
    page.wait_for_function("() => /pixel \\(0, 0\\)[^]*lab/.test(document.querySelector('.tip').innerText)")
    assert "67 50 128" not in tip.inner_text()  # pixel (0, 0): the candidate's colour there is (7, 0, 128)
    assert "7 0 128" in tip.inner_text()
    assert "id " not in tip.inner_text()
    page.mouse.move(0, 0)
    assert not tip.is_visible()
    assert view.problems == []


def test_report_blend_slider_sets_the_candidate_opacity(browser: Any, single: Path) -> None:
    view = Page(browser)
    page = view.open(single.parent / "triangles.html")
    blend = page.locator("details.scene[open] details.ref[open] figure.blend").first
    assert blend.locator(".top").evaluate("e => e.style.opacity") == "0.5"
    blend.locator("input").fill("20")
    assert blend.locator(".top").evaluate("e => e.style.opacity") == "0.2"
    assert blend.locator("output").inner_text() == "20 %"
    assert view.problems == []


def test_report_failures_only_and_folded_scenes(browser: Any, single: Path) -> None:
    view = Page(browser)
    page = view.open(single)
    assert "failed" in (page.locator("tr.scene-row").first.get_attribute("class") or "")
    passed = page.locator("tr.scene-row.passed")
    assert passed.count() == 2 and passed.first.is_visible()
    page.check("#failures-only")
    assert not passed.first.is_visible()
    assert page.locator("tr.scene-row.failed").first.is_visible()
    # Every thumbnail loads, odd file names too.
    images = view.load_everything()
    assert images and all(ok for _, ok in images), images
    # A passing scene is folded, a failing one open; its anchor unfolds it.
    page.goto((single.parent / "triangles.html").as_uri())
    assert page.locator("details.scene.passed").first.evaluate("d => d.open") is False
    assert page.locator("details.scene.failed").first.evaluate("d => d.open") is True
    anchor = page.locator("details.scene.passed").first.get_attribute("id")
    page.goto((single.parent / "triangles.html").as_uri() + f"#{anchor}")
    assert page.locator(f"#{anchor}").evaluate("d => d.open") is True
    images = view.load_everything()
    assert any(url(ODD) in src for src, _ in images)
    assert all(ok for _, ok in images), [src for src, ok in images if not ok]
    assert view.problems == []


def test_report_class_overview_links_each_candidates_pages(browser: Any, klass: Path) -> None:
    view = Page(browser)
    page = view.open(klass)
    assert "class overview" in page.inner_text("header")
    assert page.locator("tr.candidate-row").count() == 3
    failing = page.locator("td.cell.somefail")
    assert failing.count() == 2
    assert "top-left rule" in (failing.first.get_attribute("title") or "")
    assert all(ok for _, ok in view.load_everything())
    page.check("#failures-only")
    assert not page.locator("tr.candidate-row[data-candidate='alice']").is_visible()
    failing.first.locator("a").click()
    page.wait_for_load_state("load")
    assert "/by-candidate/bob/triangles.html#scene-" in page.url
    target = page.url.split("#", 1)[1]
    assert page.locator(f"#{target}").evaluate("d => d.open") is True
    images = view.load_everything()
    assert images and all(ok for _, ok in images), [src for src, ok in images if not ok]
    page.click("nav >> text=class overview")
    page.wait_for_load_state("load")
    assert page.url.endswith("/index.html") and "by-candidate" not in page.url
    assert view.problems == []
