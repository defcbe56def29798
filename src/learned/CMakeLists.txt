# proprio::learned: the learned models in the stream and their model set.
proprio_library(learned learned.cpp model_set.cpp)
target_include_directories(proprio_learned SYSTEM PRIVATE ${PROPRIO_OPENCV_INCLUDE})
target_link_libraries(proprio_learned PUBLIC proprio_localization
  PRIVATE nlohmann_json::nlohmann_json ${PROPRIO_OPENCV_ML} ${PROPRIO_OPENCV_CORE})
