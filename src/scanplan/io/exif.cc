#include "scanplan/io/exif.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <exiv2/exiv2.hpp>
#include <mutex>
#include <string_view>

#include "scanplan/geometry/geodesy.h"
#include "scanplan/io/image_io.h"
#include "scanplan/util/log.h"

namespace scanplan {
namespace {

// Exiv2 prints warnings to stderr by default; send them to scanplan's log at
// debug level. XmpParser::initialize() must run once before threads parse XMP.
void RouteExiv2LogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::XmpParser::initialize();
    Exiv2::LogMsg::setHandler([](int /*level*/, const char* message) {
      std::string_view text(message);
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
      LogDebug("exiv2: {}", text);
    });
  });
}

std::optional<double> RationalAt(const Exiv2::Exifdatum& datum, long index) {
  if (datum.count() <= index) return std::nullopt;
  const Exiv2::Rational r = datum.toRational(index);
  if (r.second == 0) return std::nullopt;
  return static_cast<double>(r.first) / static_cast<double>(r.second);
}

const Exiv2::Exifdatum* Find(const Exiv2::ExifData& exif, const char* key) {
  auto it = exif.findKey(Exiv2::ExifKey(key));
  if (it == exif.end() || it->count() == 0) return nullptr;
  return &*it;
}

std::optional<double> FindRational(const Exiv2::ExifData& exif, const char* key) {
  const Exiv2::Exifdatum* datum = Find(exif, key);
  return datum ? RationalAt(*datum, 0) : std::nullopt;
}

std::optional<long> FindInteger(const Exiv2::ExifData& exif, const char* key) {
  const Exiv2::Exifdatum* datum = Find(exif, key);
  if (datum == nullptr) return std::nullopt;
  return datum->toLong(0);
}

std::string FindText(const Exiv2::ExifData& exif, const char* key) {
  const Exiv2::Exifdatum* datum = Find(exif, key);
  if (datum == nullptr) return "";
  std::string text = datum->toString();
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
  return text;
}

// Degrees from an EXIF GPS (degrees, minutes, seconds) triple, negated when
// `ref` is `negative_ref` ("S" or "W").
std::optional<double> FindGpsAngle(const Exiv2::ExifData& exif, const char* key,
                                   const char* ref_key, char negative_ref) {
  const Exiv2::Exifdatum* datum = Find(exif, key);
  if (datum == nullptr || datum->count() < 3) return std::nullopt;
  const std::optional<double> d = RationalAt(*datum, 0), m = RationalAt(*datum, 1),
                              s = RationalAt(*datum, 2);
  if (!d || !m || !s) return std::nullopt;
  double degrees = *d + *m / 60.0 + *s / 3600.0;
  const std::string ref = FindText(exif, ref_key);
  if (!ref.empty() && (ref[0] == negative_ref || ref[0] == negative_ref + ('a' - 'A'))) {
    degrees = -degrees;
  }
  return degrees;
}

// DJI writes XMP numbers with an explicit sign ("+39.80"), which from_chars
// rejects; it is locale-independent, unlike strtod.
std::optional<double> ParseNumber(std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || !std::isfinite(value)) return std::nullopt;
  return value;
}

void ReadDjiXmp(const Exiv2::XmpData& xmp, ExifData& out) {
  static constexpr std::string_view kPrefix = "Xmp.drone-dji.";
  const std::pair<std::string_view, std::optional<double> ExifData::*> fields[] = {
      {"GimbalPitchDegree", &ExifData::gimbal_pitch_deg},
      {"GimbalYawDegree", &ExifData::gimbal_yaw_deg},
      {"GimbalRollDegree", &ExifData::gimbal_roll_deg},
      {"FlightPitchDegree", &ExifData::flight_pitch_deg},
      {"FlightYawDegree", &ExifData::flight_yaw_deg},
      {"FlightRollDegree", &ExifData::flight_roll_deg},
      {"RelativeAltitude", &ExifData::relative_altitude_m},
      {"AbsoluteAltitude", &ExifData::absolute_altitude_m},
  };
  // Iterate instead of findKey: an XmpKey with an unregistered prefix throws.
  for (const Exiv2::Xmpdatum& datum : xmp) {
    const std::string key = datum.key();
    if (key.compare(0, kPrefix.size(), kPrefix) != 0) continue;
    const std::string_view name = std::string_view(key).substr(kPrefix.size());
    for (const auto& [field_name, member] : fields) {
      if (name == field_name) out.*member = ParseNumber(datum.toString());
    }
  }
}

}  // namespace

StatusOr<ExifData> ReadExif(const std::filesystem::path& path) {
  RETURN_IF_ERROR(CheckRegularFile(path, "image"));
  RouteExiv2LogOnce();
  const std::string name = path.string();
  ExifData out;
  try {
    auto image = Exiv2::ImageFactory::open(name);
    if (image.get() == nullptr) {
      return DataLossError(fmt::format("{}: Exiv2 cannot open the image", name));
    }
    image->readMetadata();
    const Exiv2::ExifData& exif = image->exifData();
    if (exif.empty()) return InvalidArgumentError(fmt::format("{}: has no EXIF data", name));

    out.make = FindText(exif, "Exif.Image.Make");
    out.model = FindText(exif, "Exif.Image.Model");
    out.datetime_original = FindText(exif, "Exif.Photo.DateTimeOriginal");
    std::optional<long> width = FindInteger(exif, "Exif.Photo.PixelXDimension");
    std::optional<long> height = FindInteger(exif, "Exif.Photo.PixelYDimension");
    if (!width || !height || *width <= 0 || *height <= 0) {
      width = FindInteger(exif, "Exif.Image.ImageWidth");
      height = FindInteger(exif, "Exif.Image.ImageLength");
    }
    if (!width || !height || *width <= 0 || *height <= 0) {
      width = image->pixelWidth();
      height = image->pixelHeight();
    }
    out.width_px = static_cast<int>(*width);
    out.height_px = static_cast<int>(*height);

    out.focal_length_mm = FindRational(exif, "Exif.Photo.FocalLength");
    if (const std::optional<long> f35 = FindInteger(exif, "Exif.Photo.FocalLengthIn35mmFilm");
        f35 && *f35 > 0) {
      out.focal_length_35mm_mm = static_cast<double>(*f35);
    }
    out.latitude_deg =
        FindGpsAngle(exif, "Exif.GPSInfo.GPSLatitude", "Exif.GPSInfo.GPSLatitudeRef", 'S');
    out.longitude_deg =
        FindGpsAngle(exif, "Exif.GPSInfo.GPSLongitude", "Exif.GPSInfo.GPSLongitudeRef", 'W');
    out.altitude_m = FindRational(exif, "Exif.GPSInfo.GPSAltitude");
    if (out.altitude_m && FindInteger(exif, "Exif.GPSInfo.GPSAltitudeRef").value_or(0) == 1) {
      out.altitude_m = -*out.altitude_m;
    }
    ReadDjiXmp(image->xmpData(), out);
  } catch (const std::exception& error) {
    return DataLossError(fmt::format("{}: cannot read metadata: {}", name, error.what()));
  }
  return out;
}

std::string_view HeightReferenceName(HeightReference reference) {
  return reference == HeightReference::kEllipsoid ? "ellipsoid" : "egm96";
}

StatusOr<HeightReference> ParseHeightReference(std::string_view text) {
  if (text == "ellipsoid") return HeightReference::kEllipsoid;
  if (text == "egm96") return HeightReference::kEgm96;
  return InvalidArgumentError(fmt::format(
      "unknown height reference \"{}\": \"ellipsoid\" (WGS84) or \"egm96\" (mean sea level)",
      text));
}

StatusOr<double> EllipsoidalGpsAltitudeM(const ExifData& exif,
                                         std::optional<HeightReference> reference,
                                         std::string_view source) {
  if (!exif.has_gps() || !exif.altitude_m) {
    return InvalidArgumentError(fmt::format(
        "{}: has no GPS position (latitude, longitude and altitude) in its EXIF", source));
  }
  if (!reference) reference = GpsAltitudeReferenceOf(exif);
  if (!reference) {
    return InvalidArgumentError(
        fmt::format("{}: a {} {} whose GPS altitude reference is not known here; say whether its "
                    "altitudes are above the WGS84 ellipsoid or mean sea level (--altitude-ref "
                    "ellipsoid|egm96)",
                    source, exif.make.empty() ? std::string("camera") : exif.make,
                    exif.model.empty() ? std::string("(no model)") : exif.model));
  }
  if (*reference == HeightReference::kEllipsoid) return *exif.altitude_m;
  return EllipsoidalFromAmslM(*exif.latitude_deg, *exif.longitude_deg, *exif.altitude_m);
}

std::optional<HeightReference> GpsAltitudeReferenceOf(const ExifData& exif) {
  if (exif.make != "DJI") return std::nullopt;
  for (const char* phantom3 : {"FC300S", "FC300X", "FC300C"}) {
    if (exif.model == phantom3) return HeightReference::kEllipsoid;
  }
  return HeightReference::kEgm96;
}

}  // namespace scanplan
