# Install rules and package files for consumers of libopal (the runtime a shipped game links),
# libopal_bake (the bakers, for tools and build pipelines) and libopal_reference (the CPU
# reference renderers, for conformance tools and tests: opal-cts needs it).
#
#   <prefix>/<libdir>/libopal.so.<version>, libopal.so.<major> (the SONAME), libopal.so
#   <prefix>/<libdir>/libopal_bake.so.<version>, libopal_bake.so.<major>, libopal_bake.so
#   <prefix>/<libdir>/libopal_reference.so.<version>, libopal_reference.so.<major>, libopal_reference.so
#   <prefix>/<includedir>/opal/*.h
#   <prefix>/<libdir>/cmake/Opal/{OpalConfig,OpalConfigVersion,OpalTargets*}.cmake
#       find_package(Opal 0.2 REQUIRED) + target_link_libraries(app PRIVATE Opal::opal)
#       (a baking tool: Opal::bake; a test against the CPU references: Opal::reference; each
#       brings Opal::opal)
#   <prefix>/<libdir>/pkgconfig/opal.pc, opal-bake.pc, opal-reference.pc
#       cc app.c $(pkg-config --cflags --libs opal)        (or opal-bake, opal-reference)
#
# The package files are relocatable: they locate the prefix from their own position, so
# `cmake --install <build> --prefix <anywhere>` and unpacked archives work.
# opal_vulkan.h includes <vulkan/vulkan_core.h>: consumers that include it provide the Vulkan
# headers themselves (see OpalConfig.cmake.in); libopal itself needs neither GL nor Vulkan.
#
# Components: Opal_Runtime (the versioned library and its SONAME link) and Opal_Development
# (headers, the libopal.so link, CMake and pkg-config files), e.g. for split distro packages:
#   cmake --install <build> --component Opal_Runtime

include(CMakePackageConfigHelpers)

set(OPAL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/Opal"
    CACHE STRING "Where OpalConfig.cmake is installed, relative to the prefix")
set(OPAL_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig"
    CACHE STRING "Where opal.pc is installed, relative to the prefix")
mark_as_advanced(OPAL_INSTALL_CMAKEDIR OPAL_INSTALL_PKGCONFIGDIR)

install(TARGETS opal opal_bake opal_reference
    EXPORT OpalTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Opal_Runtime NAMELINK_COMPONENT Opal_Development
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Opal_Development
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Opal_Runtime)
# (The include directory reaches Opal::opal through the target's $<INSTALL_INTERFACE:...>.)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/opal
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    COMPONENT Opal_Development
    FILES_MATCHING PATTERN "*.h")

install(EXPORT OpalTargets
    NAMESPACE Opal::
    FILE OpalTargets.cmake
    DESTINATION ${OPAL_INSTALL_CMAKEDIR}
    COMPONENT Opal_Development)

configure_package_config_file(
    ${PROJECT_SOURCE_DIR}/cmake/OpalConfig.cmake.in
    ${PROJECT_BINARY_DIR}/cmake/OpalConfig.cmake
    INSTALL_DESTINATION ${OPAL_INSTALL_CMAKEDIR}
    PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(
    ${PROJECT_BINARY_DIR}/cmake/OpalConfigVersion.cmake
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/OpalConfig.cmake ${PROJECT_BINARY_DIR}/cmake/OpalConfigVersion.cmake
    DESTINATION ${OPAL_INSTALL_CMAKEDIR}
    COMPONENT Opal_Development)

# opal.pc: relative libdir/includedir are expressed from ${pcfiledir}, so the file stays valid
# wherever the prefix is moved; absolute ones are used as they are.
function(opal_pc_path out_var dir)
    if(IS_ABSOLUTE "${dir}")
        set(${out_var} "${dir}" PARENT_SCOPE)
    else()
        set(${out_var} "\${prefix}/${dir}" PARENT_SCOPE)
    endif()
endfunction()
if(IS_ABSOLUTE "${OPAL_INSTALL_PKGCONFIGDIR}")
    set(OPAL_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
    file(RELATIVE_PATH opal_pc_up "/prefix/${OPAL_INSTALL_PKGCONFIGDIR}" "/prefix")
    string(REGEX REPLACE "/$" "" opal_pc_up "${opal_pc_up}")
    set(OPAL_PC_PREFIX "\${pcfiledir}/${opal_pc_up}")
endif()
opal_pc_path(OPAL_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
opal_pc_path(OPAL_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/opal.pc.in ${PROJECT_BINARY_DIR}/cmake/opal.pc @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/opal-bake.pc.in ${PROJECT_BINARY_DIR}/cmake/opal-bake.pc @ONLY)
configure_file(${PROJECT_SOURCE_DIR}/cmake/opal-reference.pc.in ${PROJECT_BINARY_DIR}/cmake/opal-reference.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/opal.pc ${PROJECT_BINARY_DIR}/cmake/opal-bake.pc
              ${PROJECT_BINARY_DIR}/cmake/opal-reference.pc
    DESTINATION ${OPAL_INSTALL_PKGCONFIGDIR}
    COMPONENT Opal_Development)
