"""The lab's own main (lab fig. 2) as a scene, so that any renderer can draw it:

    image_drawable_zbuffer im(500, 500); im.fill(color(255, 255, 255));
    shading_parameters sha(0.2, 0.9, 300, 50); light_parameters light(v3(0, -2, -10));
    mesh m; m.load_off("data/beetle4.off");
    m.compute_normal(); m.fill_color(color(255, 0, 0)); m.auto_scale(1.2);
    render_engine::render_mesh(m, sha, light, &im); im.export_ppm("my_pic.ppm");

The lab leaves the camera implicit; here it is the lab's camera (origin, x right, y down, looking along +z) with
a 40° vertical field of view, and the auto-scaled mesh is turned 180° about x (OFF meshes are y-up and face +z:
turned, they stand upright and face the camera) and placed 2.2 units in front of it.
"""

from __future__ import annotations

from pathlib import Path

from scenes.model import CameraSpec, Lighting, MeshInstance, Scene

LAB_MAIN_SIZE = 500
LAB_MAIN_LIGHTING = Lighting(ambient=0.2, diffuse=0.9, specular=300.0, exponent=50.0, light_position=(0.0, -2.0, -10.0))
LAB_MAIN_CAMERA = CameraSpec(fov_y=40.0, near=0.5, far=10.0)


def lab_main_scene(off_path: str | Path, size: int = LAB_MAIN_SIZE) -> Scene:
    """The scene the lab's main draws for one OFF file."""
    path = Path(off_path).resolve()
    if not path.is_file():
        raise FileNotFoundError(f"{off_path}: no such mesh file")
    mesh = MeshInstance(
        source=f"file:{off_path}",
        path=path,
        color=(255, 0, 0),
        auto_scale=1.2,
        rotate=(180.0, 0.0, 0.0),
        translate=(0.0, 0.0, 2.2),
    )
    return Scene(
        name=f"the lab's main: {path.name}",
        stage="mesh",
        size=(size, size),
        background=(255, 255, 255),
        description="The lab's main (fig. 2): red, shading_parameters(0.2, 0.9, 300, 50), light (0, -2, -10).",
        meshes=(mesh,),
        camera=LAB_MAIN_CAMERA,
        lighting=LAB_MAIN_LIGHTING,
    )
