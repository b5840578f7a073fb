#pragma once

// Parsing of the CLI's structured option values, shared by the commands.
// Every error is INVALID_ARGUMENT whose message starts with the option
// ("--roi: vertex 2 '3,x' is not two numbers"), names the bad value and
// says what is expected. Numbers are plain decimal or scientific notation
// ("1.5", "-2e3"), must be finite, and may be surrounded by spaces.
// Indices in messages are 0-based, as in the library's messages.

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <utility>

#include "scanplan/geometry/camera.h"
#include "scanplan/geometry/geodesy.h"
#include "scanplan/geometry/polygon.h"
#include "scanplan/util/status.h"

namespace scanplan::cli {

// A finite number, the whole of `text` (after trimming spaces).
StatusOr<double> ParseNumber(std::string_view text, std::string_view option);

// "min,max" (two numbers, min <= max; e.g. a gimbal's pitch range in
// degrees).
StatusOr<std::pair<double, double>> ParseRange(std::string_view text, std::string_view option);
// "x,y,z" (three numbers, e.g. ENU metres for --home).
StatusOr<Eigen::Vector3d> ParseVector3(std::string_view text, std::string_view option);
// "LAT,LON,H_AMSL" (degrees, metres above mean sea level, EGM96), the one
// way every --origin is written, as the geodetic point of the ENU frames
// (ellipsoidal height: H + the geoid's undulation there). Errors name
// `option`: not three numbers, a latitude or longitude out of range, no
// EGM96 grid.
StatusOr<GeodeticPoint> ParseOriginAmsl(std::string_view text, std::string_view option);

// A region of interest in local ENU metres, validated with ValidateRoi:
//   "x1,y1;x2,y2;..."          vertices in order around the area
//   "rect:xmin,ymin,xmax,ymax" an axis-aligned rectangle (xmin < xmax, ymin < ymax)
//   "@FILE"                    a text file with one "x y" or "x,y" per line
//                              (blank lines and lines starting with '#' are
//                              skipped), or a GeoJSON Polygon in local metres
//                              (a file whose first character is '{'): a
//                              Polygon geometry, a Feature holding one, or a
//                              FeatureCollection of exactly one such Feature;
//                              holes are rejected.
// A last vertex equal to the first (a closed ring, as GeoJSON writes it) is
// dropped. Errors name the option, the vertex index or file:line, and the
// text that is wrong; NOT_FOUND for a missing file.
StatusOr<Polygon2d> ParseRoi(std::string_view text, std::string_view option);

// A camera, validated:
//   "MODEL,W,H,p1,p2,..."  a COLMAP model name and its parameters in
//                          COLMAP's order (camera.h), e.g.
//                          "PINHOLE,640,480,554.3,554.3,320,240"
//   a preset name          see CameraPresetNames()
// Presets (principal point at the image centre, square pixels, no
// distortion):
//   sim640   PINHOLE 640 x 480, 60 degrees horizontal FOV (fx = 554.26 px);
//            the simulator's default camera
//   sim1000  PINHOLE 1000 x 1000, 60 degrees horizontal FOV (fx = 866.03 px)
//   phantom3 DJI Phantom 3 (FC300S) in 16:9 mode, as in the Brighton Beach
//            photos (shared/data/drone/brighton_beach): 4000 x 2250,
//            f = 3.61 mm on a 6.17 mm wide sensor: fx = 3.61 / 6.17 x 4000
//            = 2340.36 px (from the photos' EXIF and the 1/2.3" sensor)
//   mavic3   DJI Mavic 3 Hasselblad L2D-20c main camera: 5280 x 3956,
//            f = 12.29 mm (the focal length its photos' EXIF give, 24 mm
//            equivalent) on a 4/3" sensor 17.3 mm wide (DJI's published
//            specifications): fx = 12.29 / 17.3 x 5280 = 3750.9 px.
//            Nominal values; calibrate for real work.
StatusOr<Camera> ParseCamera(std::string_view text, std::string_view option);

// Whether views at `gsd` (up to PlanViewsOptions' farthest distance
// factor, 1.2) keep `clearance_m` from the surface they look at:
// INVALID_ARGUMENT naming --gsd and --clearance and the finest GSD that
// does, otherwise OK.
Status CheckGsdKeepsClearance(const Camera& camera, double gsd_m_per_px, double clearance_m);
// "sim640, sim1000, phantom3, mavic3", for help texts.
std::string CameraPresetNames();

}  // namespace scanplan::cli
