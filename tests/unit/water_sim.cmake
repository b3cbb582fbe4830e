# WaterSurface simulation tests (included by tests/CMakeLists.txt): known answers of the CPU
# lattice-Boltzmann shallow-water solver core (lattice units), of its world-units layer and of
# the surface queries.
target_sources(opal_unit_tests PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/water_sim_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/water_simulation_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/water_queries_test.cpp)
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES
    WaterSim WaterSimBoundaries WaterSimWaves WaterSimThreads WaterSimRefusal
    WaterSimulation WaterSimulationSubsteps WaterSimulationVolume WaterSimulationWaves
    WaterQueriesPoints WaterQueriesRays)
