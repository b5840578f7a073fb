scanplan_module(analysis
  DEPS recon sim io geometry util
  LIBS nanoflann::nanoflann OpenMP::OpenMP_CXX)
