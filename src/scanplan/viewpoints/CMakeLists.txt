scanplan_module(viewpoints
  DEPS clustering analysis recon sim io geometry util
  LIBS nanoflann::nanoflann OpenMP::OpenMP_CXX)
