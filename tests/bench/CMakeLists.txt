# Benchmarks (Google Benchmark). They report ratios against a baseline measured in the same
# run; ctest only checks that they run (bench_smoke), never how fast.
find_package(benchmark REQUIRED)
add_executable(opal_frame_bench frame_bench.cpp)
target_link_libraries(opal_frame_bench PRIVATE opal_test_hosts opal_internal benchmark::benchmark)
target_compile_options(opal_frame_bench PRIVATE ${OPAL_WARNINGS})
add_test(NAME bench_smoke COMMAND opal_frame_bench --benchmark_min_time=0.01)
set_tests_properties(bench_smoke PROPERTIES LABELS "bench;gpu" PASS_REGULAR_EXPRESSION "ratio BM_VulkanTestSceneFrame")

add_executable(opal_prt_bench prt_bench.cpp)
target_link_libraries(opal_prt_bench PRIVATE opal_tool_support embree benchmark::benchmark)
target_compile_options(opal_prt_bench PRIVATE ${OPAL_WARNINGS})
add_test(NAME prt_bench_smoke COMMAND opal_prt_bench --benchmark_min_time=0.01
    --benchmark_filter=EquirectStreamRead|ShRotateRgb|RelightVertices|TransferStreamRead)
set_tests_properties(prt_bench_smoke PROPERTIES LABELS "bench" PASS_REGULAR_EXPRESSION "efficiency BM_RelightVertices")

# PrtLighting runtime frames (diffuse and CPCA glossy PRT of a ~100k-vertex mesh at 640x480)
# against the test-scene frame in the same run.
add_executable(opal_prt_runtime_bench prt_runtime_bench.cpp)
target_link_libraries(opal_prt_runtime_bench PRIVATE opal_test_hosts opal_internal benchmark::benchmark)
target_compile_options(opal_prt_runtime_bench PRIVATE ${OPAL_WARNINGS})
# The smoke run leaves out the glossy frames (seconds each on llvmpipe/lavapipe).
add_test(NAME bench_prt_runtime_smoke COMMAND opal_prt_runtime_bench --benchmark_min_time=0.01
    --benchmark_filter=TestScene|Diffuse)
set_tests_properties(bench_prt_runtime_smoke PROPERTIES LABELS "bench;gpu"
    PASS_REGULAR_EXPRESSION "ratio BM_VulkanPrtDiffuseRgbFrame")
include(particles_sim.cmake)

# ParticleFX rendering at 1280x720, >= 20x overdraw: full vs 1/2 and 1/4 resolution, spherical
# vs planar. No ctest: seconds a frame on llvmpipe/lavapipe.
add_executable(opal_particle_render_bench particle_render_bench.cpp)
target_link_libraries(opal_particle_render_bench PRIVATE opal_test_hosts opal_internal benchmark::benchmark)
target_compile_options(opal_particle_render_bench PRIVATE ${OPAL_WARNINGS})
