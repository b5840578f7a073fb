scanplan_module(recon
  DEPS io geometry util
  LIBS CGAL::CGAL Boost::boost SQLite::SQLite3 nanoflann::nanoflann nlohmann_json::nlohmann_json
       OpenMP::OpenMP_CXX)
if(SCANPLAN_SANITIZE)
  # CGAL 5.5's segment traverser negates orientation entries it has not
  # computed yet (Triangulation_segment_traverser_3_impl.h:518, "safely done
  # because ... they will no longer be used"): a benign read of an
  # uninitialised enum that UBSan's enum check reports. Every other check
  # stays on for this file.
  set_source_files_properties(preview_mesher.cc PROPERTIES COMPILE_OPTIONS -fno-sanitize=enum)
endif()
