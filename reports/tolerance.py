"""The default tolerance model of each stage, with the reason it is what it is."""

from __future__ import annotations

from crosscheck.knobs import RenderKnobs
from scenes.model import Scene, Tolerance

STAGE_DEFAULTS: dict[str, Tolerance] = {
    # The lab's alpha is ||p - a|| / ||b - a|| while GL interpolates by the projection of the pixel centre on the
    # segment: for a pixel up to 1/2 px off the segment at distance d they differ by <= 1/(8d) of the length,
    # under 1 LSB on the library's segments, plus 1 LSB when GL's float32 and our double round differently.
    # Bresenham and GL's diamond-exit rule choose different pixels near the ends and at rounding ties: those
    # pixels are classified endpoint/edge and excused.
    "lines": Tolerance("edge", 2, "lab alpha (distance ratio) vs GL's projected parameter, and rounding"),
    # One colour per triangle: wherever both sides cover a pixel with the same primitive the colour is exact.
    # The lab's Bresenham-edge scanline covers more than GL's pixel-centre rule: edge pixels are excused.
    "triangles": Tolerance("edge", 0, "flat colours are exact; Bresenham edges vs GL's pixel-centre rule"),
    # Direct barycentric weights are GL's noperspective weights at the same pixel centre; we evaluate in double,
    # GL in float32, so a value within float rounding of a .5 boundary may round either way: 1 LSB.
    "interpolation": Tolerance("edge", 1, "barycentric in double vs GL's float32 varyings: 1 LSB of rounding"),
    # The 3D stages snap projected vertices to the lab's integer pixels on both sides and interpolate colour in
    # screen space, so they inherit the 2D rules: Bresenham edges against GL's pixel-centre rule (edge pixels
    # excused), and 1 LSB where GL's float32 varyings and our double round a .5 boundary differently. The
    # vertex colour itself is computed in float32 by GLSL and in double here (another part in 10^7).
    "zbuffer": Tolerance("edge", 1, "Bresenham edges vs GL's pixel-centre rule; float32 vs double rounding"),
    "projection": Tolerance("edge", 1, "as zbuffer; GL's float32 transform may floor a vertex differently"),
    "shading": Tolerance("edge", 1, "Gouraud colours in GLSL float32 vs C++ double: 1 LSB of rounding"),
    "mesh": Tolerance("edge", 1, "as shading; many small triangles make most differences edge pixels"),
    # Each extreme decides its outcome in its description; where it is GL's, the 3D stages' model applies: edge
    # pixels excused (the lab's Bresenham edges), colours within 1 LSB, lines at 2 as for the lines stage.
    # Cartoon and posterize quantise the colour GL and we both round to the same integer (the vertex colours and
    # their interpolation as in the 3D stages, 1 LSB apart at most); the quantisation itself is integer arithmetic
    # on both sides. A band changes where the rounded colour crosses a band's threshold, so a 1-LSB difference
    # there moves a band border by a pixel: the band model (the edge model, band borders ±1 px excused).
    "programmable": Tolerance("band", 1, "integer quantisation of colours within 1 LSB: band borders ±1 px"),
    # GL_MODULATE of the texel by the interpolated colour: we modulate the lab's integer colour, GL its float
    # varying, 1/2 LSB apart before the final rounding; bilinear filtering adds llvmpipe's 8-bit weights and its
    # coordinate rounded to 1/256 texel (within 1 LSB of the exact weights): 2 LSB. Nearest texels where the
    # coordinate lies on a texel boundary (or, minified, where a pixel spans many texels) turn on float32 vs
    # double: the texel model excuses a texel one pixel off.
    "texture": Tolerance(
        "texel", 2, "modulate rounding, llvmpipe's 8-bit bilinear weights; nearest texels on a boundary either way"
    ),
    "extremes": Tolerance("edge", 2, "as the 3D stages; lines' alpha as the lines stage (the outcome: GL's)"),
}

# The oracle computes the lab's step on the lab's own pixels and alphas: nothing may differ.
ORACLE_TOLERANCE = Tolerance("exact", 0, "the numpy oracle of the lab's formula on the lab's pixels: identical")

# Depth: both sides interpolate the lab's view z in screen space between the same snapped vertices; GL does
# it in float32 (a varying, about 6e-8 relative per operation over a handful of operations) and we in double
# stored as float32 (3e-8). 1e-5 relative leaves room for the float32 transform of the vertex itself (measured
# on the library: at most 2.2e-6, on CGAL's ChineseDragon).
DEPTH_RELATIVE_TOLERANCE = 1e-5


# The half-space rasterizer (the gl-exact mode) reproduces llvmpipe's snapping, fill rule and clipping: every
# pixel shows the same primitive on both sides (but for depth ties within the depth tolerance, and for lines,
# which stay the lab's Bresenham segments). Colours: flat ones exact; interpolated ones computed in double
# from the same float positions as llvmpipe's float32 planes, so within 1 LSB of rounding.
HALFSPACE_DEFAULTS: dict[str, Tolerance] = {
    "triangles": Tolerance("coverage", 0, "gl-exact: llvmpipe's coverage pixel for pixel; flat colours exact"),
    # The CPU samples as llvmpipe does (8-bit fixed point) from its own coordinates, cast to float32: a texel or a
    # 1/256 weight step may still turn on their last bit (nearest texels on a boundary are excused), and the lit
    # modulate rounds the integer colour: 2 LSB.
    # Quantised bands: a 1-LSB colour difference still moves a band border (the band model, as in the lab mode).
    "programmable": Tolerance("band", 1, "gl-exact: colours within 1 LSB; band borders ±1 px"),
    "texture": Tolerance("coverage", 2, "gl-exact: llvmpipe's coverage and sampler; coordinates' last bit: 2 LSB"),
}
HALFSPACE_DEFAULT = Tolerance(
    "coverage", 1, "gl-exact: llvmpipe's coverage pixel for pixel; varyings in double vs float32 planes: 1 LSB"
)
# Depth under the half-space rasterizer: vertices are no longer on pixel centres, and llvmpipe evaluates the
# varying's plane a0 + x dadx + y dady in float32 from the window origin, which at x, y ~ 500 carries a few
# float32 ulps of the plane's terms: measured up to 1.1e-5 relative on the library's meshes.
HALFSPACE_DEPTH_TOLERANCE = 3e-5


def tolerance_for(scene: Scene, knobs: RenderKnobs | None = None) -> Tolerance:
    """The scene's own override, else its stage's default; under the half-space rasterizer with llvmpipe's 8
    subpixel bits every stage but lines takes the `coverage` model (keeping a scene's depth override)."""
    # Only llvmpipe's own fixed point (8 bits) can meet its coverage exactly; other bit depths are judged by the
    # stage's own model.
    if knobs is not None and knobs.raster == "halfspace" and knobs.subpixel_bits == 8 and scene.stage != "lines":
        base = HALFSPACE_DEFAULTS.get(scene.stage, HALFSPACE_DEFAULT)
        depth = scene.tolerance.depth if scene.tolerance is not None else None
        return Tolerance(base.model, base.lsb, base.reason, HALFSPACE_DEPTH_TOLERANCE if depth is None else depth)
    if scene.tolerance is not None:
        return scene.tolerance
    if scene.stage not in STAGE_DEFAULTS:
        raise ValueError(f"{scene.id}: no default tolerance for stage {scene.stage!r}; give [tolerance]")
    return STAGE_DEFAULTS[scene.stage]
