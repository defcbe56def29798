add_executable(example_stream_monitor stream_monitor.cpp)
target_link_libraries(example_stream_monitor PRIVATE proprio::core)
if(PROPRIO_BUILD_TESTS)
  # Examples run as tests so they cannot rot.
  add_test(NAME Example.StreamMonitor COMMAND example_stream_monitor)
endif()
