scanplan_module(analysis
  DEPS geometry util
  LIBS CGAL::CGAL nanoflann::nanoflann OpenMP::OpenMP_CXX)
