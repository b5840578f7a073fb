#pragma once

// Report figures for the scan loop (issue 7): what was missed, at a glance.
//
//   - the ground truth coloured by coverage (ColorByCoverage), rendered with
//     the simulator's renderer from two or three viewpoints (FramingPose,
//     RenderFigureView) with a colour legend (CoverageLegend, DrawLegend);
//   - the flight paths per iteration over the rendered scene, from above
//     and obliquely (DrawPolylines, hidden behind the scene by its depth map);
//   - coverage against iteration (LineChart).
//
// Text comes from stb_easy_font (Debian's libstb-dev): a 7 px tall ASCII
// bitmap font given as axis-aligned quads, rasterised here at an integer
// scale. Characters outside printable ASCII (32-126) are drawn as '?'.
//
// Colours given to the 2D drawing functions (DrawText, DrawPolylines,
// LineChart, legends) are display RGB in [0, 1] (written as round(255 c));
// the materials ColorByCoverage makes are linear (the renderer's
// convention, sim/renderer.h), the display colour decoded with gamma 2.2,
// so a surface facing the light shows about its legend colour.
//
// Frames: 3D points are local ENU metres (z up), cameras COLMAP (x right,
// y down, z forward, cam_from_world). Images are RGB, top row first.
// Determinism: every function is single-threaded pure arithmetic apart from
// the renderer (itself thread-count independent), so the same inputs give
// byte-identical images. Thread safety: functions only read their inputs
// and write the image they are given.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "scanplan/eval/coverage.h"
#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/image.h"
#include "scanplan/geometry/mesh.h"
#include "scanplan/geometry/transform.h"
#include "scanplan/sim/renderer.h"
#include "scanplan/util/status.h"

namespace scanplan {

// ---------------------------------------------------------------------------
// Coverage colours

// Display RGB in [0, 1] of a label: covered green, seen (one view, or no
// pair with a triangulation baseline) yellow, unseen red, uncoverable grey.
Eigen::Vector3f CoverageLabelColor(CoverageLabel label);

// A copy of `mesh` for rendering coverage: textures, UVs and vertex colours
// dropped, four materials (index = the label's value: 0 "uncoverable",
// 1 "unseen", 2 "seen", 3 "covered"; base colour = CoverageLabelColor
// decoded to linear), and each triangle given the label most of its
// samples (coverage.samples[i].triangle) have. Ties go to the worse label,
// in CoverageLabel's order (uncoverable < unseen < seen < covered).
// A triangle without samples (smaller than the sample spacing) takes the
// label of the nearest sample to its centroid among the 8 nearest whose
// normal is within 60 degrees of the triangle's (so a thin wall's far side
// does not lend its colour); when none qualifies, or there are no samples
// at all, it is uncoverable (grey).
// Errors (INVALID_ARGUMENT): mesh.Validate()'s; "mesh has no triangles";
// labels and samples of different counts; a sample whose triangle index is
// outside the mesh ("sample 5: triangle 12 is not in the mesh (2
// triangles); hint: was the coverage computed on this mesh?").
StatusOr<TriangleMesh> ColorByCoverage(const TriangleMesh& mesh, const CoverageResult& coverage);

// ---------------------------------------------------------------------------
// Viewpoints

// A camera pose that frames `box` from the direction (azimuth, elevation)
// as seen from the box centre: azimuth degrees clockwise from north
// (0 = the camera is north of the box, looking south), elevation degrees
// above the horizon, in [-90, 90]. The camera looks at the box centre with
// its image x axis horizontal; the distance is the least at which all 8
// corners project (as a pinhole with the camera's focal lengths and
// principal point, distortion ignored) within `fill_fraction` of the
// half-width and half-height on each side of the principal point, and in
// front of the camera. So the centre projects to the principal point, and
// the box fills the image along its tighter axis.
// At |elevation| = 90 the azimuth is ignored and the image's top points
// north for 90 (straight down), south for -90 (straight up).
// A box of one point gives a camera 1 mm from it.
// Errors (INVALID_ARGUMENT): an empty or non-finite box; camera.Validate()'s;
// a non-finite azimuth; an elevation outside [-90, 90]; fill_fraction
// outside (0, 1].
StatusOr<Rigid3d> FramingPose(const Eigen::AlignedBox3d& box, const Camera& camera,
                              double azimuth_deg, double elevation_deg, double fill_fraction = 0.9);

// ---------------------------------------------------------------------------
// Drawing over rendered images

// A 3D polyline (a flight path) to draw over a rendered view.
struct Polyline3d {
  std::vector<Eigen::Vector3d> points;      // world (ENU) metres; one point draws a dot
  Eigen::Vector3f color{1.0f, 0.0f, 1.0f};  // display RGB in [0, 1]
  float width_px = 2.0f;                    // line width in pixels, > 0
};

struct DrawPolylinesOptions {
  // A line point is hidden when it is farther from the camera (z depth,
  // metres) than the depth map's value there by more than
  // depth_tolerance_fraction * depth + depth_tolerance_m: the tolerance
  // keeps lines lying on the surface visible. >= 0, finite.
  double depth_tolerance_fraction = 0.01;
  // Absolute part of that tolerance, metres. >= 0, finite.
  double depth_tolerance_m = 0.05;
  // Points nearer than this to the camera plane (z in the camera frame,
  // metres) are clipped away, as is everything behind the camera. > 0.
  double near_m = 0.01;

  // OK, or INVALID_ARGUMENT naming "DrawPolylinesOptions::field = value".
  Status Check() const;
};

// Draws `lines` over `image` (a render of the same camera and pose, RGB or
// RGBA; alpha is left as is) with anti-aliased round-capped strokes of
// width_px: a pixel's coverage is clamp(width/2 + 0.5 - d, 0, 1) for its
// centre's distance d to the projected line, taken as the maximum over one
// polyline (so joints are not drawn twice) and blended over the image.
// Segments are clipped to the near plane and to the camera's frustum
// (widened by the line width, so strokes that leave the image are drawn up
// to the border), then cut into pieces about one pixel long on screen so
// distorted camera models bend them as they project. Where `depth_m` (the
// renderer's z-depth map, width * height, 0 = nothing there: sky or the
// ground plane) says the scene is nearer (see DrawPolylinesOptions), the
// line is hidden. An empty `depth_m` hides nothing. Empty polylines are
// skipped. Later polylines draw over earlier ones.
// Errors (INVALID_ARGUMENT): options.Check()'s; camera.Validate()'s; a
// non-finite pose; an image that is not camera.width x camera.height with 3
// or 4 channels; a depth map of another size; a polyline with a non-finite
// point, colour or width <= 0 ("polyline 2: ..."). The image is unchanged on
// error.
Status DrawPolylines(const Camera& camera, const Rigid3d& cam_from_world,
                     std::span<const float> depth_m, std::span<const Polyline3d> lines,
                     Image& image, const DrawPolylinesOptions& options = {});

// Width and height in pixels of `text` drawn by DrawText at `scale`
// (stb_easy_font: 12 px per line at scale 1, glyphs ~6 px wide). Lines are
// separated by '\n'. Empty text is 0 x 0. scale >= 1 (CHECK).
Eigen::Vector2i TextSizePx(std::string_view text, int scale = 1);

// Draws `text` with its top-left corner at pixel (x_px, y_px), each font
// unit scale x scale pixels, opaque in `color` (display RGB, [0, 1]).
// `rotated` turns it 90 degrees counter-clockwise (reading upwards; the
// corner is then the bottom-left of the text). Clipped at the border.
// Image with 3 or 4 channels (CHECK; alpha set to 255 where drawn);
// scale >= 1 (CHECK).
void DrawText(std::string_view text, int x_px, int y_px, const Eigen::Vector3f& color, int scale,
              Image& image, bool rotated = false);

// One line of a legend: a colour swatch and its label.
struct LegendEntry {
  std::string label;
  Eigen::Vector3f color;  // display RGB in [0, 1]
};

// Draws a legend box (white, 85 % opaque, grey frame) with its top-left
// corner at (x_px, y_px): per entry a filled swatch and its label, at text
// `scale`. Returns the box's size in pixels (0 x 0 for no entries, nothing
// drawn). Clipped at the border. Image with 3 or 4 channels, scale >= 1
// (CHECK).
Eigen::Vector2i DrawLegend(std::span<const LegendEntry> entries, int x_px, int y_px, int scale,
                           Image& image);

// The legend of a coverage figure, worst first as in CoverageLabel's order,
// with the shares of the coverage samples (each stands for the same area):
//   "uncoverable 12.0 % of surface"   (of all samples)
//   "unseen 3.7 %", "seen once or no baseline 3.1 %", "covered 93.2 %"
//                                      (of the coverable samples; the last
//                                       is the headline covered_of_coverable)
// Percentages with one decimal; 0.0 when a denominator is 0.
std::vector<LegendEntry> CoverageLegend(const CoverageResult& coverage);

// ---------------------------------------------------------------------------
// Rendered figure views

struct FigureViewOptions {
  // Where the view looks from, seen from the box centre: azimuth degrees
  // clockwise from north, elevation above the horizon in [-90, 90]
  // (FramingPose). Default: from the south-east, 35 degrees up.
  double azimuth_deg = 135.0;
  double elevation_deg = 35.0;
  // Image size, pixels, each in [16, 8192].
  int width_px = 800;
  int height_px = 600;
  // Horizontal field of view of the pinhole camera, degrees, in (1, 170).
  double horizontal_fov_deg = 50.0;
  // Part of the half-image the framed box may fill (FramingPose), (0, 1].
  double fill_fraction = 0.9;
  // Caption drawn at the top-left (empty = none), and the legend below it.
  // Text scale, [1, 8].
  int text_scale = 2;
  // Polyline drawing (DrawPolylines).
  DrawPolylinesOptions lines;

  // OK, or INVALID_ARGUMENT naming "FigureViewOptions::field = value".
  Status Check() const;
};

// One figure: a pinhole camera (Camera::FromHorizontalFov) framing `box`
// from the options' direction, the renderer's image of its scene with depth,
// `lines` drawn over it (hidden behind the scene), `caption` at the
// top-left and `legend` below it. Use Renderer::Create(ColorByCoverage(...))
// for the coverage figures; the renderer's own options (shadows,
// supersampling) apply. Uses the renderer's OpenMP threads; the bytes do
// not depend on their number.
// Errors (INVALID_ARGUMENT): options.Check()'s; FramingPose's;
// DrawPolylines's (the polyline index named).
StatusOr<Image> RenderFigureView(const Renderer& renderer, const Eigen::AlignedBox3d& box,
                                 std::span<const Polyline3d> lines, std::string_view caption,
                                 std::span<const LegendEntry> legend,
                                 const FigureViewOptions& options = {});

// ---------------------------------------------------------------------------
// Charts

// One series of a line chart.
struct ChartSeries {
  std::string name;       // legend text; empty = not in the legend
  std::vector<double> x;  // e.g. iteration numbers; any order is drawn as given
  std::vector<double> y;  // same count as x; within [y_min, y_max]
  Eigen::Vector3f color{0.12f, 0.47f, 0.71f};  // display RGB in [0, 1]
};

struct LineChartOptions {
  std::string title;    // drawn centred at the top (scale 2); may be empty
  std::string x_label;  // below the x axis; may be empty
  std::string y_label;  // left of the y axis, reading upwards; may be empty
  // Image size, pixels: width in [200, 8192], height in [150, 8192].
  int width_px = 800;
  int height_px = 500;
  // The y axis range (a percentage by default); y_max > y_min, finite.
  double y_min = 0.0;
  double y_max = 100.0;

  // OK, or INVALID_ARGUMENT naming "LineChartOptions::field = value".
  Status Check() const;
};

// A line chart on white: plot frame, light grid, x ticks at a 1-2-5 step
// over the data's x range (integer steps of at least 1 when every x is an
// integer, as iterations are; a single x value is padded by 1 each side),
// y ticks at a 1-2-5 step over [y_min, y_max], each series as a 2 px line
// with round markers at its points, a legend at the top-right inside the
// plot, the title and axis labels. Tick labels print with the fewest
// decimals the step needs. Deterministic bytes (no threads, no time).
// Errors (INVALID_ARGUMENT): options.Check()'s; "no series"; a series with
// no points, x and y of different counts, a non-finite value, or a y outside
// [y_min, y_max] ("series 1 'covered': point 3: y = 120 is outside
// [0, 100]; hint: set LineChartOptions::y_max"); a non-finite colour.
StatusOr<Image> LineChart(std::span<const ChartSeries> series, const LineChartOptions& options);

}  // namespace scanplan
