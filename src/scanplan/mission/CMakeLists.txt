# Survey patterns need only io; flight planning from views (view_mission)
# uses the flight, tour and viewpoints modules.
scanplan_module(mission
  DEPS tour flight viewpoints io geometry util
  LIBS OpenMP::OpenMP_CXX)
