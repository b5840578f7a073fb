scanplan_module(clustering
  DEPS analysis recon sim io geometry util
  LIBS nanoflann::nanoflann)
