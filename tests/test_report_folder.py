"""A run's report is written as a whole: built beside --out under a lock and swapped in place; an interrupted or
killed run leaves the previous report as it was and no process behind; scene ids are unique by path."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import stat
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from crosscheck import report_folder
from crosscheck.cli import main
from crosscheck.report_folder import MANIFEST, ReportFolder, ReportFolderError
from tests.conftest import PLATFORM

ROOT = Path(__file__).resolve().parents[1]
FAN = ROOT / "scenes" / "triangles" / "fan.toml"


def _write_run(folder: ReportFolder, names: dict[str, str]) -> None:
    for name, text in names.items():
        (folder.staging / name).parent.mkdir(parents=True, exist_ok=True)
        (folder.staging / name).write_text(text)


def _tree(path: Path) -> dict[str, str]:
    return {
        str(p.relative_to(path)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(path.rglob("*"))
        if p.is_file()
    }


def test_report_folder_first_publish_creates_the_folder_with_its_manifest(tmp_path: Path) -> None:
    out = tmp_path / "report"
    with ReportFolder(out) as folder:
        _write_run(folder, {"index.html": "one", "img/a.png": "png"})
        assert not out.exists()  # nothing in place before the swap
        folder.publish()
    assert (out / "index.html").read_text() == "one"
    assert (out / MANIFEST).read_text().split() == ["img", "index.html"]
    assert oct(out.stat().st_mode & 0o777) != oct(0o700)  # not mkdtemp's private mode
    assert [p.name for p in tmp_path.iterdir() if p.name != out.name] == [".report.lock"]


def test_report_folder_second_run_replaces_the_first_and_keeps_what_no_run_wrote(tmp_path: Path) -> None:
    out = tmp_path / "report"
    with ReportFolder(out) as folder:
        _write_run(folder, {"index.html": "one", "lines.html": "old stage", "img/lines/a.png": "a"})
        folder.publish()
    (out / "trade.html").write_text("the bench's page")  # written by `crosscheck bench`, not by a run
    (out / "bench.json").write_text("{}")
    with ReportFolder(out) as folder:
        _write_run(folder, {"index.html": "two", "triangles.html": "new stage", "img/triangles/b.png": "b"})
        folder.publish()
    assert sorted(_tree(out)) == [MANIFEST, "bench.json", "img/triangles/b.png", "index.html", "trade.html",
                                  "triangles.html"]  # fmt: skip
    assert (out / "index.html").read_text() == "two" and (out / "trade.html").read_text() == "the bench's page"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


def test_report_folder_failure_before_publishing_leaves_the_previous_report(tmp_path: Path) -> None:
    out = tmp_path / "report"
    with ReportFolder(out) as folder:
        _write_run(folder, {"index.html": "one", "results.json": "{}"})
        folder.publish()
    before = _tree(out)

    def interrupted_run() -> None:
        with ReportFolder(out) as folder:
            _write_run(folder, {"index.html": "half"})
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        interrupted_run()
    assert _tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


def test_report_folder_without_an_atomic_exchange_still_swaps(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(report_folder, "_exchange", lambda first, second: False)
    out = tmp_path / "report"
    for text in ("one", "two"):
        with ReportFolder(out) as folder:
            _write_run(folder, {"index.html": text})
            folder.publish()
    assert (out / "index.html").read_text() == "two"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


def test_report_folder_a_second_writer_is_refused_while_the_first_holds_it(tmp_path: Path) -> None:
    out = tmp_path / "report"
    with ReportFolder(out):
        with pytest.raises(ReportFolderError, match=f"pid {os.getpid()}.*another --out"), ReportFolder(out):
            pass
        code = main(["run", "--scene", str(FAN), "--out", str(out), "--jobs", "1"])
        assert code == 2
    with ReportFolder(out):  # free again
        pass


def test_report_folder_leftovers_of_a_killed_run_are_removed_by_the_next(tmp_path: Path) -> None:
    out = tmp_path / "report"
    (tmp_path / ".report.tmp-abc123").mkdir()
    (tmp_path / ".report.tmp-abc123" / "index.html").write_text("a killed run's")
    (tmp_path / ".report.old-xyz").mkdir()
    (tmp_path / ".other.tmp-keep").mkdir()  # another report's: not ours to remove
    with ReportFolder(out) as folder:
        folder.publish()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.tmp-keep", ".report.lock", "report"]


def test_report_folder_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    (tmp_path / "report").write_text("not a folder")
    with pytest.raises(ReportFolderError, match="not a folder"), ReportFolder(tmp_path / "report"):
        pass


def _group_processes(group: int) -> list[int]:
    """Live processes of a process group (from /proc; zombies are dead)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        if int(fields[2]) == group and fields[0] != "Z":
            found.append(int(entry.name))
    return found


def _start_run(out: Path, *options: str) -> subprocess.Popen[bytes]:
    """A library run on its own process group, so that the test can see every process it started."""
    command = [sys.executable, "-m", "crosscheck", "run", "--platform", PLATFORM, "--out", str(out), *options]
    environment = {**os.environ, "COLUMNS": "200"}
    return subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, env=environment
    )


def _wait_for_images(out: Path, count: int, process: subprocess.Popen[bytes]) -> None:
    """Until the run's staging folder holds `count` images: it is drawing (or the run ended: the test fails)."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if sum(1 for _ in out.parent.glob(f".{out.name}.tmp-*/img/**/*.png")) >= count:
            return
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    raise AssertionError("the run drew nothing in two minutes")


def _wait_until_gone(group: int) -> list[int]:
    deadline = time.monotonic() + 10
    while _group_processes(group) and time.monotonic() < deadline:
        time.sleep(0.1)
    return _group_processes(group)


@pytest.mark.gl
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_report_folder_sigint_exits_130_without_traceback_and_leaves_the_previous_report(
    tmp_path: Path, jobs: str
) -> None:
    out = tmp_path / "report"
    assert main(["run", "--platform", PLATFORM, "--scene", str(FAN), "--out", str(out), "--jobs", "1"]) == 0
    before = _tree(out)
    process = _start_run(out, "--stage", "mesh", "--stage", "shading", "--jobs", jobs)
    _wait_for_images(out, 3, process)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C does: the whole group
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr.decode()
    assert b"Traceback" not in stderr and b"KeyboardInterrupt" not in stderr, stderr.decode()
    assert b"interrupted" in stderr
    assert _tree(out) == before
    assert _wait_until_gone(process.pid) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


@pytest.mark.gl
def test_report_folder_sigterm_to_the_run_alone_ends_its_workers(tmp_path: Path) -> None:
    out = tmp_path / "report"
    process = _start_run(out, "--stage", "mesh", "--stage", "shading", "--jobs", "2")
    _wait_for_images(out, 3, process)
    process.send_signal(signal.SIGTERM)  # a CI system cancelling the job: the run's process only
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + signal.SIGTERM, stderr.decode()
    assert b"Traceback" not in stderr, stderr.decode()
    assert not out.exists()
    assert _wait_until_gone(process.pid) == []


@pytest.mark.gl
def test_report_folder_sigkill_of_the_run_takes_its_workers_and_the_next_run_cleans_up(tmp_path: Path) -> None:
    out = tmp_path / "report"
    process = _start_run(out, "--stage", "mesh", "--stage", "shading", "--jobs", "2")
    _wait_for_images(out, 3, process)
    process.kill()  # no handler runs: the workers die with their parent (PR_SET_PDEATHSIG)
    process.communicate(timeout=60)
    assert _wait_until_gone(process.pid) == []
    assert not out.exists() and list(tmp_path.glob(".report.tmp-*"))  # the killed run's half report, aside
    assert main(["run", "--platform", PLATFORM, "--scene", str(FAN), "--out", str(out), "--jobs", "1"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


@pytest.mark.gl
def test_report_folder_scene_files_of_one_name_keep_their_own_images_ids_and_junit_names(tmp_path: Path) -> None:
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        text = FAN.read_text()
        if folder == "b":  # another picture under the same file name
            text = text.replace("background = [255, 255, 255]", "background = [0, 0, 0]")
        (tmp_path / folder / "fan.toml").write_text(text)
    out, junit = tmp_path / "report", tmp_path / "junit.xml"
    code = main(["run", "--platform", PLATFORM, "--jobs", "1", "--out", str(out), "--junit", str(junit),
                 "--scene", str(tmp_path / "a" / "fan.toml"), str(tmp_path / "b" / "fan.toml")])  # fmt: skip
    assert code == 0
    scenes = json.loads((out / "results.json").read_text())["scenes"]
    assert [s["id"] for s in scenes] == ["triangles/a/fan", "triangles/b/fan"]
    candidate_images = [s["images"]["candidate"] for s in scenes]
    assert candidate_images == ["img/triangles/a/fan-cpu_renderer.png", "img/triangles/b/fan-cpu_renderer.png"]
    assert (out / candidate_images[0]).read_bytes() != (out / candidate_images[1]).read_bytes()
    names = [case.get("name") for case in ET.parse(junit).getroot().iter("testcase")]
    assert len(names) == len(set(names)) and {n.split("[")[0] for n in names} == {s["id"] for s in scenes}
    page = (out / "triangles.html").read_text()
    assert 'id="scene-triangles-a-fan"' in page and 'id="scene-triangles-b-fan"' in page


def test_report_folder_image_that_does_not_reach_the_disk_fails_loudly() -> None:
    from reports.images import save_png

    with pytest.raises(OSError, match="cannot write '/dev/full'"):
        save_png(np.zeros((64, 64, 3), np.uint8), Path("/dev/full"))


def test_report_folder_refuses_a_folder_that_is_not_a_report_and_keeps_its_files(tmp_path: Path) -> None:
    out = tmp_path / "project"
    (out / "img").mkdir(parents=True)
    (out / "notes.html").write_text("mine")
    (out / "img" / "photo.png").write_text("mine too")
    before = _tree(out)
    with pytest.raises(ReportFolderError, match="not a crosscheck report"), ReportFolder(out):
        pass
    assert main(["run", "--scene", str(FAN), "--out", str(out), "--jobs", "1"]) == 2
    assert _tree(out) == before


def test_report_folder_accepts_a_report_without_manifest_and_a_bench_folder(tmp_path: Path) -> None:
    legacy, bench = tmp_path / "legacy", tmp_path / "bench"
    legacy.mkdir()
    (legacy / "results.json").write_text('{"scenes": []}')
    (legacy / "triangles.html").write_text("old page")
    bench.mkdir()
    (bench / "trade.html").write_text("the trade page")
    for out in (legacy, bench):
        with ReportFolder(out) as folder:
            _write_run(folder, {"index.html": "new"})
            folder.publish()
    assert not (legacy / "triangles.html").exists()  # the old run's page, not carried
    assert (bench / "trade.html").read_text() == "the trade page"


def test_report_folder_restores_a_report_a_killed_fallback_swap_left_aside(tmp_path: Path) -> None:
    aside = tmp_path / ".report.old-abc" / "report"
    aside.mkdir(parents=True)
    (aside / MANIFEST).write_text("index.html\n")
    (aside / "index.html").write_text("previous")
    (aside / "trade.html").write_text("the bench's")
    with ReportFolder(tmp_path / "report") as folder:
        assert (tmp_path / "report" / "index.html").read_text() == "previous"  # back in place first
        _write_run(folder, {"index.html": "new"})
        folder.publish()
    assert (tmp_path / "report" / "trade.html").read_text() == "the bench's"
    assert sorted(p.name for p in tmp_path.iterdir()) == [".report.lock", "report"]


@pytest.mark.gl
def test_report_folder_junit_at_a_device_is_written_there_not_replaced(tmp_path: Path) -> None:
    out = tmp_path / "report"
    assert main(["run", "--platform", PLATFORM, "--scene", str(FAN), "--out", str(out), "--jobs", "1",
                 "--junit", "/dev/null"]) == 0  # fmt: skip
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    code = main(["run", "--platform", PLATFORM, "--scene", str(FAN), "--out", str(out), "--jobs", "1",
                 "--junit", "/dev/full"])  # fmt: skip
    assert code == 2 and stat.S_ISCHR(os.stat("/dev/full").st_mode)


@pytest.mark.parametrize("name", ["index.html", "results.json", MANIFEST, "img/junit.xml", "triangles.html"])
def test_report_folder_junit_may_not_take_the_place_of_the_reports_own_files(tmp_path: Path, name: str) -> None:
    out = tmp_path / "report"
    assert main(["run", "--scene", str(FAN), "--out", str(out), "--junit", str(out / name)]) == 2
    assert not out.exists()


def test_report_folder_signal_swallowed_on_the_way_is_raised_at_the_next_checkpoint() -> None:
    from crosscheck import interrupts

    with interrupts.handled():
        try:
            os.kill(os.getpid(), signal.SIGINT)  # Python runs the handler here: Interrupted ...
            time.sleep(0.01)
        except BaseException:  # ... which a weakref callback or __del__ would swallow
            pass
        with pytest.raises(interrupts.Interrupted) as raised:
            interrupts.check()
    assert raised.value.exit_code == 130
    interrupts.check()  # the handlers' state ends with the block


@pytest.mark.gl
@pytest.mark.parametrize("after", [0.2, 0.5, 1.0])  # importing, starting GL, drawing
def test_report_folder_sigint_while_starting_exits_130_without_traceback(tmp_path: Path, after: float) -> None:
    out = tmp_path / "report"
    process = _start_run(out, "--scene", str(FAN), "--jobs", "1")
    time.sleep(after)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    if process.returncode == 0:  # it finished first: nothing to interrupt
        return
    assert process.returncode == 130, stderr.decode()
    assert b"Traceback" not in stderr and b"Exception ignored" not in stderr, stderr.decode()
    assert not out.exists()


def test_report_folder_an_error_after_a_swallowed_signal_is_the_interrupt(monkeypatch: pytest.MonkeyPatch) -> None:
    # A signal interrupting an import half-way that some library swallows shows later as another error (pyrender
    # then fails to import): the exit code is the interrupt's.
    import crosscheck.cli as cli

    def interrupted_import(args: object) -> int:
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.01)
        except BaseException:
            pass
        raise cli.GLUnavailableError("cannot import pyrender on egl: module 'networkx.utils' has no attribute")

    monkeypatch.setattr(cli, "command_scenes", interrupted_import)
    assert main(["scenes"]) == 128 + signal.SIGTERM
