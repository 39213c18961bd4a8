# pendant::motor: header-only thrust <-> throttle <-> DroneCAN command mapping.
add_library(pendant_motor INTERFACE)
add_library(pendant::motor ALIAS pendant_motor)
target_include_directories(pendant_motor INTERFACE include)
