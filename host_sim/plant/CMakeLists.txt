add_library(wheelload_plant STATIC src/plant.cpp)
target_include_directories(wheelload_plant PUBLIC include)
target_link_libraries(wheelload_plant PUBLIC wheelload::observer)
wheelload_warnings(wheelload_plant)
