# Calibration against a weighbridge (docs/calibration.md): the fit, the weighbridge file and the
# standstill logs. Its own library, not part of wheelload_vehicle: it reads candump logs and
# decodes frames, which the vehicle-file loader (linked into every firmware-running tool) must
# not carry.
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
add_library(wheelload_calibration STATIC src/fit.cpp src/weighbridge.cpp)
target_include_directories(wheelload_calibration PUBLIC include)
target_link_libraries(wheelload_calibration PUBLIC wheelload::observer
  PRIVATE wheelload::protocol wheelload_hal_candump_log nlohmann_json::nlohmann_json fmt::fmt)
wheelload_warnings(wheelload_calibration)
