#include "scanplan/tour/battery_split.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace scanplan {
namespace {

Status CheckTime(double t, int from, int to) {
  if (!std::isfinite(t) || t < 0) {
    return InvalidArgumentError(fmt::format(
        "travel time from node {} to node {} is {} s; travel times must be finite and >= 0", from,
        to, t));
  }
  return OkStatus();
}

}  // namespace

Status BatterySplitOptions::Check() const {
  if (!std::isfinite(max_flight_time_s) || max_flight_time_s <= 0) {
    return InvalidArgumentError(
        fmt::format("BatterySplitOptions::max_flight_time_s = {} must be finite and > 0 (seconds)",
                    max_flight_time_s));
  }
  return OkStatus();
}

StatusOr<BatterySplit> SplitByBattery(const std::vector<int>& order,
                                      const TravelTimeFunction& travel_time_s,
                                      const std::vector<double>& service_time_s,
                                      const BatterySplitOptions& options) {
  RETURN_IF_ERROR(options.Check());
  const int n = static_cast<int>(service_time_s.size());
  std::vector<char> seen(n, 0);
  for (size_t k = 0; k < order.size(); ++k) {
    const int v = order[k];
    if (v < 1 || v >= n) {
      return InvalidArgumentError(fmt::format(
          "order[{}] = {} is not a view id: ids are 1..{} (node 0 is home and is not listed)", k, v,
          n - 1));
    }
    if (seen[v]) {
      return InvalidArgumentError(
          fmt::format("order[{}] = {} repeats a view; each view appears once", k, v));
    }
    seen[v] = 1;
    if (!std::isfinite(service_time_s[v]) || service_time_s[v] < 0) {
      return InvalidArgumentError(fmt::format(
          "service_time_s[{}] = {} must be finite and >= 0 (seconds)", v, service_time_s[v]));
    }
  }
  const double limit = options.max_flight_time_s;
  const auto t = [&](int a, int b) -> StatusOr<double> {
    const double time = travel_time_s(a, b);
    RETURN_IF_ERROR(CheckTime(time, a, b));
    return time;
  };

  // Drop the views no single flight can serve.
  BatterySplit split;
  std::vector<int> views;
  std::vector<double> out_s;   // home -> v
  std::vector<double> back_s;  // v -> home
  for (const int v : order) {
    ASSIGN_OR_RETURN(const double out, t(0, v));
    ASSIGN_OR_RETURN(const double back, t(v, 0));
    if (out + service_time_s[v] + back > limit) {
      split.unreachable_views.push_back(v);
    } else {
      views.push_back(v);
      out_s.push_back(out);
      back_s.push_back(back);
    }
  }
  const int m = static_cast<int>(views.size());
  std::vector<double> between_s(m > 0 ? m - 1 : 0);  // views[k] -> views[k + 1]
  for (int k = 0; k + 1 < m; ++k) {
    ASSIGN_OR_RETURN(between_s[k], t(views[k], views[k + 1]));
  }

  // Shortest path on the split DAG: best[j] = least total time serving the
  // first j views; a flight serving views[i..j-1] is the arc i -> j.
  std::vector<double> best(m + 1, std::numeric_limits<double>::infinity());
  std::vector<int> from(m + 1, -1);
  best[0] = 0.0;
  for (int i = 0; i < m; ++i) {
    double open_s = out_s[i];  // home -> views[i] ... -> views[j], with service, no return
    for (int j = i; j < m; ++j) {
      if (j > i) open_s += between_s[j - 1];
      open_s += service_time_s[views[j]];
      if (open_s > limit) break;  // only grows with j
      const double flight_s = open_s + back_s[j];
      if (flight_s <= limit && best[i] + flight_s < best[j + 1]) {
        best[j + 1] = best[i] + flight_s;
        from[j + 1] = i;
      }
    }
  }
  // Every view alone fits, so best[m] is finite.
  std::vector<std::pair<int, int>> runs;
  for (int j = m; j > 0; j = from[j]) runs.emplace_back(from[j], j);
  for (auto it = runs.rbegin(); it != runs.rend(); ++it) {
    BatteryFlight flight{
        .views = std::vector<int>(views.begin() + it->first, views.begin() + it->second)};
    // Summed in the same order as above, so time <= limit holds exactly.
    double time = out_s[it->first];
    for (int k = it->first; k < it->second; ++k) {
      if (k > it->first) time += between_s[k - 1];
      time += service_time_s[views[k]];
    }
    time += back_s[it->second - 1];
    flight.time_s = time;
    split.total_time_s += time;
    split.flights.push_back(std::move(flight));
  }
  return split;
}

StatusOr<BatterySplit> SplitByBattery(const std::vector<int>& order,
                                      const CostMatrix& travel_time_s,
                                      const std::vector<double>& service_time_s,
                                      const BatterySplitOptions& options) {
  if (travel_time_s.rows() != travel_time_s.cols() ||
      travel_time_s.rows() != static_cast<Eigen::Index>(service_time_s.size())) {
    return InvalidArgumentError(fmt::format(
        "travel-time matrix is {} x {} and service_time_s has {} entries; both must cover the "
        "same n nodes (n x n and n, node 0 = home)",
        travel_time_s.rows(), travel_time_s.cols(), service_time_s.size()));
  }
  return SplitByBattery(
      order, [&](int a, int b) { return travel_time_s(a, b); }, service_time_s, options);
}

}  // namespace scanplan
