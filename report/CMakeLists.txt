# The run report (docs/report.md): DIR/report.html from a run's log.csv, summary.json and
# scenario.yaml. The page's own HTML, CSS and JavaScript (web/) are compiled in; the
# libraries it uses come from Debian's libjs-* packages, read when a report is written.
set(REPORT_WEB ${CMAKE_CURRENT_SOURCE_DIR}/web/report.html ${CMAKE_CURRENT_SOURCE_DIR}/web/report.css
  ${CMAKE_CURRENT_SOURCE_DIR}/web/report.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/sweep.html ${CMAKE_CURRENT_SOURCE_DIR}/web/sweep.css
  ${CMAKE_CURRENT_SOURCE_DIR}/web/sweep.js)
set(REPORT_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.cpp)
add_custom_command(OUTPUT ${REPORT_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web -DOUT=${REPORT_ASSETS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${REPORT_WEB} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the report page (report/web/)")
file(GLOB REMEDI_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(remedi_report ${REMEDI_REPORT_SOURCES} ${REPORT_ASSETS})
add_library(remedi::report ALIAS remedi_report)
target_include_directories(remedi_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(remedi_report
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE mujoco::mujoco yaml-cpp remedi_warnings)
