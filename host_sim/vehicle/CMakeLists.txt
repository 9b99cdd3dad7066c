# Vehicle description files (docs/vehicles.md): JSON <-> observer::VehicleDescription.
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
add_library(wheelload_vehicle STATIC src/vehicle_file.cpp)
add_library(wheelload::vehicle ALIAS wheelload_vehicle)
target_include_directories(wheelload_vehicle PUBLIC include)
target_link_libraries(wheelload_vehicle PUBLIC wheelload::observer PRIVATE wheelload_host_io nlohmann_json::nlohmann_json fmt::fmt)
wheelload_warnings(wheelload_vehicle)
