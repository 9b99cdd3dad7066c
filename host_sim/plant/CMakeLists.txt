# The plants. plant.cpp: the legacy plants integrating the observer's model code (8dof, 10dof);
# truck_*.cpp: the truck plant, its own formulation, which includes nothing of the observer but
# the parameter set (tests/layering checks it); loaded_truck.cpp: the parameter arithmetic of a
# vehicle description and its payload (empty semitrailer plus payload) that feeds it numbers.
find_package(fmt REQUIRED)
add_library(wheelload_plant STATIC src/plant.cpp src/loaded_truck.cpp src/truck_description.cpp src/truck_plant.cpp src/yaw_plane.cpp)
target_include_directories(wheelload_plant PUBLIC include)
target_link_libraries(wheelload_plant PUBLIC wheelload::observer PRIVATE fmt::fmt)
wheelload_warnings(wheelload_plant)

# A mutant of the truck plant for the physics tests' own check: each mutation breaks one sign
# or one parameter, and the physics tests must fail on it (tests/CMakeLists.txt).
  foreach(m 1 2)
    add_library(wheelload_truck_plant_mutant${m} STATIC EXCLUDE_FROM_ALL src/plant.cpp src/loaded_truck.cpp src/truck_description.cpp src/truck_plant.cpp src/yaw_plane.cpp)
    target_include_directories(wheelload_truck_plant_mutant${m} PUBLIC include)
    target_link_libraries(wheelload_truck_plant_mutant${m} PUBLIC wheelload::observer PRIVATE fmt::fmt)
    target_compile_definitions(wheelload_truck_plant_mutant${m} PRIVATE WHEELLOAD_PLANT_MUTANT=${m})
  endforeach()
