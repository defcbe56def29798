# The report's page (HTML, CSS, script) compiled in as one string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/page.html PROPRIO_REPORT_PAGE)
configure_file(report/page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report/page.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS report/page.html)

add_library(proprio_core
  model/robot_model.cpp
  model/skeleton.cpp
  dynamics/dynamics.cpp
  estimation/estimators.cpp
  estimation/sample.cpp
  detection/threshold_detector.cpp
  detection/adaptive_thresholds.cpp
  detection/monitor.cpp
  detection/offline.cpp
  io/atomic_file.cpp
  io/recording.cpp
  io/csv.cpp
  io/events_json.cpp
  io/validate.cpp
  eval/detection_eval.cpp
  eval/localization_eval.cpp
  eval/stats.cpp
  eval/paper.cpp
  synthetic/synthetic.cpp
  sim/geometry.cpp
  sim/planner.cpp
  sim/simulator.cpp
  sim/randomize.cpp
  localization/localization.cpp
  learn/detection_learning.cpp
  live/live_input.cpp
  live/event_localizer.cpp
  learn/learned.cpp
  calibration/calibration.cpp
  report/report.cpp
  report/events_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report/page.cpp
)
add_library(proprio::core ALIAS proprio_core)
# Position-independent: the Python module (a shared object) links it.
set_target_properties(proprio_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(proprio_core
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# NLopt: nlopt.hpp (libnlopt-cxx-dev) is a header over the C library; DIRECT-L and BOBYQA are C.
if(TARGET NLopt::nlopt_cxx)
  set(PROPRIO_NLOPT NLopt::nlopt_cxx)
else()
  set(PROPRIO_NLOPT NLopt::nlopt)
endif()
# OpenCV ml + core (libopencv-ml-dev ships no CMake package of its own).
find_path(PROPRIO_OPENCV_INCLUDE opencv2/ml.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(PROPRIO_OPENCV_ML opencv_ml REQUIRED)
find_library(PROPRIO_OPENCV_CORE opencv_core REQUIRED)
target_include_directories(proprio_core SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
target_link_libraries(proprio_core PRIVATE ${PROPRIO_OPENCV_ML} ${PROPRIO_OPENCV_CORE})
target_link_libraries(proprio_core PUBLIC Eigen3::Eigen
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json ${PROPRIO_NLOPT})
target_compile_definitions(proprio_core PRIVATE PROPRIO_SOURCE_MODELS_DIR="${PROPRIO_SOURCE_MODELS_DIR}")
target_compile_options(proprio_core PRIVATE -Wall -Wextra -Wpedantic)
