#pragma once

// The estimated time of any mission (survey, structure scan or views), with
// the flight-time model of flight/flight_time.h.
//
// Each flight is home -> waypoints -> home. The drone stops (from rest to
// rest) at home, at every waypoint with a hold (hold_s > 0: it hovers, then
// takes its photo if it captures) and at sharp turns inside the runs between
// those stops (FlightTimeModel::PolylineTime); a capture without a hold is
// taken on the fly (a survey's photos), costing no time of its own. Take-off
// and landing are added once per flight.

#include "scanplan/flight/flight_time.h"
#include "scanplan/io/mission.h"

namespace scanplan {

struct MissionTime {
  double total_s = 0.0;          // all flights, s
  double length_m = 0.0;         // all flights, home to home, m (Mission::PathLengthM)
  std::vector<double> flight_s;  // per flight, s
};

// The estimate above. The mission should be valid (Mission::Validate); a
// flight without waypoints is a take-off and a landing.
MissionTime EstimateMissionTime(const Mission& mission, const FlightTimeModel& model);

}  // namespace scanplan
