# Evaluation against ground truth uses geometry and io (cameras, meshes,
# COLMAP models); its report figures render the ground truth with sim's
# renderer (figures.h). It links nothing it does not use.
scanplan_module(eval
  DEPS sim io geometry util
  LIBS nanoflann::nanoflann OpenMP::OpenMP_CXX)
