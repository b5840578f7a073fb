scanplan_module(geometry
  DEPS util
  LIBS Eigen3::Eigen embree TBB::tbb scanplan_geographiclib PROJ::proj nanoflann::nanoflann
       OpenMP::OpenMP_CXX)
