# proprio::localization: the paper's and the surface localizer, the event localizer, the contact
# tracker and several contacts, events as JSON, a recording's quiet noise.
proprio_library(localization paper_localizer.cpp surface_search.cpp surface_kernels.cpp
                tracker_kernels.cpp surface_fit.cpp
                surface_localizer.cpp options.cpp contact_tracker.cpp several_contacts.cpp
                event_localizer.cpp events_json.cpp quiet_noise.cpp)
target_link_libraries(proprio_localization PUBLIC proprio_core
  PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json ${PROPRIO_NLOPT})
# The kernels' branch-free expressions vectorize only where a square root sets no errno and a
# division may be computed in a lane whose result is not used (surface_kernels.cpp,
# tracker_kernels.cpp).
set_source_files_properties(surface_kernels.cpp tracker_kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
