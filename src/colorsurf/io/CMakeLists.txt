colorsurf_add_library(io
  SOURCES io.cpp file.cpp asc.cpp ply.cpp ptx.cpp pcd.cpp camera_json.cpp pose.cpp obj.cpp stl.cpp off.cpp
          vrml.cpp gltf.cpp iges.cpp dxf.cpp image.cpp
  DEPS colorsurf::core nlohmann_json::nlohmann_json PkgConfig::STB)
