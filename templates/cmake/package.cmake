# As a Zephyr module (generated/zephyr/module.yml): each library compiled with the kernel's
# flags (CPU, ABI, includes of zephyr_interface, without linking it: the export set stays
# Zephyr-free), without contraction into fused multiply-adds (what `make prove` proves), and
# built only when the application links it.
if(TARGET zephyr_interface)
  foreach(t ${TRACKSLIP_TARGETS})
    target_compile_options(${t} PRIVATE $<TARGET_PROPERTY:zephyr_interface,INTERFACE_COMPILE_OPTIONS> ${TRACKSLIP_FP_FLAGS})
    target_compile_definitions(${t} PRIVATE $<TARGET_PROPERTY:zephyr_interface,INTERFACE_COMPILE_DEFINITIONS>)
    target_include_directories(${t} PRIVATE $<TARGET_PROPERTY:zephyr_interface,INTERFACE_INCLUDE_DIRECTORIES>)
    set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL ON)
  endforeach()
endif()

install(TARGETS ${TRACKSLIP_TARGETS}
        EXPORT trackslipTargets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(EXPORT trackslipTargets NAMESPACE trackslip::
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/trackslip")
configure_package_config_file("${CMAKE_CURRENT_LIST_DIR}/trackslipConfig.cmake.in"
    "${CMAKE_CURRENT_BINARY_DIR}/trackslipConfig.cmake"
    INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/trackslip")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/trackslipConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/trackslipConfig.cmake"
        "${CMAKE_CURRENT_BINARY_DIR}/trackslipConfigVersion.cmake"
        "${CMAKE_CURRENT_LIST_DIR}/${TRACKSLIP_TOOLCHAIN_FILE}"
        DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/trackslip")
