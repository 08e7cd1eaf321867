add_executable(so3_tour so3_tour.cpp)
target_link_libraries(so3_tour PRIVATE liedyn::liedyn liedyn_warnings liedyn_sanitizers liedyn_check_options)
if(LIEDYN_BUILD_TESTS)
  add_test(NAME example_so3_tour COMMAND so3_tour)
endif()

add_executable(quad_flight quad_flight.cpp)
target_link_libraries(quad_flight PRIVATE liedyn::liedyn liedyn_warnings liedyn_sanitizers liedyn_check_options)
if(LIEDYN_BUILD_TESTS)
  add_test(NAME example_quad_flight COMMAND quad_flight ${CMAKE_CURRENT_BINARY_DIR})
  # into a directory that does not exist: an error and a non-zero exit, not "wrote ..."
  add_test(NAME example_quad_flight_missing_directory COMMAND quad_flight ${CMAKE_CURRENT_BINARY_DIR}/no/such/dir)
  set_tests_properties(example_quad_flight_missing_directory PROPERTIES
    PASS_REGULAR_EXPRESSION "quad_flight: FlightLog::writeCsvFile: cannot create a temporary file beside"
    FAIL_REGULAR_EXPRESSION "wrote ")
endif()

add_executable(satellite_wheel satellite_wheel.cpp)
# the registry includes the Boost.Odeint peers: liedyn::odeint
target_link_libraries(satellite_wheel PRIVATE liedyn::liedyn liedyn::odeint liedyn_warnings liedyn_sanitizers liedyn_check_options)
if(LIEDYN_BUILD_TESTS)
  add_test(NAME example_satellite_wheel COMMAND satellite_wheel)
endif()

# The examples of issue 9: each one file, each a test that fails (non-zero
# exit) when what it shows stops holding.
foreach(example so3_basics free_rigid_body heavy_top_lgvi quadcopter_square hover_lqr
                geometric_tracking_figure8 identify_from_log)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE liedyn::liedyn liedyn_warnings liedyn_sanitizers liedyn_check_options)
  if(LIEDYN_BUILD_TESTS)
    add_test(NAME example_${example} COMMAND ${example})
  endif()
endforeach()
