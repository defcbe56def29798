add_executable(proprio main.cpp commands.cpp)
target_link_libraries(proprio PRIVATE proprio::core CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(proprio PRIVATE -Wall -Wextra)
