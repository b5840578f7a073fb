scanplan_module(clustering
  DEPS geometry util
  LIBS nanoflann::nanoflann)
