# The library, in targets by dependency, so that a program links only what it uses. Each is one
# folder: src/<target>/ (its CMakeLists.txt and sources), include/proprio/<target>/ (its public
# headers), tests/<target>/ (its tests).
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
# a shared object, links it) with the public headers and src/ for the private ones ("core/model/urdf.h").
function(proprio_library name)
  add_library(proprio_${name} STATIC ${ARGN})
  add_library(proprio::${name} ALIAS proprio_${name})
  set_target_properties(proprio_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                   EXPORT_NAME ${name})
  target_include_directories(proprio_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(proprio_${name} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

foreach(target core localization learned pipeline sim train)
  add_subdirectory(${target})
endforeach()

add_library(proprio_all INTERFACE)
add_library(proprio::proprio ALIAS proprio_all)
set_target_properties(proprio_all PROPERTIES EXPORT_NAME proprio)
target_link_libraries(proprio_all INTERFACE proprio_core proprio_localization proprio_learned
                                            proprio_pipeline proprio_sim proprio_train)
set(PROPRIO_LIBRARIES proprio_core proprio_localization proprio_learned proprio_pipeline
    proprio_sim proprio_train proprio_all PARENT_SCOPE)
