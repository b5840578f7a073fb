#include "scanplan/tour/tsplib.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>

#include "scanplan/util/check.h"
#include "scanplan/util/file_util.h"

namespace scanplan {
namespace {

// The text split into lines, with a cursor, so errors can name line numbers
// (1-based).
class Lines {
 public:
  explicit Lines(std::string_view text) {
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(start, end - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      lines_.push_back(line);
      start = end + 1;
    }
  }
  bool Done() const { return next_ >= lines_.size(); }
  // The next line; its 1-based number is line_number() afterwards.
  std::string_view Next() { return lines_[next_++]; }
  int line_number() const { return static_cast<int>(next_); }

 private:
  std::vector<std::string_view> lines_;
  size_t next_ = 0;
};

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) fields.push_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

std::optional<double> ToDouble(std::string_view text) {
  double value = 0;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long long> ToInteger(std::string_view text) {
  long long value = 0;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

Status Malformed(std::string_view file, int line, std::string_view what) {
  return DataLossError(fmt::format("{}:{}: {}", file, line, what));
}

StatusOr<std::string> ReadText(const std::filesystem::path& path) {
  return ReadTextFile(path, "TSPLIB");  // a FIFO or /dev/zero would block or never end
}

// "KEY : VALUE" / "KEY: VALUE" / "KEY :VALUE" / "KEY" -> (KEY, VALUE).
std::pair<std::string_view, std::string_view> SplitKey(std::string_view line) {
  line = Trim(line);
  const size_t colon = line.find(':');
  if (colon == std::string_view::npos) {
    const size_t space = line.find_first_of(" \t");
    if (space == std::string_view::npos) return {line, {}};
    return {Trim(line.substr(0, space)), Trim(line.substr(space))};
  }
  return {Trim(line.substr(0, colon)), Trim(line.substr(colon + 1))};
}

// TSPLIB's nint, (int)(x + 0.5), kept in double: no overflow for any x (the
// reader bounds coordinates so distances stay well inside int's range).
double Nint(double x) { return std::floor(x + 0.5); }

double GeoRadians(double ddd_mm) {
  constexpr double kPi = 3.141592;  // TSPLIB's value, not M_PI
  const double degrees = std::trunc(ddd_mm);
  const double minutes = ddd_mm - degrees;
  return kPi * (degrees + 5.0 * minutes / 3.0) / 180.0;
}

// Where each explicit weight goes, in file order, for a format.
enum class Triangle { kFull, kUpper, kLower, kUpperDiag, kLowerDiag };

std::optional<Triangle> ParseFormat(std::string_view format) {
  if (format == "FULL_MATRIX") return Triangle::kFull;
  if (format == "UPPER_ROW" || format == "LOWER_COL") return Triangle::kUpper;
  if (format == "LOWER_ROW" || format == "UPPER_COL") return Triangle::kLower;
  if (format == "UPPER_DIAG_ROW" || format == "LOWER_DIAG_COL") return Triangle::kUpperDiag;
  if (format == "LOWER_DIAG_ROW" || format == "UPPER_DIAG_COL") return Triangle::kLowerDiag;
  return std::nullopt;
}

// The (row, column) cells of a format in file order.
std::vector<std::pair<int, int>> Cells(Triangle triangle, int n) {
  std::vector<std::pair<int, int>> cells;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const bool take = triangle == Triangle::kFull || (triangle == Triangle::kUpper && j > i) ||
                        (triangle == Triangle::kLower && j < i) ||
                        (triangle == Triangle::kUpperDiag && j >= i) ||
                        (triangle == Triangle::kLowerDiag && j <= i);
      if (take) cells.emplace_back(i, j);
    }
  }
  return cells;
}

// Cells(triangle, n).size(), without building them.
size_t CellCount(Triangle triangle, int n) {
  const size_t m = static_cast<size_t>(n);
  switch (triangle) {
    case Triangle::kFull:
      return m * m;
    case Triangle::kUpper:
    case Triangle::kLower:
      return m * (m - 1) / 2;
    case Triangle::kUpperDiag:
    case Triangle::kLowerDiag:
      return m * (m + 1) / 2;
  }
  return 0;
}

// Reads `count` whitespace-separated numbers from the following lines.
Status ReadNumbers(Lines& lines, std::string_view file, std::string_view section, size_t count,
                   std::vector<double>& numbers, std::vector<int>& number_lines) {
  const int section_line = lines.line_number();
  while (numbers.size() < count) {
    if (lines.Done()) {
      return Malformed(file, lines.line_number(),
                       fmt::format("{} (line {}) ends after {} of its {} numbers; the file is "
                                   "truncated or DIMENSION is wrong",
                                   section, section_line, numbers.size(), count));
    }
    const std::string_view line = lines.Next();
    for (std::string_view field : Fields(line)) {
      const std::optional<double> value = ToDouble(field);
      if (!value) {
        return Malformed(
            file, lines.line_number(),
            fmt::format("'{}' in {} is not a number (expected {} numbers)", field, section, count));
      }
      if (numbers.size() == count) {
        return Malformed(
            file, lines.line_number(),
            fmt::format("{} has more than the {} numbers DIMENSION asks for", section, count));
      }
      numbers.push_back(*value);
      number_lines.push_back(lines.line_number());
    }
  }
  return OkStatus();
}

// The value of a DIMENSION line: an integer in 1..max.
StatusOr<int> ParseDimension(std::string_view value, std::string_view file, int line_number,
                             int max, std::string_view why) {
  const std::optional<long long> n = ToInteger(value);
  if (!n || *n < 1 || *n > max) {
    return Malformed(file, line_number,
                     fmt::format("DIMENSION '{}' is not an integer in 1..{}{}", value, max, why));
  }
  return static_cast<int>(*n);
}

}  // namespace

std::string_view TsplibEdgeWeightTypeName(TsplibEdgeWeightType type) {
  switch (type) {
    case TsplibEdgeWeightType::kEuc2d:
      return "EUC_2D";
    case TsplibEdgeWeightType::kCeil2d:
      return "CEIL_2D";
    case TsplibEdgeWeightType::kAtt:
      return "ATT";
    case TsplibEdgeWeightType::kGeo:
      return "GEO";
    case TsplibEdgeWeightType::kExplicit:
      return "EXPLICIT";
  }
  return "unknown";
}

double TsplibDistance(TsplibEdgeWeightType type, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
  const double dx = a.x() - b.x();
  const double dy = a.y() - b.y();
  switch (type) {
    case TsplibEdgeWeightType::kEuc2d:
      return Nint(std::sqrt(dx * dx + dy * dy));
    case TsplibEdgeWeightType::kCeil2d:
      return std::ceil(std::sqrt(dx * dx + dy * dy));
    case TsplibEdgeWeightType::kAtt: {
      const double r = std::sqrt((dx * dx + dy * dy) / 10.0);
      const double t = Nint(r);
      return t < r ? t + 1 : t;
    }
    case TsplibEdgeWeightType::kGeo: {
      constexpr double kRrr = 6378.388;
      const double lat_a = GeoRadians(a.x());
      const double lon_a = GeoRadians(a.y());
      const double lat_b = GeoRadians(b.x());
      const double lon_b = GeoRadians(b.y());
      const double q1 = std::cos(lon_a - lon_b);
      const double q2 = std::cos(lat_a - lat_b);
      const double q3 = std::cos(lat_a + lat_b);
      return std::trunc(kRrr * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
    }
    case TsplibEdgeWeightType::kExplicit:
      break;
  }
  SCANPLAN_CHECK(false) << "TsplibDistance on an EXPLICIT instance";
  return 0.0;
}

StatusOr<TsplibInstance> ParseTsplib(std::string_view text, std::string_view file) {
  TsplibInstance instance;
  Lines lines(text);
  int dimension = -1;
  std::optional<TsplibEdgeWeightType> type;
  std::optional<Triangle> format;
  std::vector<Eigen::Vector2d> coordinates;
  std::vector<double> weights;
  int weights_line = 0;
  bool have_type = false;
  const auto need_dimension = [&](std::string_view section) -> Status {
    if (dimension < 0) {
      return Malformed(file, lines.line_number(),
                       fmt::format("{} before DIMENSION; the specification part (DIMENSION, "
                                   "EDGE_WEIGHT_TYPE) must come first",
                                   section));
    }
    return OkStatus();
  };
  // Reads `dimension` lines "id x y" into `out` (1-based ids, each once).
  const auto read_coordinates = [&](std::string_view section,
                                    std::vector<Eigen::Vector2d>& out) -> Status {
    RETURN_IF_ERROR(need_dimension(section));
    out.assign(dimension, Eigen::Vector2d::Zero());
    std::vector<char> seen(dimension, 0);
    int read = 0;
    while (read < dimension) {
      if (lines.Done()) {
        return Malformed(file, lines.line_number(),
                         fmt::format("{} ends after {} of its {} nodes; the file is truncated or "
                                     "DIMENSION is wrong",
                                     section, read, dimension));
      }
      const std::string_view line = lines.Next();
      const std::vector<std::string_view> fields = Fields(line);
      if (fields.empty()) continue;
      if (fields.size() != 3) {
        return Malformed(file, lines.line_number(),
                         fmt::format("{} line '{}' has {} fields; expected 'id x y'", section,
                                     Trim(line), fields.size()));
      }
      const std::optional<long long> id = ToInteger(fields[0]);
      const std::optional<double> x = ToDouble(fields[1]);
      const std::optional<double> y = ToDouble(fields[2]);
      if (!id || !x || !y) {
        return Malformed(file, lines.line_number(),
                         fmt::format("{} line '{}' is not 'id x y' (an integer id and two "
                                     "numbers)",
                                     section, Trim(line)));
      }
      if (*id < 1 || *id > dimension) {
        return Malformed(file, lines.line_number(),
                         fmt::format("node id {} is outside 1..{} (DIMENSION)", *id, dimension));
      }
      if (!(std::abs(*x) <= kMaxTsplibCoordinate && std::abs(*y) <= kMaxTsplibCoordinate)) {
        return Malformed(file, lines.line_number(),
                         fmt::format("node {} has the coordinate ({}, {}); coordinates must be "
                                     "finite and within +-{:g} (distances are integers)",
                                     *id, fields[1], fields[2], kMaxTsplibCoordinate));
      }
      if (seen[*id - 1]) {
        return Malformed(file, lines.line_number(),
                         fmt::format("node id {} appears twice in {}", *id, section));
      }
      seen[*id - 1] = 1;
      out[*id - 1] = Eigen::Vector2d(*x, *y);
      ++read;
    }
    return OkStatus();
  };

  while (!lines.Done()) {
    const std::string_view line = lines.Next();
    if (Trim(line).empty()) continue;
    const auto [key, value] = SplitKey(line);
    const int line_number = lines.line_number();
    if (key == "EOF") break;
    if (key == "NAME") {
      instance.name = std::string(value);
    } else if (key == "COMMENT") {
      if (!instance.comment.empty()) instance.comment += "; ";
      instance.comment += std::string(value);
    } else if (key == "TYPE") {
      have_type = true;
      if (value != "TSP") {
        return InvalidArgumentError(fmt::format(
            "{}:{}: TYPE {} is not supported; only symmetric TSP instances (TYPE : TSP) are", file,
            line_number, value));
      }
    } else if (key == "DIMENSION") {
      ASSIGN_OR_RETURN(dimension, ParseDimension(value, file, line_number, kMaxTsplibDimension,
                                                 " (the cost matrix is dense: n^2 doubles)"));
    } else if (key == "EDGE_WEIGHT_TYPE") {
      if (value == "EUC_2D") {
        type = TsplibEdgeWeightType::kEuc2d;
      } else if (value == "CEIL_2D") {
        type = TsplibEdgeWeightType::kCeil2d;
      } else if (value == "ATT") {
        type = TsplibEdgeWeightType::kAtt;
      } else if (value == "GEO") {
        type = TsplibEdgeWeightType::kGeo;
      } else if (value == "EXPLICIT") {
        type = TsplibEdgeWeightType::kExplicit;
      } else {
        return InvalidArgumentError(
            fmt::format("{}:{}: EDGE_WEIGHT_TYPE {} is not supported; expected EUC_2D, CEIL_2D, "
                        "ATT, GEO or EXPLICIT",
                        file, line_number, value));
      }
    } else if (key == "EDGE_WEIGHT_FORMAT") {
      format = ParseFormat(value);
      if (!format) {
        return InvalidArgumentError(fmt::format(
            "{}:{}: EDGE_WEIGHT_FORMAT {} is not supported; expected FULL_MATRIX, UPPER_ROW, "
            "LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW or a column form of these",
            file, line_number, value));
      }
    } else if (key == "NODE_COORD_TYPE") {
      if (value != "TWOD_COORDS" && value != "NO_COORDS") {
        return InvalidArgumentError(
            fmt::format("{}:{}: NODE_COORD_TYPE {} is not supported; only TWOD_COORDS", file,
                        line_number, value));
      }
    } else if (key == "DISPLAY_DATA_TYPE") {
      // Drawing hints only.
    } else if (key == "NODE_COORD_SECTION") {
      RETURN_IF_ERROR(read_coordinates("NODE_COORD_SECTION", coordinates));
    } else if (key == "DISPLAY_DATA_SECTION") {
      std::vector<Eigen::Vector2d> ignored;
      RETURN_IF_ERROR(read_coordinates("DISPLAY_DATA_SECTION", ignored));
    } else if (key == "EDGE_WEIGHT_SECTION") {
      RETURN_IF_ERROR(need_dimension("EDGE_WEIGHT_SECTION"));
      if (!format) {
        return Malformed(file, line_number,
                         "EDGE_WEIGHT_SECTION without an EDGE_WEIGHT_FORMAT before it; add e.g. "
                         "'EDGE_WEIGHT_FORMAT : FULL_MATRIX'");
      }
      weights_line = line_number;
      std::vector<int> number_lines;
      RETURN_IF_ERROR(ReadNumbers(lines, file, "EDGE_WEIGHT_SECTION", CellCount(*format, dimension),
                                  weights, number_lines));
      for (size_t k = 0; k < weights.size(); ++k) {
        if (weights[k] < 0) {
          return InvalidArgumentError(
              fmt::format("{}:{}: edge weight {} is negative; TSP weights must be >= 0", file,
                          number_lines[k], weights[k]));
        }
        if (!(weights[k] <= kMaxTsplibWeight)) {
          return InvalidArgumentError(
              fmt::format("{}:{}: edge weight {} is not a number of at most {:g}", file,
                          number_lines[k], weights[k], kMaxTsplibWeight));
        }
      }
    } else {
      return Malformed(file, line_number,
                       fmt::format("unknown keyword '{}'; expected a TSPLIB TSP keyword (NAME, "
                                   "TYPE, DIMENSION, EDGE_WEIGHT_TYPE, ..., EOF)",
                                   key));
    }
  }

  const int end_line = lines.line_number();
  if (!have_type) {
    return Malformed(file, end_line, "no TYPE line; a TSP file says 'TYPE : TSP'");
  }
  if (dimension < 0) return Malformed(file, end_line, "no DIMENSION line");
  if (!type) return Malformed(file, end_line, "no EDGE_WEIGHT_TYPE line");
  instance.edge_weight_type = *type;
  const int n = dimension;
  instance.costs = CostMatrix::Zero(n, n);
  if (*type == TsplibEdgeWeightType::kExplicit) {
    if (weights_line == 0) {
      return Malformed(file, end_line, "EDGE_WEIGHT_TYPE EXPLICIT but no EDGE_WEIGHT_SECTION");
    }
    const std::vector<std::pair<int, int>> cells = Cells(*format, n);
    for (size_t k = 0; k < cells.size(); ++k) {
      const auto [i, j] = cells[k];
      if (i == j) continue;  // the diagonal is ignored
      if (*format == Triangle::kFull) {
        instance.costs(i, j) = weights[k];
      } else {
        instance.costs(i, j) = instance.costs(j, i) = weights[k];
      }
    }
    if (*format == Triangle::kFull) {
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
          if (instance.costs(i, j) != instance.costs(j, i)) {
            return InvalidArgumentError(fmt::format(
                "{}:{}: FULL_MATRIX is not symmetric: entry ({}, {}) = {} but ({}, {}) = {} "
                "(1-based node ids); TYPE TSP needs symmetric weights (ATSP is not supported)",
                file, weights_line, i + 1, j + 1, instance.costs(i, j), j + 1, i + 1,
                instance.costs(j, i)));
          }
        }
      }
    }
  } else {
    if (coordinates.empty()) {
      return Malformed(file, end_line,
                       fmt::format("EDGE_WEIGHT_TYPE {} but no NODE_COORD_SECTION",
                                   TsplibEdgeWeightTypeName(*type)));
    }
    instance.coordinates = std::move(coordinates);
    const TsplibEdgeWeightType t = *type;
    const std::vector<Eigen::Vector2d>& xy = instance.coordinates;
    CostMatrix& costs = instance.costs;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i != j) costs(i, j) = TsplibDistance(t, xy[std::min(i, j)], xy[std::max(i, j)]);
      }
    }
  }
  return instance;
}

StatusOr<TsplibInstance> ReadTsplib(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadText(path));
  return ParseTsplib(text, path.string());
}

StatusOr<std::vector<int>> ParseTsplibTour(std::string_view text, std::string_view file) {
  Lines lines(text);
  int dimension = -1;
  while (!lines.Done()) {
    const std::string_view line = lines.Next();
    if (Trim(line).empty()) continue;
    const auto [key, value] = SplitKey(line);
    const int line_number = lines.line_number();
    if (key == "EOF") break;
    if (key == "NAME" || key == "COMMENT") continue;
    if (key == "TYPE") {
      if (value != "TOUR") {
        return InvalidArgumentError(
            fmt::format("{}:{}: TYPE {} where a tour file (TYPE : TOUR) is expected", file,
                        line_number, value));
      }
    } else if (key == "DIMENSION") {
      ASSIGN_OR_RETURN(dimension, ParseDimension(value, file, line_number, 1000000, ""));
    } else if (key == "TOUR_SECTION") {
      // DIMENSION is optional in tour files (rd100.opt.tour has none): then
      // the ids must be 1..count, each once.
      const bool known_dimension = dimension >= 0;
      const long long max_id = known_dimension ? dimension : 1000000;
      std::vector<int> order;
      std::vector<char> seen(max_id, 0);
      while (true) {
        if (lines.Done()) {
          return Malformed(file, lines.line_number(),
                           "TOUR_SECTION does not end with -1; the file is truncated");
        }
        const std::string_view tour_line = lines.Next();
        for (std::string_view field : Fields(tour_line)) {
          const std::optional<long long> id = ToInteger(field);
          if (!id) {
            return Malformed(file, lines.line_number(),
                             fmt::format("'{}' in TOUR_SECTION is not an integer node id", field));
          }
          if (*id == -1) {
            if (!known_dimension) {
              for (size_t k = 0; k < order.size(); ++k) {
                if (!seen[k]) {
                  return Malformed(file, lines.line_number(),
                                   fmt::format("the tour of {} nodes (no DIMENSION) lacks node "
                                               "id {}",
                                               order.size(), k + 1));
                }
              }
              return order;
            }
            if (static_cast<int>(order.size()) != dimension) {
              return Malformed(file, lines.line_number(),
                               fmt::format("the tour has {} nodes but DIMENSION is {}",
                                           order.size(), dimension));
            }
            return order;
          }
          if (*id < 1 || *id > max_id) {
            return Malformed(file, lines.line_number(),
                             fmt::format("node id {} is outside 1..{} ({})", *id, max_id,
                                         known_dimension ? "DIMENSION" : "no DIMENSION given"));
          }
          if (seen[*id - 1]) {
            return Malformed(file, lines.line_number(),
                             fmt::format("node id {} appears twice in the tour", *id));
          }
          seen[*id - 1] = 1;
          order.push_back(static_cast<int>(*id - 1));
        }
      }
    } else {
      return Malformed(file, line_number,
                       fmt::format("unknown keyword '{}' in a tour file; expected NAME, TYPE, "
                                   "COMMENT, DIMENSION, TOUR_SECTION or EOF",
                                   key));
    }
  }
  return Malformed(file, lines.line_number(), "no TOUR_SECTION");
}

StatusOr<std::vector<int>> ReadTsplibTour(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadText(path));
  return ParseTsplibTour(text, path.string());
}

StatusOr<std::map<std::string, double>> ReadTsplibOptimalValues(const std::filesystem::path& path) {
  ASSIGN_OR_RETURN(const std::string text, ReadText(path));
  const std::string file = path.string();
  std::map<std::string, double> values;
  Lines lines(text);
  while (!lines.Done()) {
    const std::string_view line = Trim(lines.Next());
    if (line.empty() || line.front() == '#') continue;
    const std::vector<std::string_view> fields = Fields(line);
    const std::optional<double> length = fields.size() == 4 ? ToDouble(fields[3]) : std::nullopt;
    if (!length || *length < 0) {
      return Malformed(file, lines.line_number(),
                       fmt::format("'{}' is not 'name dimension edge_weight_type "
                                   "optimal_length'",
                                   line));
    }
    if (!values.emplace(std::string(fields[0]), *length).second) {
      return Malformed(file, lines.line_number(),
                       fmt::format("instance '{}' is listed twice", fields[0]));
    }
  }
  return values;
}

}  // namespace scanplan
