# Tours work on a cost matrix; they link only what they use.
scanplan_module(tour
  DEPS util
  LIBS Eigen3::Eigen Boost::boost OpenMP::OpenMP_CXX)
