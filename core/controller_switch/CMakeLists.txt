# pendant::controller_switch: runtime controller swapping with a bumpless hand-over (pure), used by
# services/controller.
add_library(pendant_controller_switch src/controller_switcher.cpp src/bumpless_blend.cpp)
add_library(pendant::controller_switch ALIAS pendant_controller_switch)
target_include_directories(pendant_controller_switch PUBLIC include)
target_link_libraries(pendant_controller_switch PUBLIC pendant::control pendant::model PRIVATE pendant::warnings)

pendant_add_gtest(NAME controller_switch_test SOURCES test/controller_switcher_test.cpp
                  LINK pendant::controller_switch pendant::allocation_guard LABELS unit)
pendant_add_gtest(NAME bumpless_blend_test SOURCES test/bumpless_blend_test.cpp
                  LINK pendant::controller_switch pendant::allocation_guard LABELS unit)
