# The shadow twin (issue 18): the plant model beside a working arm, fed by the mirror
# (hal/mirror.hpp), with residuals and alarms. Uses sim/ (the plant), hal/ (the mirror's
# datagrams, the socket) and the scenario format (the model, patient and parameters).
file(GLOB REMEDI_SHADOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_shadow ${REMEDI_SHADOW_SOURCES})
add_library(remedi::shadow ALIAS remedi_shadow)
target_include_directories(remedi_shadow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(remedi_shadow
  PUBLIC remedi::sim remedi::hal remedi::scenario_format
  PRIVATE nlohmann_json::nlohmann_json remedi_warnings)
