# pendantctl: the operator's CLI for the running stack (status, controller swap, arm, disturbances).
add_executable(pendantctl pendantctl.cpp stack_view.cpp)
target_link_libraries(pendantctl PRIVATE pendant::dds pendant::service pendant::rt CLI11::CLI11
                      nlohmann_json::nlohmann_json pendant::warnings)
install(TARGETS pendantctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
