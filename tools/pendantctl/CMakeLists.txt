# pendantctl: the operator's CLI for the running stack (status, controller swap, arm, disturbances).
add_executable(pendantctl pendantctl.cpp stack_view.cpp)
target_link_libraries(pendantctl PRIVATE pendant::dds pendant::service pendant::rt CLI11::CLI11
                      nlohmann_json::nlohmann_json pendant::warnings)
install(TARGETS pendantctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ESC telemetry table and JSON (tested alone).
add_library(pendantctl_esc_view STATIC esc_view.cpp)
target_link_libraries(pendantctl_esc_view PUBLIC pendant::msg nlohmann_json::nlohmann_json
                      PRIVATE pendant::warnings)
target_link_libraries(pendantctl PRIVATE pendantctl_esc_view)
pendant_add_gtest(NAME pendantctl_esc_view_test SOURCES test/esc_view_test.cpp
  LINK pendantctl_esc_view LABELS unit TIMEOUT 30)
