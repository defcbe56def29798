# proprio::train: learning, fitting a calibration, evaluation against ground truth, the HTML report.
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
  eval/false_alarms.cpp
  eval/localization_eval.cpp
  eval/several_eval.cpp
  eval/stats.cpp
  eval/paper.cpp
  report/report.cpp
  report/events_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report/page.cpp)
target_include_directories(proprio_train SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
target_link_libraries(proprio_train PUBLIC proprio_pipeline proprio_sim
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json ${PROPRIO_OPENCV_ML} ${PROPRIO_OPENCV_CORE})
