# ParticleFX optics (included by tests/CMakeLists.txt): the CPU core against known answers of
# spherical billboards (ParticleOptics) and the C ABI with its argument checks
# (ParticleOpticsApi, which includes the CPU reference renderers of libopal_reference), both in
# the unit-test binary.
target_sources(opal_unit_tests PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/particle_optics_test.cpp
    ${CMAKE_CURRENT_LIST_DIR}/../capi/particle_optics_api_test.cpp)
target_link_libraries(opal_unit_tests PRIVATE opal_reference_for_internal)
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES ParticleOptics ParticleOpticsApi)
