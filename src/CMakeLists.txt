# The library, in targets by dependency, so that a program links only what it uses:
#   proprio::core          model, dynamics, estimators, calibration (apply), detector, monitor,
#                          recordings, live input                 Eigen, MuJoCo, nlohmann-json
#   proprio::localization  the localizers and the event localizer  + NLopt
#   proprio::learned       the learned models in the stream         + OpenCV ml/core
#   proprio::pipeline      the streaming chain of them all (CollisionPipeline)
#   proprio::sim           the MuJoCo simulator, the synthetic sequence
#   proprio::train         learning, calibration fit, evaluation, the HTML report
#   proprio::proprio       all of them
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

# proprio_library(NAME SOURCES...): a static, position-independent library (the Python module,
# a shared object, links it) with the public headers and src/ for its private ones.
function(proprio_library name)
  add_library(proprio_${name} STATIC ${ARGN})
  add_library(proprio::${name} ALIAS proprio_${name})
  set_target_properties(proprio_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                   EXPORT_NAME ${name})
  target_include_directories(proprio_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(proprio_${name} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

proprio_library(core
  model/robot_model.cpp
  model/skeleton.cpp
  model/urdf.cpp
  dynamics/dynamics.cpp
  estimation/estimators.cpp
  estimation/sample.cpp
  detection/threshold_detector.cpp
  detection/adaptive_thresholds.cpp
  detection/monitor.cpp
  detection/model_fit.cpp
  detection/offline.cpp
  io/atomic_file.cpp
  io/recording.cpp
  io/csv.cpp
  io/events_json.cpp
  io/results.cpp
  io/validate.cpp
  calibration/calibration.cpp
  live/live_input.cpp
  reaction/reaction.cpp
  sim/geometry.cpp
  eval/paper.cpp
  util/parallel.cpp)
target_link_libraries(proprio_core PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
# Where the built-in models are: the source tree while it exists, else the install prefix's
# (PROPRIO_MODELS_DIR in the environment overrides both at run time).
include(GNUInstallDirs)
target_compile_definitions(proprio_core PRIVATE
  PROPRIO_SOURCE_MODELS_DIR="${PROPRIO_SOURCE_MODELS_DIR}"
  PROPRIO_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/proprio/models")

proprio_library(localization localization/paper_localizer.cpp localization/surface_search.cpp
                localization/surface_fit.cpp localization/surface_localizer.cpp localization/options.cpp
                localization/contact_tracker.cpp localization/several_contacts.cpp
                live/event_localizer.cpp)
target_link_libraries(proprio_localization PUBLIC proprio_core PRIVATE mujoco::mujoco ${PROPRIO_NLOPT})

proprio_library(learned learn/learned.cpp learn/model_set.cpp)
target_include_directories(proprio_learned SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
target_link_libraries(proprio_learned PUBLIC proprio_localization
  PRIVATE nlohmann_json::nlohmann_json ${PROPRIO_OPENCV_ML} ${PROPRIO_OPENCV_CORE})

proprio_library(pipeline pipeline/pipeline.cpp pipeline/analysis.cpp)
target_link_libraries(proprio_pipeline PUBLIC proprio_learned)

proprio_library(sim sim/planner.cpp sim/simulator.cpp sim/sim_scene.cpp sim/sim_loop.cpp
                sim/sim_episodes.cpp sim/sim_truth.cpp sim/options.cpp sim/randomize.cpp
                synthetic/synthetic.cpp)
target_link_libraries(proprio_sim PUBLIC proprio_core PRIVATE mujoco::mujoco)

# The report's page (HTML, CSS, script) compiled in as one string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/page.html PROPRIO_REPORT_PAGE)
configure_file(report/page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report/page.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS report/page.html)
proprio_library(train
  learn/training_data.cpp
  learn/learners.cpp
  learn/trainer.cpp
  learn/set_evaluation.cpp
  calibration/calibration_fit.cpp
  eval/detection_eval.cpp
  eval/localization_eval.cpp
  eval/several_eval.cpp
  eval/stats.cpp
  report/report.cpp
  report/events_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report/page.cpp)
target_include_directories(proprio_train SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
target_link_libraries(proprio_train PUBLIC proprio_pipeline proprio_sim
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json ${PROPRIO_OPENCV_ML} ${PROPRIO_OPENCV_CORE})

add_library(proprio_all INTERFACE)
add_library(proprio::proprio ALIAS proprio_all)
set_target_properties(proprio_all PROPERTIES EXPORT_NAME proprio)
target_link_libraries(proprio_all INTERFACE proprio_core proprio_localization proprio_learned
                                            proprio_pipeline proprio_sim proprio_train)
set(PROPRIO_LIBRARIES proprio_core proprio_localization proprio_learned proprio_pipeline
    proprio_sim proprio_train proprio_all PARENT_SCOPE)
