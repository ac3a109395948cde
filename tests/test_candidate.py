"""External candidates run contained: no shell, the whole process group killed, output capped, `{out}` distrusted.

Every candidate here is a small Python script written into tmp_path and run with this interpreter; the scene is
the library's 64x64 triangle fan.
"""

from __future__ import annotations

import io
import os
import shlex
import shutil
import struct
import subprocess
import sys
import time
import tracemalloc
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from crosscheck.candidate import (
    PLACEHOLDERS,
    CandidateError,
    CandidateRun,
    check_template,
    load_candidates_file,
    parse_candidate_spec,
    parse_template,
    run_candidate,
    run_candidate_contained,
    substitute,
)
from crosscheck.frame import Frame
from scenes.image_files import ImageRefused, parse_header, read_written_image
from scenes.loader import load_scene
from scenes.model import Scene

FAN = Path(__file__).resolve().parents[1] / "scenes" / "triangles" / "fan.toml"
PYTHON = shlex.quote(sys.executable)

# Every candidate script starts with this: the scene and the output path as its first two arguments.
PREAMBLE = """\
import os, sys
scene, out = sys.argv[1], sys.argv[2]
def write_ppm(width=64, height=64, rgb=(200, 10, 30), path=None):
    with open(path or out, "wb") as file:
        file.write(b"P6\\n%d %d\\n255\\n" % (width, height) + bytes(rgb) * (width * height))
"""


@pytest.fixture(scope="module")
def fan() -> Scene:
    return load_scene(FAN)


def candidate(tmp_path: Path, body: str, name: str = "student.py") -> str:
    """The template that runs `body` (after PREAMBLE) as `python student.py {scene} {out}`."""
    script = tmp_path / name
    script.write_text(PREAMBLE + body, encoding="utf-8")
    return f"{PYTHON} {shlex.quote(str(script))} {{scene}} {{out}}"


def copying_candidate(tmp_path: Path, data: bytes) -> str:
    """A candidate that writes exactly `data` to {out}."""
    payload = tmp_path / "payload.bin"
    payload.write_bytes(data)
    return candidate(tmp_path, f"import shutil\nshutil.copyfile({str(payload)!r}, out)\n")


def failure(template: str, scene: Scene, timeout: float = 5.0, **options: object) -> CandidateError:
    with pytest.raises(CandidateError) as caught:
        run_candidate_contained(template, scene, timeout, **options)  # type: ignore[arg-type]
    return caught.value


def live_members(group: int) -> list[int]:
    """Processes of `group` that still run (zombies excluded: this container's init may never reap them)."""
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return []
    members = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if fields[2] == str(group) and fields[0] not in ("Z", "X"):
                members.append(int(entry.name))
    return members


def png_bytes(pixels: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, "PNG")
    return buffer.getvalue()


def png_declaring(width: int, height: int, idat: bytes = b"") -> bytes:
    """A PNG whose IHDR declares width x height, with `idat` as its only (compressed) data."""

    def chunk(kind: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


# --- templates -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("template", "message"),
    [
        ("python3 x.py {scene}", r"candidate command 'python3 x.py \{scene\}': the command must contain \{out\}"),
        ("python3 'x.py {out}", r"candidate command .*: no closing quotation; balance its quotes"),
        ("python3 x.py {scnee} {out}", r"unknown placeholder \{scnee\}; the placeholders are \{scene\}, \{out\}"),
        ("", r"candidate command '': empty; give a program"),
        ("./lab {scene} {out} | tee log", r"'\|' is shell syntax, but the command runs without a shell"),
        ("cd lab && ./lab {scene} {out}", r"'&&' is shell syntax.*sh -c"),
    ],
)
def test_candidate_invalid_template_is_a_clear_value_error(template: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        check_template(template)


def test_candidate_template_split_like_a_shell_but_never_run_by_one() -> None:
    assert PLACEHOLDERS == ("{scene}", "{out}", "{scene_json}")
    assert parse_template("""python3 "my lab.py" '{scene}' --out={out}""") == (
        "python3",
        "my lab.py",
        "{scene}",
        "--out={out}",
    )
    # A value is substituted once: the `{out}` inside the scene's path stays as it is.
    values = {"scene": "/s/{out}.toml", "out": "/o.ppm", "scene_json": "/j.json"}
    assert substitute(("{scene}", "--out={out}"), values) == ("/s/{out}.toml", "--out=/o.ppm")


@pytest.mark.parametrize(
    "arguments",
    ["{scene} {out}", '"{scene}" "{out}"', "'{scene}' '{out}'", "--scene={scene} --out={out}"],
)
def test_candidate_hostile_scene_name_runs_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, arguments: str
) -> None:
    monkeypatch.chdir(tmp_path)
    hostile = tmp_path / "$(touch PWNED).toml; touch PWNED2 `touch PWNED3`"
    shutil.copyfile(FAN, hostile)
    script = tmp_path / "student.py"
    script.write_text(
        "import sys\n"
        "paths = [argument.split('=', 1)[-1] for argument in sys.argv[1:]]\n"
        "open(paths[0]).read()\n"  # the scene path arrives whole
        "open(paths[1], 'wb').write(b'P6 64 64 255\\n' + bytes(64 * 64 * 3))\n"
    )
    run = run_candidate_contained(f"{PYTHON} {script} {arguments}", load_scene(hostile), 5)
    assert str(hostile) in " ".join(run.argv)
    assert not list(tmp_path.glob("PWNED*"))
    assert not list(Path.cwd().glob("PWNED*"))


def test_candidate_string_template_and_scene_json(tmp_path: Path, fan: Scene) -> None:
    script = tmp_path / "lab.py"
    script.write_text(
        "import json, sys\n"
        "scene = json.load(open(sys.argv[1]))\n"
        "width, height = scene['scene']['size']\n"
        "open(sys.argv[2], 'wb').write(b'P6\\n%d %d\\n255\\n' % (width, height) + bytes(width * height * 3))\n"
    )
    frame = run_candidate(f"{PYTHON} {script} {{scene_json}} {{out}}", fan, 5)
    assert isinstance(frame, Frame)
    assert frame.color.shape == (64, 64, 3)
    assert set(frame.timings) == {"render"}


# --- the process and its group -------------------------------------------------------------------------------

HANGING_WITH_CHILDREN = """
import subprocess, time
print(os.getpgrp(), flush=True)
subprocess.Popen(["sleep", "100"])
subprocess.Popen(["sh", "-c", "trap '' TERM; sleep 100"])  # ignores SIGTERM: needs the SIGKILL
time.sleep(100)
"""


def test_candidate_hanging_with_children_killed_with_its_whole_group(tmp_path: Path, fan: Scene) -> None:
    started = time.monotonic()
    error = failure(candidate(tmp_path, HANGING_WITH_CHILDREN), fan, timeout=0.5, kill_grace=0.25)
    assert time.monotonic() - started < 0.5 + 0.25 + 0.6
    assert error.kind == "timeout"
    assert error.signal == "SIGTERM" and error.exit_status is None
    assert error.written == "nothing written"
    with pytest.raises(CandidateError, match=r"^timed out after 0\.5 s$"):
        raise error
    assert live_members(int(error.stdout.split()[0])) == []


def test_candidate_background_child_neither_delays_the_run_nor_survives_it(tmp_path: Path, fan: Scene) -> None:
    # The child inherits stdout, so waiting for the pipe to close would wait for the child.
    body = "import subprocess\nprint(os.getpgrp(), flush=True)\nsubprocess.Popen(['sleep', '100'])\nwrite_ppm()\n"
    started = time.monotonic()
    run = run_candidate_contained(candidate(tmp_path, body), fan, 5)
    assert time.monotonic() - started < 1.5
    assert live_members(int(run.stdout.split()[0])) == []


def test_candidate_child_in_a_group_of_its_own_killed_with_the_session(tmp_path: Path, fan: Scene) -> None:
    body = (
        "import subprocess, time\n"
        "child = subprocess.Popen(['sleep', '100'], process_group=0)\n"
        "print(os.getpgrp(), child.pid, flush=True)\n"
        "time.sleep(100)\n"
    )
    error = failure(candidate(tmp_path, body), fan, timeout=0.5)
    group, child = map(int, error.stdout.split())
    assert child != group and live_members(group) == []
    assert process_state(child) in ("", "Z")


def test_candidate_escaping_with_setsid_does_not_hang_the_run(tmp_path: Path, fan: Scene) -> None:
    # setsid leaves the session: out of reach without cgroups, but holding the pipes it must not hold the run.
    body = "import subprocess\nprint(subprocess.Popen(['sleep', '30'], start_new_session=True).pid, flush=True)\n"
    started = time.monotonic()
    error = failure(candidate(tmp_path, body), fan)
    elapsed = time.monotonic() - started
    os.kill(int(error.stdout.split()[0]), 9)  # the escaped process this test started
    assert elapsed < 1.5
    assert error.kind == "no-image"


def process_state(pid: int) -> str:
    """The state letter in /proc/PID/stat ("" once it is gone)."""
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return ""


def test_candidate_stdin_is_dev_null(tmp_path: Path, fan: Scene) -> None:
    body = "import stat\nassert sys.stdin.read() == ''\nassert stat.S_ISCHR(os.fstat(0).st_mode)\nwrite_ppm()\n"
    run_candidate_contained(candidate(tmp_path, body), fan, 5)


def test_candidate_exit_status(tmp_path: Path, fan: Scene) -> None:
    error = failure(candidate(tmp_path, "print('progress')\nsys.exit('student renderer crashed')\n"), fan)
    assert (error.kind, error.exit_status, error.signal) == ("exit-status", 1, None)
    assert error.stdout == "progress\n" and error.stderr == "student renderer crashed\n"
    with pytest.raises(CandidateError, match=r"^exited with status 1: student renderer crashed$"):
        raise error


def test_candidate_exit_status_keeps_what_it_wrote(tmp_path: Path, fan: Scene) -> None:
    error = failure(candidate(tmp_path, "write_ppm()\nsys.exit(3)\n"), fan, keep_dir=tmp_path / "kept")
    assert error.kind == "exit-status"
    assert error.written == "an image of the scene's size (12301 bytes)"
    assert error.written_pixels is not None and error.written_pixels.shape == (64, 64, 3)
    assert error.written_copy is not None and error.written_copy.read_bytes().startswith(b"P6\n64 64\n")
    with pytest.raises(CandidateError, match=r"^exited with status 3: no output$"):
        raise error


def test_candidate_killed_by_a_signal(tmp_path: Path, fan: Scene) -> None:
    error = failure(candidate(tmp_path, "import signal\nos.kill(os.getpid(), signal.SIGKILL)\n"), fan)
    assert (error.kind, error.signal, error.exit_status) == ("signal", "SIGKILL", None)
    with pytest.raises(CandidateError, match=r"^killed by signal SIGKILL$"):
        raise error


def test_candidate_that_cannot_start(tmp_path: Path, fan: Scene) -> None:
    error = failure(f"{tmp_path}/no-such-lab {{scene}} {{out}}", fan)
    assert error.kind == "not-started" and error.elapsed is None
    with pytest.raises(CandidateError, match=r"could not start '.*/no-such-lab': No such file or directory"):
        raise error


def test_candidate_deadline_of_the_run_shortens_its_timeout(tmp_path: Path, fan: Scene) -> None:
    started = time.monotonic()
    error = failure(candidate(tmp_path, "import time\ntime.sleep(100)\n"), fan, 10, deadline=started + 0.4)
    assert time.monotonic() - started < 0.4 + 0.25 + 0.6
    assert error.kind == "timeout"
    with pytest.raises(CandidateError, match=r"^timed out after 0\.\d+ s \(the run's deadline\)$"):
        raise error


@pytest.mark.parametrize("timeout", [0.0, -1.0, float("nan")])
def test_candidate_timeout_must_be_positive(fan: Scene, timeout: float) -> None:
    with pytest.raises(ValueError, match=r"^candidate timeout must be a positive number of seconds, got "):
        run_candidate_contained("./lab {scene} {out}", fan, timeout)


def test_candidate_not_started_once_the_deadline_passed(tmp_path: Path, fan: Scene) -> None:
    marker = tmp_path / "ran"
    template = candidate(tmp_path, f"open({str(marker)!r}, 'w')\nwrite_ppm()\n")
    error = failure(template, fan, deadline=time.monotonic() - 1)
    assert error.kind == "timeout"
    assert not marker.exists()
    with pytest.raises(CandidateError, match=r"^not started: the run's deadline had passed$"):
        raise error


# --- its output ---------------------------------------------------------------------------------------------


def test_candidate_latin1_and_control_characters_in_output(tmp_path: Path, fan: Scene) -> None:
    body = "sys.stdout.buffer.write(b'caf\\xe9 \\x1b[31mred\\x00\\r\\n\\ttab\\n')\nwrite_ppm()\n"
    run = run_candidate_contained(candidate(tmp_path, body), fan, 5)
    assert run.stdout == "caf\ufffd \\x1b[31mred\\x00\\x0d\n\ttab\n"


def test_candidate_huge_output_kept_capped_in_little_memory(tmp_path: Path, fan: Scene) -> None:
    body = (
        "chunk = b'x' * (1 << 20)\n"
        "for _ in range(50):\n    sys.stdout.buffer.write(chunk)\n"
        "sys.stderr.write('last words\\n')\nwrite_ppm()\n"
    )
    tracemalloc.start()
    try:
        run = run_candidate_contained(candidate(tmp_path, body), fan, 10)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 4 << 20
    assert len(run.stdout) < 70_000
    assert f"\n[… {50 * (1 << 20) - (64 << 10)} bytes dropped]\n" in run.stdout
    assert run.stdout.startswith("x" * 32768) and run.stdout.endswith("x" * 32768)
    assert run.stderr == "last words\n"


# --- what it wrote at {out} ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "kind", "written", "message"),
    [
        ("pass\n", "no-image", "nothing written", r"^wrote no image at \{out\} \(candidate\.ppm\): nothing written$"),
        ("os.mkfifo(out)\n", "bad-image", "a FIFO", r"^\{out\} is a FIFO, not a regular file: write a PNG or PPM"),
        ("os.mkdir(out)\n", "bad-image", "a directory", r"^\{out\} is a directory, not a regular file"),
        (
            "os.symlink('/dev/zero', out)\n",
            "bad-image",
            "a symbolic link to /dev/zero",
            r"^\{out\} is a symbolic link \(to /dev/zero\), not a regular file: write the image itself$",
        ),
        (
            "open(out, 'wb').truncate((64 << 20) + 1)\n",
            "bad-image",
            "a file of 67108865 bytes",
            r"^\{out\} is 67108865 bytes, more than the 67108864 an image may take; not read$",
        ),
        ("open(out, 'wb')\n", "bad-image", "an empty file", r"^wrote an empty file at \{out\}"),
    ],
)
def test_candidate_out_that_is_not_an_image_file(
    tmp_path: Path, fan: Scene, body: str, kind: str, written: str, message: str
) -> None:
    started = time.monotonic()
    error = failure(candidate(tmp_path, body), fan, keep_dir=tmp_path / "kept")
    assert time.monotonic() - started < 2
    assert (error.kind, error.written, error.written_copy, error.written_pixels) == (kind, written, None, None)
    with pytest.raises(CandidateError, match=message):
        raise error


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (png_declaring(100_000, 100_000), r"^wrote a 100000x100000 image; the scene is 64x64 \(not decoded: over"),
        (b"P6\n16384 16384\n255\n" + bytes(30), r"^wrote a 16384x16384 image; the scene is 64x64 \(not decoded"),
        (b"P3\n# huge\n100000 100000 255\n0 0 0\n", r"^wrote a 100000x100000 image; the scene is 64x64 \(not decoded"),
    ],
)
def test_candidate_huge_declared_image_refused_from_its_header(
    tmp_path: Path, fan: Scene, data: bytes, message: str
) -> None:
    tracemalloc.start()
    try:
        error = failure(copying_candidate(tmp_path, data), fan)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 4 << 20
    assert error.kind == "wrong-size" and error.written_pixels is None
    with pytest.raises(CandidateError, match=message):
        raise error


def test_candidate_wrong_size_keeps_its_pixels_and_a_copy(tmp_path: Path, fan: Scene) -> None:
    error = failure(candidate(tmp_path, "write_ppm(10, 8, (1, 2, 3))\n"), fan, keep_dir=tmp_path / "kept")
    assert error.kind == "wrong-size" and error.written == "a 10x8 PPM (P6) (252 bytes)"
    assert error.written_pixels is not None and error.written_pixels.shape == (8, 10, 3)
    assert (error.written_pixels == (1, 2, 3)).all()
    assert error.written_copy == tmp_path / "kept" / "candidate-triangles-fan.written.ppm"
    assert error.written_copy.read_bytes().startswith(b"P6\n10 8\n255\n")
    with pytest.raises(CandidateError, match=r"^wrote a 10x8 image; the scene is 64x64$"):
        raise error


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (png_declaring(64, 64, b"not zlib at all"), r"^wrote an unreadable image: a corrupt PNG \("),
        (png_bytes(np.zeros((64, 64, 3), np.uint8))[:60], r"^wrote an unreadable image: a corrupt PNG \("),
        (b"\x89PNG\r\n\x1a\n\x00\x00", r"^wrote an unreadable image: a PNG cut short in its header \(10 bytes\)$"),
        (b"P6\n64 64\n255\n" + bytes(100), r"^wrote an unreadable image: a P6 PPM cut short: 100 of its 12288 raster"),
        (b"P3 64 64 255\n1 2 x", r"a P3 PPM raster with a byte that is not a digit or whitespace \(b'x'\)$"),
        (b"P3 64 64 255\n" + b"1 " * 100, r"^wrote an unreadable image: a P3 PPM cut short: 100 of its 12288 samples"),
        (b"P3 64 64 15\n" + b"16 " * 12288, r"a P3 PPM raster with a sample over maxval 15$"),
        (b"P6 64 64 0\n", r"a P6 PPM with maxval 0; it must be in 1\.\.65535$"),
        (b"P6 64 abc", r"a P6 PPM header whose height is not a number \(b'abc'\)$"),
        (b"P5 64 64 255\n", r"a P5 Netpbm file; write a colour PPM \(P3 or P6\) or a PNG$"),
        (b"GIF89a\x01\x00", r"^wrote an unreadable image: neither a PNG nor a PPM \(it starts with b'GIF89a"),
    ],
)
def test_candidate_corrupt_image_is_a_clear_error(tmp_path: Path, fan: Scene, data: bytes, message: str) -> None:
    error = failure(copying_candidate(tmp_path, data), fan, keep_dir=tmp_path / "kept")
    assert error.kind == "bad-image"
    assert error.written_copy is not None and error.written_copy.read_bytes() == data
    with pytest.raises(CandidateError, match=message):
        raise error


def test_candidate_png_over_pillow_max_image_pixels_refused(
    tmp_path: Path, fan: Scene, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)
    data = png_bytes(np.zeros((64, 64, 3), np.uint8))
    with pytest.raises(CandidateError, match=r"a PNG of 4096 pixels, over Pillow's MAX_IMAGE_PIXELS 1000$"):
        run_candidate_contained(copying_candidate(tmp_path, data), fan, 5)


RAMP = np.arange(64 * 64 * 3, dtype=np.int64).reshape(64, 64, 3) % 256


@pytest.mark.parametrize(
    "encoding", ["P6", "P3 with comments", "P6 16-bit", "P3 maxval 15", "PNG", "PNG RGBA", "PNG grey"]
)
def test_candidate_image_formats_decoded(tmp_path: Path, fan: Scene, encoding: str) -> None:
    ramp = RAMP.astype(np.uint8)
    expected = ramp
    if encoding == "P6":
        data = b"P6\n64 64\n255\n" + ramp.tobytes()
    elif encoding == "P3 with comments":
        numbers = "\n".join(" ".join(map(str, row)) for row in ramp.reshape(64, -1))
        data = f"P3\n# by the lab\n64 # width\n64\n# maxval next\n255\n# raster\n{numbers}\n".encode()
    elif encoding == "P6 16-bit":
        data = b"P6 64 64 65535\n" + (ramp.astype(">u2") * 257).tobytes()
    elif encoding == "P3 maxval 15":
        quantised = RAMP % 16
        data = b"P3 64 64 15\n" + " ".join(map(str, quantised.ravel())).encode()
        expected = (quantised * 17).astype(np.uint8)
    elif encoding == "PNG":
        data = png_bytes(ramp)
    elif encoding == "PNG RGBA":
        data = png_bytes(np.dstack([ramp, np.full((64, 64), 128, np.uint8)]))
    else:
        data = png_bytes(ramp[:, :, 0])
        expected = np.repeat(ramp[:, :, :1], 3, axis=2)
    run = run_candidate_contained(copying_candidate(tmp_path, data), fan, 5)
    np.testing.assert_array_equal(run.frame.color, expected)


def test_candidate_image_guard_reads_the_header_only(tmp_path: Path) -> None:
    header = parse_header(b"P6 #c\n 3\t2 # two rows\n255\n")
    assert (header.format, header.magic, header.width, header.height, header.maxval) == ("PPM", "P6", 3, 2, 255)
    assert parse_header(png_declaring(7, 5)).describe(65) == "a 7x5 PNG (65 bytes)"
    path = tmp_path / "image.ppm"
    path.write_bytes(b"P6 2 1 255\n" + bytes(6))
    with pytest.raises(ImageRefused, match=r"^wrote a 2x1 image; the scene is 3x1$") as caught:
        read_written_image(path, 3, 1)
    assert caught.value.pixels is not None and caught.value.pixels.shape == (1, 2, 3)


# --- reporting ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("placeholder", ["{scene}", "{scene_json}"])
def test_candidate_rerun_command_reproduces_the_image(tmp_path: Path, fan: Scene, placeholder: str) -> None:
    script = tmp_path / "student lab.py"  # a space, so the rerun line must quote
    script.write_text(
        "import sys, zlib\n"
        "shade = zlib.crc32(open(sys.argv[1], 'rb').read()) % 256\n"
        "open(sys.argv[2], 'wb').write(b'P6 64 64 255\\n' + bytes([shade, 7, 9]) * 4096)\n"
    )
    template = f"{PYTHON} {shlex.quote(str(script))} {placeholder} {{out}}"
    kept = tmp_path / "kept"
    run = run_candidate_contained(template, fan, 5, keep_dir=kept, name="alice")
    assert isinstance(run, CandidateRun) and run.name == "alice"
    assert run.argv[:2] == (sys.executable, str(script))
    assert run.argv[3].endswith("/candidate.ppm")
    rerun = shlex.split(run.rerun)
    assert rerun[-1] == str(kept / "alice-triangles-fan.rerun.ppm")
    subprocess.run(rerun, check=True, timeout=10)
    pixels, _ = read_written_image(Path(rerun[-1]), 64, 64)
    np.testing.assert_array_equal(pixels, run.frame.color)


# --- classes of candidates ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("alice=python3 alice.py {scene} {out}", ("alice", "python3 alice.py {scene} {out}")),
        ("b.o-b_2=./lab {scene_json} {out}", ("b.o-b_2", "./lab {scene_json} {out}")),
        ("./lab --size=3 {scene} {out}", ("candidate", "./lab --size=3 {scene} {out}")),
        ("/opt/a=b/lab {out}", ("candidate", "/opt/a=b/lab {out}")),
    ],
)
def test_candidate_spec_parsed(spec: str, expected: tuple[str, str]) -> None:
    assert parse_candidate_spec(spec) == expected


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("al@ice=./lab {out}", r"^candidate 'al@ice=\./lab \{out\}': the name 'al@ice' may use only letters"),
        ("bob=./lab {scene}", r"^candidate command '\./lab \{scene\}': the command must contain \{out\}"),
        ("=./lab {out}", r"the name '' may use only letters"),
    ],
)
def test_candidate_spec_errors(spec: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        parse_candidate_spec(spec)


def test_candidate_file_lists_a_class(tmp_path: Path) -> None:
    listing = tmp_path / "class.txt"
    listing.write_text("# the 2011 class\n\nalice=python3 alice.py {scene} {out}\n  bob = ./bob {out}\n")
    with pytest.raises(ValueError, match=r"^.*class\.txt:4: expected NAME=COMMAND, e\.g\. alice=python3 alice"):
        load_candidates_file(listing)
    listing.write_text("# the 2011 class\n\nalice=python3 alice.py {scene} {out}\n   bob=./bob '{scene}' {out}\n")
    assert load_candidates_file(listing) == [
        ("alice", "python3 alice.py {scene} {out}"),
        ("bob", "./bob '{scene}' {out}"),
    ]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("alice=./a {out}\n./lab {scene} {out}\n", r"class\.txt:2: expected NAME=COMMAND"),
        ("alice=./a {out}\nalice=./b {out}\n", r"class\.txt:2: the name 'alice' is already used on line 1$"),
        ("# nobody\n\n", r"class\.txt: no candidates; write one NAME=COMMAND per line$"),
        ("\nalice=./a {scnee} {out}\n", r"class\.txt:2: candidate command '\./a \{scnee\} \{out\}': unknown"),
        ("alice=./a '{out}\n", r"class\.txt:1: candidate command .*: no closing quotation"),
    ],
)
def test_candidate_file_errors_name_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    listing = tmp_path / "class.txt"
    listing.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_candidates_file(listing)


def test_candidate_error_defaults_keep_the_old_one_argument_form() -> None:
    error = CandidateError("timed out")
    assert (str(error), error.kind, error.written, error.argv) == ("timed out", "exit-status", "nothing written", ())


@pytest.mark.parametrize(
    "template",
    [
        'sh -c \'python3 c.py "{scene}" "{out}"\'',
        "bash -ec 'lab {scene}' {out}",
        "/bin/sh -c 'x {scene_json} y' {out}",
    ],
)
def test_placeholders_inside_a_shell_script_are_refused(template: str) -> None:
    # Substituted into shell code, a scene file named $(touch PWNED).toml would run.
    with pytest.raises(ValueError, match="would be run as shell code"):
        check_template(template)


def test_a_shell_script_taking_its_files_as_arguments_is_fine() -> None:
    check_template('sh -c \'python3 c.py "$1" "$2"\' _ {scene} {out}')


@pytest.mark.parametrize("name", [".", ".."])
def test_candidate_names_of_dots_only_are_refused(name: str) -> None:
    with pytest.raises(ValueError, match="name"):
        parse_candidate_spec(f"{name}=./lab {{scene}} {{out}}")
