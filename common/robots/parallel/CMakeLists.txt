# Seed 003's parallel mechanisms driven through a massless virtual serial chain (docs/models.md):
# the planar 3RRR-(RRR)v and the spatial Delta-4 (4-RUSR), each a parameter struct plus free
# functions (loop-closure residual, constraint matrix A(q), null-space basis S(q), the chain's
# inverted velocity propagation). Kinematics only: DDS-free, allocation-free on the hot path.
add_library(teleop_parallel three_rrr.cpp delta4.cpp)
target_include_directories(teleop_parallel PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(teleop_parallel PUBLIC teleop_core)
