# Command-line tests: the tools as a user runs them.
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
foreach(case outputs ecu-outputs unknown-field wrong-type out-of-range bad-class bad-enum bad-json bad-speed-profile
        missing-road-file bad-road-file absurd-road-elevation nothing-scored unknown-scenario bad-option keeps-old-results
        numbers version exit-codes scenario-is-folder firmware-limit-field rollover-setting rerun-from-elsewhere old-scenario-json
        never-estimated streams-timeseries summary-names settling-time)
  add_test(NAME cli_sim_${case} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim_cli.sh $<TARGET_FILE:wheelload-sim> ${case})
  set_tests_properties(cli_sim_${case} PROPERTIES LABELS cli TIMEOUT 120)
endforeach()
# wheelload-ecu's command line (no CAN interface needed).
if(TARGET wheelload-ecu)
  add_test(NAME cli_ecu_options COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_cli.sh $<TARGET_FILE:wheelload-ecu>)
  set_tests_properties(cli_ecu_options PROPERTIES LABELS cli TIMEOUT 60)
endif()
# The streaming test measures peak RSS, which means nothing under ASan's shadow memory.
if(WHEELLOAD_SANITIZE)
  set_tests_properties(cli_sim_streams-timeseries PROPERTIES ENVIRONMENT WHEELLOAD_SANITIZED=1)
endif()
# wheelload-vehicle: vehicle files and the MCU's calibration record (docs/vehicles.md).
if(TARGET wheelload-vehicle)
  foreach(case crc-is-zlibs mcu-record-current check bad-file)
    add_test(NAME cli_vehicle_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_cli.sh $<TARGET_FILE:wheelload-vehicle> ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(cli_vehicle_${case} PROPERTIES LABELS cli TIMEOUT 60)
  endforeach()
endif()
if(TARGET wheelload-sim AND TARGET wheelload-replay)
  set(ecu_exe /nonexistent)
  if(TARGET wheelload-ecu)
    set(ecu_exe $<TARGET_FILE:wheelload-ecu>)
  endif()
  add_test(NAME cli_vehicle_option
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_option_cli.sh $<TARGET_FILE:wheelload-sim>
                   $<TARGET_FILE:wheelload-replay> ${ecu_exe} ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_vehicle_option PROPERTIES LABELS cli TIMEOUT 120)
endif()
# wheelload-calibrate against the plant's standstill logs (docs/calibration.md).
if(TARGET wheelload-sim AND TARGET wheelload-calibrate)
  foreach(case fit errors)
    add_test(NAME cli_calibrate_${case}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_cli.sh $<TARGET_FILE:wheelload-sim>
                     $<TARGET_FILE:wheelload-calibrate> ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(cli_calibrate_${case} PROPERTIES LABELS cli TIMEOUT 300)
  endforeach()
endif()
