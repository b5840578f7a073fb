# Evaluation against ground truth needs only geometry and io (cameras,
# meshes, COLMAP models); it links nothing it does not use.
scanplan_module(eval
  DEPS io geometry util
  LIBS nanoflann::nanoflann OpenMP::OpenMP_CXX)
