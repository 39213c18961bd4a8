// PX4's topic names against its uxrce_dds_client rules (utilities.hpp generate_topic_name:
// "rt/%s/fmu/%s/%s" with a namespace, "rt/fmu/%s/%s" without; v1.16's _v<N> suffix for
// MESSAGE_VERSION > 0) and the names Cyclone DDS accepts.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <stdexcept>

#include "pendant/dds/px4_topic.hpp"

namespace {

using pendant::dds::px4_topic;
using pendant::dds::Px4Direction;
using pendant::dds::Px4TopicOptions;

TEST(Px4Topic, NamesFollowUxrceDdsClient) {
  Px4TopicOptions o;
  EXPECT_EQ(px4_topic(o, Px4Direction::kOut, "vehicle_attitude"), "rt/fmu/out/vehicle_attitude");
  EXPECT_EQ(px4_topic(o, Px4Direction::kIn, "actuator_motors"), "rt/fmu/in/actuator_motors");
  o.ns = "uav_1";
  EXPECT_EQ(px4_topic(o, Px4Direction::kOut, "vehicle_odometry"),
            "rt/uav_1/fmu/out/vehicle_odometry");
  o.versions["vehicle_odometry"] = 1;
  o.versions["vehicle_attitude"] = 0;
  EXPECT_EQ(px4_topic(o, Px4Direction::kOut, "vehicle_odometry"),
            "rt/uav_1/fmu/out/vehicle_odometry_v1");
  EXPECT_EQ(px4_topic(o, Px4Direction::kOut, "vehicle_attitude"),
            "rt/uav_1/fmu/out/vehicle_attitude");  // version 0: no suffix
}

TEST(Px4Topic, RefusesNamesCycloneWouldRefuse) {
  Px4TopicOptions o;
  for (const char* bad : {"", "1uav", "uav-1", "uav 1", "/uav", "uav/", "a//b", "ü"}) {
    o.ns = bad;
    if (o.ns.empty()) continue;
    EXPECT_THROW(px4_topic(o, Px4Direction::kOut, "vehicle_attitude"), std::invalid_argument)
        << bad;
  }
  o.ns = "fleet/uav_1";
  EXPECT_EQ(px4_topic(o, Px4Direction::kIn, "offboard_control_mode"),
            "rt/fleet/uav_1/fmu/in/offboard_control_mode");
  EXPECT_THROW(px4_topic(o, Px4Direction::kIn, "a/b"), std::invalid_argument);
}

TEST(Px4Topic, CommandLineOptions) {
  Px4TopicOptions o;
  CLI::App app;
  pendant::dds::add_px4_cli_options(app, o);
  app.parse("--px4-namespace uav_2 --px4-version vehicle_status=1 --px4-version actuator_motors=2",
            false);
  EXPECT_EQ(o.ns, "uav_2");
  EXPECT_EQ(o.versions.at("vehicle_status"), 1U);
  EXPECT_EQ(px4_topic(o, Px4Direction::kIn, "actuator_motors"),
            "rt/uav_2/fmu/in/actuator_motors_v2");
  Px4TopicOptions bad;
  CLI::App app2;
  pendant::dds::add_px4_cli_options(app2, bad);
  EXPECT_THROW(app2.parse("--px4-namespace 9x", false), CLI::ValidationError);
  CLI::App app3;
  pendant::dds::add_px4_cli_options(app3, bad);
  EXPECT_THROW(app3.parse("--px4-version vehicle_status", false), CLI::ValidationError);
  EXPECT_THROW(pendant::dds::parse_px4_version("v", "x=-1", bad), std::invalid_argument);
}

}  // namespace
