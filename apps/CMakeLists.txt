# Every NAME.cpp here becomes the program pcl_live_cluster_NAME, linked to the
# library (and to the extra PCL components listed for it below).
file(GLOB PLC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# mcl_mpi.cpp is the optional MPI program, below.
list(REMOVE_ITEM PLC_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mcl_mpi.cpp)
foreach(src ${PLC_APP_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(pcl_live_cluster_${name} ${src})
  if(name STREQUAL "mcl")
    # The drop-in for mcl needs the graph stage only (see the top-level file).
    target_link_libraries(pcl_live_cluster_${name} PRIVATE pcl_live_cluster_graph)
  else()
    target_link_libraries(pcl_live_cluster_${name} PRIVATE pcl_live_cluster)
  endif()
  if(name STREQUAL "live")
    # The live overlay's window (cv::imshow).
    find_package(OpenCV 4 REQUIRED COMPONENTS highgui)
    target_link_libraries(pcl_live_cluster_${name} PRIVATE opencv_highgui)
  endif()
  target_compile_options(pcl_live_cluster_${name} PRIVATE ${PLC_WARNINGS})
  # Installed under any prefix, the program finds the libraries next to it.
  set_target_properties(pcl_live_cluster_${name} PROPERTIES INSTALL_RPATH "${PLC_APP_INSTALL_RPATH}")
  install(TARGETS pcl_live_cluster_${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()

# MCL across MPI ranks on CombBLAS (optional, PLC_WITH_MPI): the graph stage,
# CombBLAS and MPI only (no VTK / OpenCV).
if(PLC_WITH_MPI)
  add_executable(pcl_live_cluster_mcl_mpi ${CMAKE_CURRENT_SOURCE_DIR}/mcl_mpi.cpp)
  target_link_libraries(pcl_live_cluster_mcl_mpi PRIVATE pcl_live_cluster_graph CombBLAS::CombBLAS MPI::MPI_CXX)
  target_compile_options(pcl_live_cluster_mcl_mpi PRIVATE ${PLC_WARNINGS})
  set_target_properties(pcl_live_cluster_mcl_mpi PROPERTIES INSTALL_RPATH "${PLC_APP_INSTALL_RPATH}")
  install(TARGETS pcl_live_cluster_mcl_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
