"""extremes stage, hostile input (issue 12): every file a user or a fuzzer can hand the tools gets one exception
naming the file (and its line or key), the CLI exit 2 and a message, never a traceback, a huge allocation or a
silently truncated path; writes that do not reach the disk fail loudly; concurrent draws are serialized."""

from __future__ import annotations

import dataclasses
import os
import struct
import subprocess
import sys
import threading
import time
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from PIL import Image as PILImage

import cpu_renderer as cr
from cpu_renderer.io import load_image, save_image
from crosscheck.cli import main
from crosscheck.renderers.cpu import render_scene
from scenes.geometry import OFF_DEFAULT_FACE_COLOR, OffError, read_off
from scenes.image_files import read_image_file
from scenes.loader import (
    MAX_MESHES,
    MAX_PIXELS,
    MAX_PROCEDURAL_TRIANGLES,
    MAX_WORLD,
    SceneError,
    library_paths,
    load_scene,
    parse_scene_text,
)

LINE_SCENE = (
    '[scene]\nname = "t"\nstage = "lines"\nsize = [8, 8]\n[[lines]]\nfrom = [0, 0]\nto = [5, 3]\ncolor = [0, 0, 0]\n'
)
MESH_SCENE = '[scene]\nname = "t"\nstage = "mesh"\nsize = [8, 8]\n[[meshes]]\nprocedural = "cube"\n'


# --- PPM: the declared size against the budget and the file's bytes, before allocating ---------------------------


def test_extremes_hostile_ppm_declaring_16384_squared_fails_at_once(tmp_path: Path) -> None:
    path = tmp_path / "bomb.ppm"
    path.write_bytes(b"P6\n16384 16384\n255\n\0\0")  # 21 bytes
    assert len(path.read_bytes()) == 21
    started = time.perf_counter()
    with pytest.raises(ValueError, match=rf"^{path}:2: a 16384x16384 image is over the 67108864-pixel budget"):
        cr.Image.import_ppm(str(path))
    assert time.perf_counter() - started < 0.5
    with pytest.raises(ValueError, match=rf"^{path}:2: a 16384x16384 image is over the"):
        load_image(path)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"P6\n8192 8192\n255\n", r"bomb.ppm:3: truncated pixel data: expected 201326592 bytes for 8192x8192, got 0"),
        (b"P3\n4000 4000\n255\n0 0 0", r"bomb.ppm:3: truncated pixel data: expected at least 95999999 bytes"),
        (b"P3 1 1 255 1 2", r"bomb.ppm:1: truncated pixel data: expected at least 5 bytes for 1x1 \(P3\), got 4"),
    ],
)
def test_extremes_hostile_ppm_size_is_checked_against_the_file(tmp_path: Path, content: bytes, message: str) -> None:
    path = tmp_path / "bomb.ppm"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        cr.Image.import_ppm(str(path))
    with pytest.raises(ValueError, match=message):
        cr.Image.parse_ppm(content, "bomb.ppm")


def test_extremes_hostile_ppm_budget_is_exported() -> None:
    assert cr.MAX_PPM_PIXELS == 8192 * 8192
    with pytest.raises(ValueError, match=r"b.ppm:1: a 8193x8192 image is over the 67108864-pixel budget"):
        cr.Image.parse_ppm(b"P6 8193 8192 255\n", "b.ppm")


@pytest.mark.skipif(
    "ASAN_OPTIONS" in os.environ,
    reason="AddressSanitizer reserves its shadow memory up front: an address-space limit aborts it",
)
def test_extremes_hostile_ppm_out_of_memory_names_the_file(tmp_path: Path) -> None:
    """Under an address-space limit the reader's allocations fail: an OSError naming the file, no bare
    std::bad_alloc (MemoryError without a name). Run in a child process, which the limit cannot outlive."""
    path = tmp_path / "big.ppm"
    with path.open("wb") as file:
        file.write(b"P6\n8192 8192\n255\n")
        file.truncate(len(b"P6\n8192 8192\n255\n") + 3 * 8192 * 8192)  # sparse: no disk used
    child = (
        "import resource, sys\n"
        "import cpu_renderer as cr\n"
        "soft, hard = resource.getrlimit(resource.RLIMIT_AS)\n"
        "used = int(open('/proc/self/statm').read().split()[0]) * resource.getpagesize()\n"
        "resource.setrlimit(resource.RLIMIT_AS, (used + (96 << 20), hard))\n"
        "try:\n"
        "    cr.Image.import_ppm(sys.argv[1])\n"
        "except OSError as error:\n"
        "    print('OSError', error)\n"
    )
    done = subprocess.run([sys.executable, "-c", child, str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"OSError cannot read '{path}': out of memory"), done.stdout


# --- PNG through Pillow: header checked before decoding, Pillow's exceptions named ---------------------------------


def _png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _png(width: int, height: int, idat: bytes = b"") -> bytes:
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header) + _png_chunk(b"IDAT", idat) + _png_chunk(b"IEND", b"")


def _good_png(tmp_path: Path) -> bytes:
    path = tmp_path / "good.png"
    PILImage.fromarray(np.full((4, 5, 3), 7, np.uint8), "RGB").save(path)
    return path.read_bytes()


@pytest.mark.parametrize(
    ("name", "make", "message"),
    [
        ("bomb", lambda good: _png(100000, 100000, zlib.compress(b"")), r"over Pillow's MAX_IMAGE_PIXELS"),
        ("truncated", lambda good: good[: len(good) // 2], r"not a readable image"),
        ("garbage", lambda good: good[:16] + b"\xff" * 40, r"not a readable image"),
        ("bad-crc", lambda good: good[:29] + bytes([good[29] ^ 0xFF]) + good[30:], r"not a readable image"),
        ("bad-zlib", lambda good: _png(4, 4, b"\x78\x9c\xff\xff\xff"), r"not a readable image"),
        ("empty", lambda good: b"", r"not a readable image"),
    ],
)
def test_extremes_hostile_png_is_a_value_error_naming_the_file(
    tmp_path: Path, name: str, make: object, message: str
) -> None:
    path = tmp_path / f"{name}.png"
    path.write_bytes(make(_good_png(tmp_path)))  # type: ignore[operator]
    with pytest.raises(ValueError, match=rf"^{path}: .*{message}"):
        load_image(path)
    with pytest.raises(ValueError, match=rf"^{path}: "):
        read_image_file(path)


def test_extremes_hostile_png_respects_pillows_max_image_pixels(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "t.png"
    path.write_bytes(_good_png(tmp_path))
    assert load_image(path).shape == (4, 5, 3)
    monkeypatch.setattr(PILImage, "MAX_IMAGE_PIXELS", 10)
    with pytest.raises(ValueError, match=rf"^{path}: over Pillow's MAX_IMAGE_PIXELS \(Image size \(20 pixels\)"):
        load_image(path)
    monkeypatch.setattr(PILImage, "MAX_IMAGE_PIXELS", None)  # Pillow's check off: the renderer's budget remains
    path.write_bytes(_png(10000, 8000, zlib.compress(b"")))
    with pytest.raises(ValueError, match=rf"^{path}: declares 10000x8000 pixels, over the 67108864-pixel image"):
        load_image(path)


# --- writes that do not reach the disk ----------------------------------------------------------------------------


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_extremes_hostile_writes_to_a_full_disk_fail_with_the_path_and_reason(tmp_path: Path) -> None:
    with pytest.raises(OSError, match=r"cannot write '/dev/full' \(flush\): No space left on device"):
        cr.Image(4, 4).export_ppm("/dev/full")
    with pytest.raises(OSError, match=r"cannot write '/dev/full' .*No space left on device"):
        cr.Image(400, 400).export_ppm("/dev/full")  # fails in the rows, before the flush
    full_png = tmp_path / "full.png"
    full_png.symlink_to("/dev/full")
    with pytest.raises(OSError, match=rf"cannot write '{full_png}': No space left on device"):
        save_image(np.zeros((64, 64, 3), np.uint8), full_png)
    full_ppm = tmp_path / "full.ppm"
    full_ppm.symlink_to("/dev/full")
    with pytest.raises(OSError, match=rf"cannot write '{full_ppm}' .*No space left on device"):
        save_image(np.zeros((8, 8, 3), np.uint8), full_ppm)


def test_extremes_hostile_write_errors_name_the_path(tmp_path: Path) -> None:
    with pytest.raises(OSError, match=r"cannot open '.*no/dir/x.ppm' for writing: No such file or directory"):
        cr.Image(1, 1).export_ppm(str(tmp_path / "no" / "dir" / "x.ppm"))
    with pytest.raises(ValueError, match=r"x.bmpx: unknown image format '.bmpx'"):
        save_image(np.zeros((2, 2, 3), np.uint8), tmp_path / "x.bmpx")


# --- a NUL byte in a path -------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda p: cr.Mesh().load_off(p),
        lambda p: cr.Image.import_ppm(p),
        lambda p: cr.Image(2, 2).export_ppm(p),
        lambda p: load_image(p),
        lambda p: save_image(np.zeros((2, 2, 3), np.uint8), p),
    ],
    ids=["load_off", "import_ppm", "export_ppm", "load_image", "save_image"],
)
def test_extremes_hostile_nul_in_a_path_is_refused(tmp_path: Path, call: object) -> None:
    (tmp_path / "a").write_text("OFF\n0 0\n")  # the prefix exists: a truncated path would open it
    with pytest.raises(ValueError, match=r"holds a NUL byte: a file name cannot contain one"):
        call(str(tmp_path / "a") + "\0.ppm")  # type: ignore[operator]


def test_extremes_hostile_nul_in_a_scene_path(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match=r"cannot read \(embedded null byte\)"):
        load_scene(str(tmp_path / "s") + "\0.toml")


# --- OFF: both parsers agree on hostile files ------------------------------------------------------------------------

TRIANGLE_FACES = "3 0 1 2\n"


def _off(vertices: str, faces: str = TRIANGLE_FACES, header: str = "OFF\n3 1 0\n") -> bytes:
    return (header + vertices + faces).encode("latin-1")


def _both(tmp_path: Path, data: bytes) -> tuple[cr.Mesh, tuple[np.ndarray, np.ndarray]]:
    path = tmp_path / "m.off"
    path.write_bytes(data)
    mesh = cr.Mesh()
    mesh.load_off(str(path))
    return mesh, read_off(path)


REFUSED_OFF = {
    "max-double": (_off("0 0 0\n1.7e308 0 0\n0 1 0\n"), r":4: x '1.7e308' is out of range: coordinates must be"),
    "past-max-world": (_off("0 0 0\n1 0 0\n0 -1.0000001e18 0\n"), r":5: y '-1.0000001e18' is out of range"),
    "normal-out-of-range": (
        _off("0 0 0 0 0 1\n1 0 0 0 0 1e19\n0 1 0 0 0 1\n", header="NOFF\n3 1\n"),
        r":4: nz '1e19' is out of range",
    ),
    "overflow-to-inf": (_off("0 0 0\n1e400 0 0\n0 1 0\n"), r":4: x is not finite"),
    "nan": (_off("0 0 0\n1 0 0\n0 1 NaN\n"), r":5: z is not finite"),
    "hex-float": (_off("0 0 0\n0x1p3 0 0\n0 1 0\n"), r":4: x: expected a number, got '0x1p3'"),
    "underscore": (_off("0 0 0\n1_0 0 0\n0 1 0\n"), r":4: x: expected a number, got '1_0'"),
    "nul-in-token": (_off("0 0 0\n1\0 0 0\n0 1 0\n"), r":4: x: expected a number"),
    "no-break-space": (_off("0 0 0\n1\xa00 0\n0 1 0\n"), r":4: vertex 1: expected 3 coordinates, got 2 values"),
    "colormap-index": (_off("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 2 7\n"), r":6: expected a colour of 3 or 4 values"),
    "bad-alpha": (_off("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 2 1 0 0 x\n"), r":6: colour alpha: expected a number"),
    "bad-colour": (_off("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 2 1 0 300\n"), r":6: colour channel outside 0..255"),
    "huge-index": (_off("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 " + "9" * 400 + "\n"), r":6: vertex index: expected"),
    "huge-corner-count": (_off("0 0 0\n1 0 0\n0 1 0\n", "9" * 400 + " 0 1 2\n"), r":6: face vertex count"),
    "count-of-2e9": (b"OFF\n2147483647 1\n0 0 0\n", r":3: file ends after 1 of 2147483647 vertices"),
    "count-400-digits": (b"OFF\n" + b"9" * 400 + b" 1\n", r":2: vertex count: expected an integer in 0..2147483647"),
    "bom-twice": (b"\xef\xbb\xbf\xef\xbb\xbfOFF\n0 0\n", r":1: bad header"),
}


@pytest.mark.parametrize("name", list(REFUSED_OFF))
def test_extremes_hostile_off_is_refused_by_both_parsers_at_its_line(tmp_path: Path, name: str) -> None:
    data, message = REFUSED_OFF[name]
    path = tmp_path / "m.off"
    path.write_bytes(data)
    started = time.perf_counter()
    with pytest.raises(ValueError, match=rf"^{path}{message}"):
        cr.Mesh().load_off(str(path))
    with pytest.raises(OffError, match=rf"^{path}{message}"):
        read_off(path)
    assert time.perf_counter() - started < 2.0  # a count of 2**31 allocates nothing


ACCEPTED_OFF = {
    "bom": b"\xef\xbb\xbf" + _off("0 0 0\n1 0 0\n0 1 0\n"),
    "bom-crlf-coff": b"\xef\xbb\xbfCOFF\r\n3 1 0\r\n0 0 0 1 0 0\r\n1 0 0 0 1 0\r\n0 1 0 0 0 1 1\r\n3 0 1 2\r\n",
    "at-max-world": _off("-1e18 0 0\n1e18 0 0\n0 1e18 0\n"),
    "underflow-is-zero": _off("0 0 0\n1e-400 0 0\n0 1 0\n"),
    "leading-zeros": _off("0 0 0\n1 0 0\n0 1 0\n", "3 000 01 0002\n", "OFF\n0003 0001 0\n"),
}


@pytest.mark.parametrize("name", list(ACCEPTED_OFF))
def test_extremes_hostile_off_accepted_by_both_parsers_alike(tmp_path: Path, name: str) -> None:
    mesh, (vertices, faces) = _both(tmp_path, ACCEPTED_OFF[name])
    assert np.array_equal(vertices, mesh.vertices) and np.array_equal(faces, mesh.faces)
    assert np.abs(vertices).max() <= MAX_WORLD


def test_extremes_hostile_off_limit_is_the_scene_loaders() -> None:
    assert cr.MAX_WORLD_COORDINATE == MAX_WORLD


def test_extremes_hostile_off_colours_on_some_faces_only_take_geomviews_grey(tmp_path: Path) -> None:
    data = _off("0 0 0\n1 0 0\n1 1 0\n0 1 0\n", "3 0 1 2\n3 0 2 3 255 0 0\n4 0 1 2 3\n", "OFF\n4 3 0\n")
    mesh, (vertices, faces) = _both(tmp_path, data)
    grey = list(OFF_DEFAULT_FACE_COLOR)
    assert OFF_DEFAULT_FACE_COLOR == (170, 170, 170)  # Geomview: R = G = B = 0.666
    assert mesh.face_colors.tolist() == [grey, [255, 0, 0], grey, grey]
    assert np.array_equal(faces, mesh.faces) and np.array_equal(vertices, mesh.vertices)
    coloured_first = cr.Mesh.parse_off(_off("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 2 0 0 255\n3 0 2 1\n", "OFF\n3 2\n"))
    assert coloured_first.face_colors.tolist() == [[0, 0, 255], grey]


# --- the scene loader: each refusal a SceneError naming file and key (or line) ------------------------------------

REFUSED_SCENES = {
    "400-digit-real": (
        MESH_SCENE + "auto_scale = " + "9" * 400 + "\n",
        r"^s.toml: meshes\[0\].auto_scale: expected a finite number in 1e-09..1e\+09, got an integer of 400 digits$",
    ),
    "400-digit-negative-real": (
        MESH_SCENE + "translate = [-" + "9" * 400 + ", 0, 0]\n",
        r"^s.toml: meshes\[0\].translate\[0\]: expected a finite number .* got an integer of 400 digits$",
    ),
    "400-digit-integer": (
        LINE_SCENE.replace("to = [5, 3]", "to = [" + "9" * 400 + ", 3]"),
        r"^s.toml: lines\[0\].to\[0\]: expected an integer in -2147483647..2147483647, got an integer of 400 digits",
    ),
    "5000-digit-integer": (
        MESH_SCENE + "auto_scale = " + "9" * 5000 + "\n",
        r"^s.toml:7: a number of thousands of digits \(key 'auto_scale'\)$",
    ),
    "500-deep-array": (
        LINE_SCENE.replace("size = [8, 8]", "size = [8, 8]\nbackground = " + "[" * 500 + "]" * 500),
        r"^s.toml:5: arrays or inline tables nested deeper than 32 \(key 'background'\)$",
    ),
    "500-deep-inline-table": (
        MESH_SCENE + "rotate = " + "{a = " * 500 + "1" + "}" * 500 + "\n",
        r"^s.toml:7: arrays or inline tables nested deeper than 32 \(key 'rotate'\)$",
    ),
    "pixel-budget": (
        LINE_SCENE.replace("[8, 8]", "[16384, 16384]"),
        rf"^s.toml: scene.size: 16384x16384 is 268435456 pixels, over the budget of {MAX_PIXELS} a scene$",
    ),
    "eight-spheres-1024": (
        MESH_SCENE.replace('"cube"\n', '"sphere"\nsegments = [1024, 1024]\n')
        + '[[meshes]]\nprocedural = "sphere"\nsegments = [1024, 1024]\n' * 7,
        rf"^s.toml: meshes\[2\].segments: the procedural meshes reach 6285312 triangles here, over the budget of "
        rf"{MAX_PROCEDURAL_TRIANGLES} a scene",
    ),
    "too-many-meshes": (
        MESH_SCENE + '[[meshes]]\nprocedural = "cube"\n' * MAX_MESHES,
        rf"^s.toml: meshes: {MAX_MESHES + 1} mesh instances, over the budget of {MAX_MESHES} a scene$",
    ),
    "huge-world": (MESH_SCENE + "translate = [1.7e308, 0, 0]\n", r"meshes\[0\].translate\[0\]: expected a finite"),
}


@pytest.mark.parametrize("name", list(REFUSED_SCENES))
def test_extremes_hostile_scene_is_a_scene_error_naming_file_and_key(tmp_path: Path, name: str) -> None:
    text, message = REFUSED_SCENES[name]
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneError, match=message.replace("^s.toml", f"^{path}")):
        load_scene(path)
    with pytest.raises(SceneError, match=message):
        parse_scene_text(text, "s.toml")


def test_extremes_hostile_scene_budget_admits_two_spheres_of_1024() -> None:
    two = MESH_SCENE.replace('"cube"\n', '"sphere"\nsegments = [1024, 1024]\n') * 1
    two += '[[meshes]]\nprocedural = "sphere"\nsegments = [1024, 1024]\n'
    assert len(parse_scene_text(two, "s.toml").meshes) == 2


def test_extremes_hostile_scene_with_a_bom_loads(tmp_path: Path) -> None:
    bom, plain = tmp_path / "bom.toml", tmp_path / "plain.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + LINE_SCENE.encode())
    plain.write_text(LINE_SCENE, encoding="utf-8")
    assert dataclasses.replace(load_scene(bom), path=None) == dataclasses.replace(load_scene(plain), path=None)


def test_extremes_hostile_cli_exits_2_with_one_message(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    deep = tmp_path / "deep.toml"
    deep.write_text(LINE_SCENE.replace("size = [8, 8]", "size = [8, 8]\nbackground = " + "[" * 500 + "]" * 500))
    assert main(["render", str(deep), "-o", str(tmp_path / "x.png"), "--renderer", "cpu"]) == 2
    err = " ".join(capsys.readouterr().err.split())  # the console wraps long lines
    assert "nested deeper than 32" in err and "Traceback" not in err
    good = tmp_path / "good.toml"
    good.write_text(LINE_SCENE)
    full = tmp_path / "full.png"
    full.symlink_to("/dev/full")
    assert main(["render", str(good), "-o", str(full), "--renderer", "cpu"]) == 2
    err = " ".join(capsys.readouterr().err.split())
    assert "No space left on device" in err and "Traceback" not in err


# --- thread safety: one image's draws are serialized, separate images draw in parallel --------------------------


def test_extremes_concurrent_draws_into_one_image_keep_every_primitive_id() -> None:
    """Each call holds the image's draw lock with the GIL released: 4 threads drawing 1024 triangles each into one
    image give 4096 distinct ids, each on its own cell (without the lock, ids were lost or doubled)."""
    threads, per_thread, cell = 4, 1024, 4
    image = cr.ImageDrawable(256, 256)
    barrier = threading.Barrier(threads)

    def draw(k: int) -> None:
        barrier.wait()
        for i in range(per_thread):
            n = k * per_thread + i
            x, y = cell * (n % 64), cell * (n // 64)
            image.triangle((x, y), (x + 2, y), (x, y + 2), (k, i % 256, 0))

    with ThreadPoolExecutor(threads) as pool:
        list(pool.map(draw, range(threads)))
    assert image.next_primitive_id == threads * per_thread
    ids = image.primitive_ids[::cell, ::cell]  # the corner pixel of each cell
    assert sorted(ids.reshape(-1).tolist()) == list(range(threads * per_thread))


def test_extremes_concurrent_renders_into_separate_images_equal_serial_ones() -> None:
    paths = [p for p in library_paths() if "cgal" not in p.stem][:12]
    scenes = [load_scene(p) for p in paths]
    serial = [render_scene(s) for s in scenes]
    with ThreadPoolExecutor(4) as pool:
        parallel = list(pool.map(render_scene, scenes * 2))
    for i, frame in enumerate(parallel):
        expected = serial[i % len(scenes)]
        assert np.array_equal(frame.color, expected.color), paths[i % len(scenes)]
        assert np.array_equal(frame.primitive_id, expected.primitive_id)
        if expected.depth is not None:
            assert frame.depth is not None and np.array_equal(frame.depth, expected.depth)


def test_extremes_concurrent_engine_draws_into_one_image_are_serialized() -> None:
    """Two threads sharing one engine and one z-buffered image: the engine's lock, then the image's."""
    image = cr.ImageDrawableZBuffer(64)
    engine = cr.RenderEngine(cr.Camera())
    engine.record_outlines = True
    positions = np.array([[-0.5, -0.5, 3.0], [0.5, -0.5, 3.0], [0.0, 0.5, 3.0]])
    colors = np.zeros((3, 3), np.uint8)
    faces = np.array([[0, 1, 2]], np.int32)

    def draw(_: int) -> None:
        for _ in range(200):
            engine.render_triangles(image, positions, colors, faces)

    with ThreadPoolExecutor(2) as pool:
        list(pool.map(draw, range(2)))
    assert image.next_primitive_id == 400 and len(engine.outlines) == 400


@pytest.mark.parametrize(
    "read", [lambda p: cr.Mesh().load_off(p), lambda p: cr.Image.import_ppm(p)], ids=["off", "ppm"]
)
def test_extremes_hostile_readers_refuse_folders_and_devices(tmp_path: Path, read: object) -> None:
    with pytest.raises(OSError, match=rf"cannot read '{tmp_path}': it is a directory"):
        read(str(tmp_path))  # type: ignore[operator]
    with pytest.raises(OSError, match=r"cannot read '/dev/zero': not a regular file \(a FIFO, socket or device\)"):
        read("/dev/zero")  # type: ignore[operator]


@pytest.mark.parametrize("digits", ["0x" + "ab" * 3000, "0o" + "7" * 5000, "0b" + "1" * 9000])
def test_hostile_hex_octal_binary_integers_of_thousands_of_digits_name_their_line_and_key(digits: str) -> None:
    from scenes.loader import SceneError, parse_scene_text

    with pytest.raises(SceneError, match=r"x\.toml:4: a number of thousands of digits \(key 'size'\)"):
        parse_scene_text(f'[scene]\nname = "x"\nstage = "triangles"\nsize = [{digits}, 16]\n', "x.toml")
