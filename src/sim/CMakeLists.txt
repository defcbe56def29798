# proprio::sim: the MuJoCo simulator, the paper preset and the synthetic sequence.
proprio_library(sim planner.cpp simulator.cpp sim_scene.cpp sim_loop.cpp sim_episodes.cpp
                sim_truth.cpp options.cpp randomize.cpp synthetic.cpp paper_preset.cpp)
target_link_libraries(proprio_sim PUBLIC proprio_core PRIVATE mujoco::mujoco)
