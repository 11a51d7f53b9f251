// The ground geometry the contact model sees.
#include "terrain.hpp"

#include <gtest/gtest.h>

namespace lola::sim {
namespace {

TerrainConfig step(double height) {
  TerrainConfig config;
  config.type = "step";
  config.step_distance = 0.6;
  config.step_height = height;
  return config;
}

TEST(Terrain, FlatGroundPushesUp) {
  const Terrain terrain{TerrainConfig{}};
  GroundContact contact;
  EXPECT_FALSE(terrain.contact(Eigen::Vector3d(3.0, -1.0, 0.001), contact));
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(3.0, -1.0, -0.002), contact));
  EXPECT_DOUBLE_EQ(contact.depth, 0.002);
  EXPECT_EQ(contact.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(contact.stiffness_scale, 1.0);
  EXPECT_EQ(terrain.max_height(), 0.0);
}

TEST(Terrain, AStepUpHasATopAndARiser) {
  const Terrain terrain{step(0.1)};
  EXPECT_EQ(terrain.height(0.5, 0.0), 0.0);
  EXPECT_EQ(terrain.height(0.7, 0.0), 0.1);
  EXPECT_EQ(terrain.max_height(), 0.1);
  GroundContact contact;
  EXPECT_FALSE(terrain.contact(Eigen::Vector3d(0.59, 0.0, 0.05), contact));  // in front of it
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(0.605, 0.0, 0.05), contact));  // into the riser
  EXPECT_NEAR(contact.depth, 0.005, 1e-12);
  EXPECT_EQ(contact.normal, -Eigen::Vector3d::UnitX());
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(0.65, 0.0, 0.098), contact));  // on top
  EXPECT_NEAR(contact.depth, 0.002, 1e-12);
  EXPECT_EQ(contact.normal, Eigen::Vector3d::UnitZ());
}

TEST(Terrain, AStepDownHasARiserFacingForward) {
  const Terrain terrain{step(-0.1)};
  EXPECT_EQ(terrain.height(0.7, 0.0), -0.1);
  EXPECT_EQ(terrain.max_height(), 0.0);
  GroundContact contact;
  EXPECT_FALSE(terrain.contact(Eigen::Vector3d(0.7, 0.0, -0.05), contact));   // below the edge
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(0.597, 0.0, -0.05), contact));  // into the riser
  EXPECT_NEAR(contact.depth, 0.003, 1e-12);
  EXPECT_EQ(contact.normal, Eigen::Vector3d::UnitX());
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(0.7, 0.0, -0.101), contact));
  EXPECT_NEAR(contact.depth, 0.001, 1e-12);
}

TEST(Terrain, TheSoftPatchScalesTheStiffness) {
  TerrainConfig config;
  config.type = "soft";
  config.soft_begin = 0.3;
  config.soft_end = 1.5;
  config.soft_stiffness_scale = 0.2;
  const Terrain terrain{config};
  GroundContact contact;
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(1.0, 0.0, -0.001), contact));
  EXPECT_EQ(contact.stiffness_scale, 0.2);
  ASSERT_TRUE(terrain.contact(Eigen::Vector3d(0.2, 0.0, -0.001), contact));
  EXPECT_EQ(contact.stiffness_scale, 1.0);
  config.soft_end = 0.3;
  EXPECT_THROW(Terrain{config}, std::invalid_argument);
}

}  // namespace
}  // namespace lola::sim
