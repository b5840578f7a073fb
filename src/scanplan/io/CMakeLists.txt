scanplan_module(io
  DEPS geometry util
  LIBS assimp::assimp exiv2lib nlohmann_json::nlohmann_json PkgConfig::MINIZIP)
