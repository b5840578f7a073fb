scanplan_module(recon
  DEPS sim io geometry util
  LIBS CGAL::CGAL Boost::boost SQLite::SQLite3 nanoflann::nanoflann nlohmann_json::nlohmann_json
       OpenMP::OpenMP_CXX)
