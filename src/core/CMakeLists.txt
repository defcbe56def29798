# proprio::core: the robot model (kinematics, capsules, URDF), dynamics, the external-torque
# estimators, applying a calibration, the detectors and the monitor, recordings and their
# validation, live input, the reaction, the results object.
proprio_library(core
  model/robot_model.cpp
  model/skeleton.cpp
  model/urdf.cpp
  model/geometry.cpp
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
  io/results.cpp
  io/validate.cpp
  calibration/calibration.cpp
  live/live_input.cpp
  reaction/reaction.cpp
  util/parallel.cpp)
target_link_libraries(proprio_core PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
# Where the built-in models are: the source tree while it exists, else the install prefix's
# (PROPRIO_MODELS_DIR in the environment overrides both at run time).
include(GNUInstallDirs)
target_compile_definitions(proprio_core PRIVATE
  PROPRIO_SOURCE_MODELS_DIR="${PROPRIO_SOURCE_MODELS_DIR}"
  PROPRIO_INSTALL_MODELS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/proprio/models")
