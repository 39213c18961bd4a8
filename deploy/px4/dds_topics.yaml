#####
#
# PX4 uxrce_dds_client topics for Pendant (deploy/px4/README.md): replaces PX4's
# src/modules/uxrce_dds_client/dds_topics.yaml in the firmware build. Same format as PX4's file.
#
# imu_ingest --fc px4 needs vehicle_attitude and vehicle_angular_velocity at the loop's 500 Hz
# (PX4's default file limits vehicle_attitude to 50 Hz and does not publish
# vehicle_angular_velocity) and vehicle_odometry (velocity) at 100 Hz; esc_output --output px4
# writes offboard_control_mode and actuator_motors. rate_limit is in Hz (PX4 v1.15 and later; a
# publication without it is sent as uORB publishes it).
#
#####
publications:

  - topic: /fmu/out/vehicle_attitude
    type: px4_msgs::msg::VehicleAttitude
    rate_limit: 500.

  - topic: /fmu/out/vehicle_angular_velocity
    type: px4_msgs::msg::VehicleAngularVelocity
    rate_limit: 500.

  - topic: /fmu/out/vehicle_odometry
    type: px4_msgs::msg::VehicleOdometry
    rate_limit: 100.

  # Not read by the loop; for the operator and recordings.
  - topic: /fmu/out/vehicle_status
    type: px4_msgs::msg::VehicleStatus
    rate_limit: 5.

  - topic: /fmu/out/timesync_status
    type: px4_msgs::msg::TimesyncStatus
    rate_limit: 10.

  - topic: /fmu/out/vehicle_command_ack
    type: px4_msgs::msg::VehicleCommandAck

subscriptions:

  - topic: /fmu/in/offboard_control_mode
    type: px4_msgs::msg::OffboardControlMode

  - topic: /fmu/in/actuator_motors
    type: px4_msgs::msg::ActuatorMotors

  # Arming and the switch to offboard mode (from a ground station or an operator tool).
  - topic: /fmu/in/vehicle_command
    type: px4_msgs::msg::VehicleCommand
