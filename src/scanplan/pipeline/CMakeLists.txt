scanplan_module(pipeline
  DEPS eval mission flight viewpoints analysis recon sim io geometry util
  LIBS nlohmann_json::nlohmann_json)
