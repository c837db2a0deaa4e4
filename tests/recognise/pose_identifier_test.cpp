// Seed 000 §3.3.2 identifier: angles against atan2 written directly, the text block format.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "handsight/core/error.hpp"
#include "handsight/recognise/pose_identifier.hpp"

using namespace handsight;

TEST(PoseIdentifier, PairIndexIsRowMajorOverUpperTriangle) {
  const int n = 6;
  int expected = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) EXPECT_EQ(PoseIdentifier::pair_index(i, j, n), expected++);
  EXPECT_EQ(expected, PoseIdentifier::pair_count(n));
}

TEST(PoseIdentifier, AnglesAreAtan2OfCentroidDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 640);
  std::vector<ColorObservation> obs(7);
  for (auto& o : obs) o = {{u(rng), u(rng) * 0.75}, 200};
  obs[3].area = 0;   // not seen
  obs[5].area = 49;  // below the seed's 50 px
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  int present = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = i + 1; j < 7; ++j) {
      const int p = PoseIdentifier::pair_index(i, j, 7);
      const bool both = i != 3 && j != 3 && i != 5 && j != 5;
      ASSERT_EQ(id.has_pair(p), both) << i << " " << j;
      if (both) {
        ++present;
        EXPECT_DOUBLE_EQ(id.angles[p],
                         std::atan2(obs[j].centroid.y - obs[i].centroid.y, obs[j].centroid.x - obs[i].centroid.x));
      } else {
        EXPECT_TRUE(std::isnan(id.angles[p]));
      }
    }
  EXPECT_EQ(id.pairs_present, present);
  EXPECT_EQ(id.colors_present(), 5);
}

TEST(PoseIdentifier, WorkedExampleDirections) {
  // Colour 1 straight right of colour 0 (0), colour 2 straight below (image y down: +pi/2),
  // colour 3 to the left (pi).
  std::vector<ColorObservation> obs = {{{100, 100}, 60}, {{150, 100}, 60}, {{100, 180}, 60}, {{20, 100}, 60}};
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  EXPECT_NEAR(id.angles[PoseIdentifier::pair_index(0, 1, 4)], 0.0, 1e-12);
  EXPECT_NEAR(id.angles[PoseIdentifier::pair_index(0, 2, 4)], M_PI / 2, 1e-12);
  EXPECT_NEAR(id.angles[PoseIdentifier::pair_index(0, 3, 4)], M_PI, 1e-12);
}

TEST(PoseIdentifier, TextBlockFormat) {
  std::vector<ColorObservation> obs = {{{100, 100}, 60}, {{150, 100}, 60}, {{0, 0}, 0}, {{100, 150}, 10}};
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  std::vector<std::string> lines;
  identifier_text_lines(id, lines);
  // colour 2 never seen: no line; colour 3 seen but < 50 px: the seed's -1000; empty line ends the block.
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "0 1 0.000000");
  EXPECT_EQ(lines[1], "0 3 -1000.0");
  EXPECT_EQ(lines[2], "1 3 -1000.0");
  EXPECT_EQ(lines[3], "");
}

TEST(PoseIdentifier, TextBlockRoundTrips) {
  std::vector<ColorObservation> obs = {{{10, 20}, 80}, {{300, 40}, 80}, {{200, 400}, 80}, {{50, 300}, 80}};
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  std::vector<std::string> lines;
  identifier_text_lines(id, lines);
  const PoseIdentifier back = parse_identifier_text(lines, 4);
  EXPECT_EQ(back.pair_mask, id.pair_mask);
  for (int p = 0; p < 6; ++p) EXPECT_NEAR(back.angles[p], id.angles[p], 1e-6);
  EXPECT_THROW(parse_identifier_text({"0 1"}, 4), InputError);
  EXPECT_THROW(parse_identifier_text({"2 1 0.5"}, 4), InputError);
  EXPECT_THROW(parse_identifier_text({"0 1 7.0"}, 4), InputError);
}

TEST(PoseIdentifier, AngleDifferenceWrapsOnTheCircle) {
  const double deg = M_PI / 180;
  EXPECT_NEAR(angle_difference(179 * deg, -179 * deg), -2 * deg, 1e-12);
  EXPECT_NEAR(angle_difference(-179 * deg, 179 * deg), 2 * deg, 1e-12);
  EXPECT_NEAR(angle_difference(0.3, 0.1), 0.2, 1e-12);
  EXPECT_NEAR(angle_difference(M_PI, -M_PI), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(angle_difference(M_PI / 2, -M_PI / 2)), M_PI, 1e-12);
}

TEST(PoseIdentifier, TooManyColoursIsAnInputError) {
  std::vector<ColorObservation> obs(kMaxGloveColors + 1);
  PoseIdentifier id;
  EXPECT_THROW(compute_identifier(obs, 50, id), InputError);
}
