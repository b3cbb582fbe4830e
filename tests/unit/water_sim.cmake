# WaterSurface simulation tests (included by tests/CMakeLists.txt): known answers of the CPU
# lattice-Boltzmann shallow-water solver core (lattice units), of its world-units layer, of the
# surface queries and of the rigid-body coupling.
target_sources(opal_unit_tests PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/water_coupling_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/water_sim_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/water_simulation_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/water_queries_test.cpp)
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES
    WaterSim WaterSimBoundaries WaterSimWaves WaterSimThreads WaterSimRefusal
    WaterSimulation WaterSimulationSubsteps WaterSimulationVolume WaterSimulationWaves
    WaterCoupling WaterCouplingShapes WaterCouplingDrag WaterCouplingEquilibrium WaterCouplingTwoWay
    WaterQueriesPoints WaterQueriesRays)
