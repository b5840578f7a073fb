# Flight planning needs only geometry (ray casting, closest points, KD-tree);
# free space from recon comes in as a predicate, so no higher module is linked.
scanplan_module(flight
  DEPS geometry util
  LIBS OpenMP::OpenMP_CXX)
