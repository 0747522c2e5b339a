# The JointsController seam and its plain types. Controller types only: no MuJoCo.
add_library(remedi_hal INTERFACE)
add_library(remedi::hal ALIAS remedi_hal)
target_include_directories(remedi_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_hal INTERFACE remedi::controller)
