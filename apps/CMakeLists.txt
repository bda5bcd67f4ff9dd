# Every NAME.cpp here becomes the program pcl_live_cluster_NAME, linked to the
# library (and to the extra PCL components listed for it below).
file(GLOB PLC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${PLC_APP_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(pcl_live_cluster_${name} ${src})
  if(name STREQUAL "mcl")
    # The drop-in for mcl needs the graph stage only (see the top-level file).
    target_link_libraries(pcl_live_cluster_${name} PRIVATE pcl_live_cluster_graph)
  else()
    target_link_libraries(pcl_live_cluster_${name} PRIVATE pcl_live_cluster)
  endif()
  target_compile_options(pcl_live_cluster_${name} PRIVATE ${PLC_WARNINGS})
  # Installed under any prefix, the program finds the libraries next to it.
  set_target_properties(pcl_live_cluster_${name} PROPERTIES INSTALL_RPATH "${PLC_APP_INSTALL_RPATH}")
  install(TARGETS pcl_live_cluster_${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
