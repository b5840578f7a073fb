#include "scanplan/mission/mission_time.h"

namespace scanplan {

MissionTime EstimateMissionTime(const Mission& mission, const FlightTimeModel& model) {
  const FlightTimeModelOptions& o = model.options();
  MissionTime result;
  result.length_m = mission.PathLengthM();
  for (const Flight& flight : mission.flights) {
    double t = o.takeoff_time_s + o.landing_time_s;
    std::vector<Eigen::Vector3d> run = {mission.home_in_enu};
    for (const Waypoint& w : flight.waypoints) {
      run.push_back(w.position_in_enu);
      if (w.hold_s > 0.0) {
        t += model.PolylineTime(run) + w.hold_s + (w.capture ? o.photo_time_s : 0.0);
        run = {w.position_in_enu};
      }
    }
    run.push_back(mission.home_in_enu);
    t += model.PolylineTime(run);
    result.flight_s.push_back(t);
    result.total_s += t;
  }
  return result;
}

}  // namespace scanplan
