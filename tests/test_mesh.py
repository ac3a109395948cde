"""mesh stage: load_off and its quirks and errors, compute_normal, fill_color, auto_scale, render_mesh."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cpu_renderer import Camera, ImageDrawableZBuffer, LightParameters, Mesh, RenderEngine, ShadingParameters

TETRA = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"


@pytest.mark.parametrize(
    "text",
    [
        TETRA,
        TETRA.replace("\n", "\r\n"),  # CRLF
        "# a comment\n\nOFF 4 4 0\n" + TETRA.split("\n", 2)[2],  # counts on the header line, comment, blank
        TETRA.replace(" ", "   ").replace("\n3", "\n 3") + "\n\n",  # extra spaces, trailing blank lines
        TETRA.replace("3 0 2 1\n", "3 0 2 1 255 0 0\n")
        .replace("3 0 1 3\n", "3 0 1 3 0 255 0\n")
        .replace("3 0 3 2\n", "3 0 3 2 0 0 255\n")
        .replace("3 1 2 3\n", "3 1 2 3 9 9 9\n"),  # face colours
    ],
    ids=["plain", "crlf", "header-counts-comments", "spaces", "face-colours"],
)
def test_mesh_off_quirks(text: str) -> None:
    mesh = Mesh.parse_off(text, "t.off")
    assert mesh.vertices.shape == (4, 3) and mesh.faces.tolist()[0] == [0, 2, 1]


def test_mesh_off_polygons_are_fanned_and_face_colours_kept() -> None:
    mesh = Mesh.parse_off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3 0.5 0 1\n", "q.off")
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3]] and mesh.face_source.tolist() == [0, 0]
    assert mesh.face_colors.tolist() == [[128, 0, 255], [128, 0, 255]]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("PLY\n", r"t.off:1: bad header"),
        ("OFF\n2 1\n0 0 0\n", r"t.off:3: file ends after 1 of 2 vertices"),
        ("OFF\n1 1 0\n0 0 nan\n3 0 0 0\n", r"t.off:3: z is not finite"),
        ("OFF\n1 1 0\n0 0 0\n3 0 0 7\n", r"t.off:4: face 0: vertex index 7 out of range 0..0"),
        ("OFF\n1 1 0\n0 0 0\n2 0 0\n", r"t.off:4: face 0: a face needs at least 3 vertices"),
        ("OFF\nx 1 0\n", r"t.off:2: vertex count"),
        ("OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", r"t.off:6: file ends after 1 of 2000000000 faces"),
        ("OFF\n1 0 0\n0 0 0\n3 0 0 0\n", r"t.off:4: unexpected data after the last"),
        ("\x00\x01\x02garbage", r"t.off:1: bad header"),
        ("", r"t.off: empty file"),
    ],
)
def test_mesh_off_errors_name_file_and_line(text: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Mesh.parse_off(text, "t.off")


def test_mesh_load_off_missing_file(tmp_path: Path) -> None:
    with pytest.raises(OSError, match="cannot open"):
        Mesh().load_off(str(tmp_path / "none.off"))


def test_mesh_normals_of_a_known_mesh_are_area_weighted() -> None:
    mesh = Mesh.parse_off(TETRA, "t.off")
    mesh.compute_normal()
    # The corner at the origin touches three unit right triangles facing -x, -y and -z with equal areas.
    assert mesh.normals[0] == pytest.approx(-np.ones(3) / np.sqrt(3))
    # Vertex 1 = (1, 0, 0): faces -z and -y (area 1/2) and the slanted face (normal (1,1,1)/sqrt3, area sqrt3/2).
    expected = np.array([0, 0, -0.5]) + np.array([0, -0.5, 0]) + np.ones(3) / 2
    assert mesh.normals[1] == pytest.approx(expected / np.linalg.norm(expected))


def test_mesh_auto_scale_and_fill_color() -> None:
    mesh = Mesh.from_arrays(np.array([[0.0, 0, 0], [4, 0, 0], [0, 2, 0]]), np.array([[0, 1, 2]], np.int32))
    mesh.auto_scale(1.2)
    assert mesh.vertices.min(axis=0) == pytest.approx([-0.6, -0.3, 0]) and np.ptp(mesh.vertices[:, 0]) == 1.2
    mesh.fill_color((255, 0, 0))
    assert mesh.colors.tolist() == [[255, 0, 0]] * 3
    with pytest.raises(ValueError, match="positive"):
        mesh.auto_scale(0.0)


def test_mesh_render_mesh_as_the_labs_main() -> None:
    mesh = Mesh.parse_off(TETRA, "t.off")
    mesh.compute_normal()
    mesh.fill_color((255, 0, 0))
    mesh.auto_scale(1.2)
    image = ImageDrawableZBuffer(100)
    image.fill((255, 255, 255))
    engine = RenderEngine(Camera.look_at((0.5, 0.7, -2.5), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)))
    engine.render_mesh(mesh, ShadingParameters(0.2, 0.9, 300, 50), LightParameters((0.0, -2.0, -10.0)), image)
    drawn = image.primitive_ids >= 0
    assert 500 < drawn.sum() < 5000 and set(np.unique(image.primitive_ids[drawn])) <= {0, 1, 2, 3}
    assert (image.pixels[drawn][:, 1] == image.pixels[drawn][:, 2]).all()  # red lit by white: g == b


def test_mesh_lab_main_scene_equals_the_class_by_class_main(tmp_path: Path) -> None:
    # The README's class-by-class main (a look-at camera at (0, 0, 2.2)) and `crosscheck render MESH.off`
    # (the lab's camera, the mesh turned 180 degrees about x and moved to z = 2.2) draw the same image.
    from crosscheck.renderers.cpu import render_scene
    from scenes.lab_main import lab_main_scene

    off = tmp_path / "tetra.off"
    off.write_text(TETRA)
    im = ImageDrawableZBuffer(120)
    im.fill((255, 255, 255))
    mesh = Mesh()
    mesh.load_off(str(off))
    mesh.compute_normal()
    mesh.fill_color((255, 0, 0))
    mesh.auto_scale(1.2)
    camera = Camera.look_at((0.0, 0.0, 2.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), fov_y=40.0, near=0.5, far=10.0)
    RenderEngine(camera).render_mesh(mesh, ShadingParameters(0.2, 0.9, 300, 50), LightParameters((0, -2, -10)), im)
    frame = render_scene(lab_main_scene(off, size=120))
    assert (im.primitive_ids >= 0).sum() > 1000
    assert np.abs(im.pixels.astype(int) - frame.color).max() <= 1  # the same model, rotations in double


def test_mesh_off_error_messages_stay_text_whatever_the_bytes() -> None:
    # Found by fuzzing: a token of non-UTF-8 bytes made the message itself undecodable.
    with pytest.raises(ValueError, match=r"t.off:3: z: expected a number, got '\\xd1\\xdf'"):
        Mesh.parse_off(b"OFF\n1 0 0\n0 0 \xd1\xdf\n", "t.off")
    with pytest.raises(ValueError, match=r"t.off:1: bad header: expected 'OFF'.*got '\\xff\\xfeOFF'"):
        Mesh.parse_off(b"\xff\xfeOFF\n", "t.off")
