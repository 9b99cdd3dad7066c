# Road profiles for the plant simulator: ISO 8608 synthesis, CSV import, events, PSD check.
add_library(wheelload_road STATIC
  src/road_profile.cpp
  src/iso8608_synthesis.cpp
  src/profile_csv.cpp
  src/band_psd.cpp)
add_library(wheelload::road ALIAS wheelload_road)
target_include_directories(wheelload_road PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(wheelload_road PUBLIC cxx_std_17)
target_link_libraries(wheelload_road PRIVATE wheelload::host_common)
wheelload_warnings(wheelload_road)
