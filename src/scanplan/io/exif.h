#pragma once

// Camera and position metadata of a photo: EXIF (camera, focal length, GPS)
// and DJI's XMP block (gimbal and airframe angles, altitudes), read with
// Exiv2 0.27. Used to seed planning from an existing flight and to check
// COLMAP's poses against the drone's own.
//
// Thread-safe: ReadExif may run on many files at once (Exiv2's XMP parser is
// initialised once, and its warnings go to scanplan's log at debug level).

#include <filesystem>
#include <optional>
#include <string>

#include "scanplan/util/status.h"

namespace scanplan {

// One photo's metadata. Every optional is empty when the tag is absent or
// unreadable (a zero denominator, text that is not a number).
struct ExifData {
  std::string make;   // Exif.Image.Make, trailing spaces trimmed ("DJI"); "" when absent
  std::string model;  // Exif.Image.Model ("FC300S"); "" when absent
  // Image size in pixels: EXIF PixelXDimension/PixelYDimension, else
  // Image.ImageWidth/ImageLength, else the size of the image data itself.
  int width_px = 0, height_px = 0;
  std::optional<double> focal_length_mm;  // Exif.Photo.FocalLength (true focal length)
  std::optional<double>
      focal_length_35mm_mm;  // Exif.Photo.FocalLengthIn35mmFilm (0 = unknown -> empty)
  // WGS84 degrees from GPSLatitude/GPSLongitude (degrees, minutes, seconds)
  // with their Ref applied: south and west are negative.
  std::optional<double> latitude_deg, longitude_deg;
  // GPSAltitude in metres, negated when GPSAltitudeRef = 1 (below the
  // reference). EXIF says "above sea level" and DJI documents AMSL (EGM96),
  // but what a camera writes varies; scanplan does not convert it. The
  // Brighton Beach flight (Phantom 3, FC300S) writes ~198.3 m with
  // RelativeAltitude ~40 m, i.e. a take-off point at ~158 m: as EGM96 height
  // that would be 25 m below Lake Superior (183 m AMSL) on whose shore it
  // flew, whereas as a WGS84 ELLIPSOIDAL height it is 187 m AMSL (the EGM96
  // geoid there is -28.7 m, PROJ egm96_15). So treat this data's altitudes as
  // ellipsoidal (they match the ODM point cloud's z, 156-169 m, too).
  std::optional<double> altitude_m;
  // DJI XMP (drone-dji namespace) gimbal angles in degrees: pitch -90 =
  // looking straight down, yaw clockwise from true north, roll about the
  // optical axis.
  std::optional<double> gimbal_pitch_deg, gimbal_yaw_deg, gimbal_roll_deg;
  // DJI XMP airframe attitude in degrees (same conventions as the gimbal).
  std::optional<double> flight_yaw_deg, flight_pitch_deg, flight_roll_deg;
  std::optional<double> relative_altitude_m;  // DJI XMP RelativeAltitude: metres above take-off
  std::optional<double>
      absolute_altitude_m;        // DJI XMP AbsoluteAltitude (same reference as altitude_m)
  std::string datetime_original;  // Exif.Photo.DateTimeOriginal as stored, "YYYY:MM:DD HH:MM:SS"

  // True when both latitude and longitude are present.
  bool has_gps() const { return latitude_deg.has_value() && longitude_deg.has_value(); }
};

// Reads the EXIF and XMP metadata of the image at `path` (JPEG, TIFF, PNG,
// and the other formats Exiv2 knows).
// Errors: NOT_FOUND for a missing file; INVALID_ARGUMENT for a folder, and
// "<file>: has no EXIF data" for an image without EXIF (XMP alone does not
// count); DATA_LOSS when Exiv2 cannot parse the file (corrupt or not an image;
// Exiv2's reason is in the message).
StatusOr<ExifData> ReadExif(const std::filesystem::path& path);

}  // namespace scanplan
