# ParticleFX rendering (included by tests/CMakeLists.txt): bad input to every entry point of
# the RENDERING section on the null backend (ParticleRenderBadInput) and the renderer's sort
# (ParticleRenderSort), and the detail volume's CPU side (ParticleDetailVolume). The rendered
# images are checked by the conformance suite (tests/conformance/particle_*_tests.cpp).
target_sources(opal_unit_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../capi/particle_render_bad_input_test.cpp
                                       ${CMAKE_CURRENT_LIST_DIR}/particle_detail_volume_test.cpp)
opal_add_gtest_suites(opal_unit_tests LABELS unit capi sanitize SUITES ParticleRenderBadInput ParticleRenderSort
                      ParticleDetailVolume)

# The GL state contract for the renderer (ParticleRenderGlState), in the GL test binary of
# gl_tests.cmake (included before this file), on the host create_gl_host picks.
if(TARGET opal_gl_tests)
    target_sources(opal_gl_tests PRIVATE ${CMAKE_CURRENT_LIST_DIR}/particle_render_gl_state_test.cpp)
    opal_add_gtest_suites(opal_gl_tests LABELS unit gl gpu sanitize_gpu SUITES ParticleRenderGlState)
endif()
