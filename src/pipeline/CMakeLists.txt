# proprio::pipeline: the streaming chain of them all (CollisionPipeline) and a recording through it.
proprio_library(pipeline pipeline.cpp analysis.cpp)
target_link_libraries(proprio_pipeline PUBLIC proprio_learned)
