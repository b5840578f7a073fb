scanplan_module(viewpoints
  DEPS clustering analysis io geometry util
  LIBS nanoflann::nanoflann OpenMP::OpenMP_CXX)
