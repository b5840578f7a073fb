#pragma once

// Splits one tour of the views into flights that each fit the battery and
// start and end at home: the thesis's future work "maximal flight time"
// (section 2.4.4 / chapter 5), by Beasley's route-first, cluster-second
// split (J. E. Beasley, "Route first - cluster second methods for vehicle
// routing", Omega 11(4), 1983).
//
// Given the tour order v_1..v_m (views; home is node 0 and not in the
// order), a flight serving the contiguous run v_i..v_j takes
//   T(i, j) = t(0, v_i) + sum_{k=i..j} s(v_k) + sum_{k=i..j-1} t(v_k, v_{k+1}) + t(v_j, 0)
// where t is the travel time and s the service time (hover + photo). The
// split that minimises the total time sum T over its flights, each with
// T <= max_flight_time_s, is the shortest path from 0 to m in the DAG with
// an arc i-1 -> j of weight T(i, j) for every feasible run: O(m^2) arcs,
// fewer with the early break (the run's time without its return leg only
// grows with j, so once it exceeds the limit no longer run is feasible).
// Ties go to the split found first (shorter first flights).
//
// Views that no flight can serve alone (t(0, v) + s(v) + t(v, 0) >
// max_flight_time_s) are dropped from the order before splitting and
// reported in `unreachable_views`, never silently lost; every other view
// is in exactly one flight, in tour order.
//
// Times are seconds, any finite non-negative values (the matrix need not
// be symmetric or metric). A limit exactly equal to a flight's time is
// feasible (<=). An empty order gives no flights. Thread-safe: pure
// function.

#include <functional>
#include <vector>

#include "scanplan/tour/tsp.h"
#include "scanplan/util/status.h"

namespace scanplan {

struct BatterySplitOptions {
  // The longest one flight may take, seconds, finite and > 0: the battery's
  // flight time less the reserve the pilot keeps (20 minutes suits a
  // Phantom 4 / Mavic 3 class drone at about 70 % of its rated endurance).
  double max_flight_time_s = 1200.0;

  // INVALID_ARGUMENT naming the field, its value and the rule it breaks.
  Status Check() const;
};

// One flight: home -> views[0] -> ... -> views.back() -> home.
struct BatteryFlight {
  std::vector<int> views;  // node ids, a contiguous run of the (filtered) order
  double time_s = 0.0;     // T for this run, <= max_flight_time_s
};

struct BatterySplit {
  std::vector<BatteryFlight> flights;  // in tour order
  std::vector<int> unreachable_views;  // dropped views, in their order in the tour
  double total_time_s = 0.0;           // sum of the flights' time_s
};

// Travel time in seconds from node a to node b (node 0 is home); must be
// finite and >= 0 for every pair used.
using TravelTimeFunction = std::function<double(int from, int to)>;

// Splits `order` (view node ids, each once, none 0) by the travel times
// `travel_time_s` and per-node service times `service_time_s` (indexed by
// node id; entry 0, home, unused). INVALID_ARGUMENT for: options.Check();
// a view id < 1, >= service_time_s.size() or repeated (naming its index in
// the order); a negative or non-finite service time or travel time (naming
// the pair).
StatusOr<BatterySplit> SplitByBattery(const std::vector<int>& order,
                                      const TravelTimeFunction& travel_time_s,
                                      const std::vector<double>& service_time_s,
                                      const BatterySplitOptions& options = {});

// The same with a travel-time matrix (n x n, seconds, need not be
// symmetric); `service_time_s` must have n entries. INVALID_ARGUMENT also
// when the matrix is not square or the sizes differ.
StatusOr<BatterySplit> SplitByBattery(const std::vector<int>& order,
                                      const CostMatrix& travel_time_s,
                                      const std::vector<double>& service_time_s,
                                      const BatterySplitOptions& options = {});

}  // namespace scanplan
