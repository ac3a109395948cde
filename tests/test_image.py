"""The lab's image class: fill, checked pixels, PPM export and import, numpy views, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cpu_renderer as cr


def test_image_fill_and_pixels_view_without_copy() -> None:
    image = cr.ImageDrawable(5, 3)
    image.fill((10, 20, 30))
    view = image.pixels
    assert view.shape == (3, 5, 3) and view.dtype == np.uint8
    image.set_pixel((4, 2), (1, 2, 3))
    assert tuple(view[2, 4]) == (1, 2, 3)  # the view sees the C++ buffer
    view[0, 0] = (7, 8, 9)
    assert image.get_pixel((0, 0)) == (7, 8, 9)
    assert image.primitive_ids.dtype == np.int32 and np.all(image.primitive_ids == -1)


def test_image_square_constructor_as_in_the_lab() -> None:
    image = cr.ImageDrawable(50)
    assert (image.width, image.height) == (50, 50)
    assert cr.Image(3).pixels.shape == (3, 3, 3)


def test_image_view_outlives_the_python_name() -> None:
    view = cr.ImageDrawable(4, 4).pixels  # the array keeps its owner alive
    view[...] = 5
    assert int(view.sum()) == 5 * 48


@pytest.mark.parametrize("u", [(-1, 0), (0, -1), (5, 0), (0, 3), (100, 100)])
def test_image_pixel_bounds_are_checked(u: tuple[int, int]) -> None:
    image = cr.Image(5, 3)
    with pytest.raises(IndexError, match=r"outside the 5x3 image \(x in 0..4, y in 0..2\)"):
        image.set_pixel(u, (0, 0, 0))
    with pytest.raises(IndexError, match="outside the 5x3 image"):
        image.get_pixel(u)


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (16385, 1), (1, 100000), (-3, 4)])
def test_image_size_limits(size: tuple[int, int]) -> None:
    with pytest.raises(ValueError, match=r"image size .* is outside 1..16384 on a side"):
        cr.ImageDrawable(*size)


@pytest.mark.parametrize(("channel", "value"), [("r", 256), ("g", -1), ("b", 1000)])
def test_image_colour_channels_are_checked(channel: str, value: int) -> None:
    rgb = {"r": 0, "g": 0, "b": 0} | {channel: value}
    with pytest.raises(ValueError, match=rf"color channel {channel}={value} is outside 0..255"):
        cr.Image(2, 2).fill((rgb["r"], rgb["g"], rgb["b"]))
    with pytest.raises(ValueError, match=r"outside 0\.\.255"):
        cr.Color(rgb["r"], rgb["g"], rgb["b"])


def test_image_ppm_round_trip(tmp_path: Path) -> None:
    image = cr.ImageDrawable(7, 4)
    rng = np.random.default_rng(1)
    image.pixels[...] = rng.integers(0, 256, (4, 7, 3), dtype=np.uint8)
    path = tmp_path / "pic.ppm"
    image.export_ppm(str(path))
    assert path.read_text().startswith("P3\n7 4\n255\n")
    back = cr.Image.import_ppm(str(path))
    assert (back.width, back.height) == (7, 4)
    assert np.array_equal(back.pixels, image.pixels)


def test_image_ppm_binary_comments_and_maxval(tmp_path: Path) -> None:
    path = tmp_path / "p6.ppm"
    path.write_bytes(b"P6\n# a comment\n2 1 # trailing\n15\n" + bytes([15, 0, 5, 0, 15, 10]))
    image = cr.Image.import_ppm(str(path))
    assert image.get_pixel((0, 0)) == (255, 0, 85) and image.get_pixel((1, 0)) == (0, 255, 170)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (
            b"P5\n1 1\n255\n\x00",
            r"bad.ppm:1: expected the PPM magic 'P3' \(ASCII\) or 'P6' \(binary\), got 'P5'",
        ),
        (b"P3\n2 x\n255\n", r"bad.ppm:2: expected height \(an integer in 1..16384\), got 'x'"),
        (b"P3\n0 1\n255\n", r"bad.ppm:2: width 0 is outside 1..16384"),
        (b"P3\n1 1\n65535\n0 0 0", r"bad.ppm:3: maxval 65535 is outside 1..255"),
        (b"P3\n2 1\n255\n1 2 3\n4   ", r"bad.ppm:5: unexpected end of file, expected a channel value"),
        (b"P3\n2 1\n255\n1 2 3\n4 5", r"bad.ppm:3: truncated pixel data: expected at least 11 bytes for 2x1 \(P3\)"),
        (b"P3\n1 1\n255\n1 2 300\n", r"bad.ppm:4: a channel value 300 is outside 0..255"),
        (
            b"P6\n4 4\n255\n" + b"\x00" * 10,
            r"bad.ppm:3: truncated pixel data: expected 48 bytes for 4x4, got 10",
        ),
        (b"", r"bad.ppm:1: expected the PPM magic"),
    ],
)
def test_image_ppm_errors_name_file_and_line(tmp_path: Path, content: bytes, message: str) -> None:
    path = tmp_path / "bad.ppm"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=message):
        cr.Image.import_ppm(str(path))


def test_image_ppm_missing_file_is_oserror(tmp_path: Path) -> None:
    with pytest.raises(OSError, match=r"cannot open .*nope\.ppm. for reading"):
        cr.Image.import_ppm(str(tmp_path / "nope.ppm"))
    with pytest.raises(OSError, match="for writing"):
        cr.Image(1, 1).export_ppm(str(tmp_path / "no" / "dir" / "x.ppm"))


def test_image_save_and_load_png_and_ppm(tmp_path: Path) -> None:
    image = cr.ImageDrawable(9, 6)
    image.fill((255, 255, 255))
    image.triangle((0, 0), (8, 0), (0, 5), (0, 128, 255))
    for name in ("a.png", "a.ppm"):
        cr.save_image(image.pixels, tmp_path / name)
        assert np.array_equal(cr.load_image(tmp_path / name), image.pixels)
    cr.save_image(image, tmp_path / "b.ppm")
    assert np.array_equal(cr.load_image(tmp_path / "b.ppm"), image.pixels)
    with pytest.raises(ValueError, match=r"expected uint8 pixels of shape \[H, W, 3\]"):
        cr.save_image(np.zeros((3, 3), np.float32), tmp_path / "c.png")


def test_image_batch_arguments_are_checked() -> None:
    image = cr.ImageDrawable(8, 8)
    with pytest.raises(ValueError, match="2 primitives but 1 colour sets"):
        image.triangles(np.zeros((2, 3, 2), np.int32), np.zeros((1, 3, 3), np.uint8), cr.TriangleFill.FLAT)
    with pytest.raises(TypeError):
        image.triangles(np.zeros((2, 3, 2), np.float64), np.zeros((2, 3, 3), np.uint8), cr.TriangleFill.FLAT)
    with pytest.raises(TypeError):
        image.lines(np.zeros((2, 2, 2), np.int32)[:, ::-1], np.zeros((2, 2, 3), np.uint8))  # not contiguous


def test_image_v3_vector_operations() -> None:
    p = cr.V3(1.5, 1.0, -2.0)
    o = p.dot(cr.V3(1, 1, 0)) * p
    assert (o.x, o.y, o.z) == (3.75, 2.5, -5.0)
    e = (o + p).normalized()
    assert e.norm() == pytest.approx(1.0)
    zero = cr.V3(0, 0, 0).normalized()
    assert (zero.x, zero.y, zero.z) == (0.0, 0.0, 0.0)
    c = cr.V3(1, 0, 0).cross(cr.V3(0, 1, 0))
    assert (c.x, c.y, c.z) == (0.0, 0.0, 1.0)


def test_image_ppm_error_messages_stay_text_whatever_the_bytes() -> None:
    from cpu_renderer import Image

    with pytest.raises(ValueError, match=r"x.ppm:1: expected the PPM magic .* got '\\x89PNG'"):
        Image.parse_ppm(b"\x89PNG\r\n\x1a\n", "x.ppm")
    with pytest.raises(ValueError, match=r"x.ppm:2: expected width .*got '\\xc3\('"):
        Image.parse_ppm(b"P3\n\xc3\x28 2\n255\n", "x.ppm")
