scanplan_module(analysis
  DEPS recon sim io geometry util
  LIBS CGAL::CGAL nanoflann::nanoflann OpenMP::OpenMP_CXX)
