scanplan_module(pipeline
  DEPS eval mission tour flight viewpoints clustering analysis recon sim io geometry util
  LIBS nlohmann_json::nlohmann_json)
