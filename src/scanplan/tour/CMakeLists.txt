# Tours work on a cost matrix; they link only what they use.
scanplan_module(tour
  DEPS geometry util
  LIBS Boost::boost OpenMP::OpenMP_CXX)
