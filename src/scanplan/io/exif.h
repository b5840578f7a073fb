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
#include <string_view>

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
  // reference), as written: its reference (ellipsoid or mean sea level) is
  // the camera's (GpsAltitudeReferenceOf).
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

// The vertical datum of a GPS altitude.
enum class HeightReference {
  kEllipsoid,  // the WGS84 ellipsoid (what GPS receivers measure)
  kEgm96,      // mean sea level: the EGM96 geoid (what maps and flight apps call AMSL)
};
// "ellipsoid", "egm96".
std::string_view HeightReferenceName(HeightReference reference);
// The inverse of HeightReferenceName; INVALID_ARGUMENT naming the text.
StatusOr<HeightReference> ParseHeightReference(std::string_view text);

// The datum of a camera's EXIF GPSAltitude: DJI's documented AMSL (EGM96),
// except the Phantom 3 (models FC300S, FC300X, FC300C), which writes
// ellipsoidal heights (the evidence is in docs/experiments.md); nullopt for
// any other make, which the caller must name. EXIF itself says only "above
// sea level", so a guess would put heights off by the geoid (tens of m).
std::optional<HeightReference> GpsAltitudeReferenceOf(const ExifData& exif);
// The photo's GPS altitude as a WGS84 ellipsoidal height (the ENU frames'),
// metres: in `reference` when given, else in its camera's datum
// (GpsAltitudeReferenceOf), converted through EGM96 once. Errors
// (INVALID_ARGUMENT naming `source`): no GPS position or altitude; a camera
// whose datum is not known and no `reference`; GeoidUndulationM's.
StatusOr<double> EllipsoidalGpsAltitudeM(const ExifData& exif,
                                         std::optional<HeightReference> reference,
                                         std::string_view source);

// Reads the EXIF and XMP metadata of the image at `path` (JPEG, TIFF, PNG,
// and the other formats Exiv2 knows).
// Errors: NOT_FOUND for a missing file; INVALID_ARGUMENT for a folder, and
// "<file>: has no EXIF data" for an image without EXIF (XMP alone does not
// count); DATA_LOSS when Exiv2 cannot parse the file (corrupt or not an image;
// Exiv2's reason is in the message).
StatusOr<ExifData> ReadExif(const std::filesystem::path& path);

}  // namespace scanplan
