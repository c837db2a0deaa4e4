#include <gtest/gtest.h>

#include "handsight/core/error.hpp"
#include "handsight/core/event.hpp"

using namespace handsight;

TEST(Event, RoundTripKeepsEveryField) {
  Event e = Event::make(EventType::TouchDown, "desk", 42, 1.25);
  e.id = 3;
  e.label = "index";
  e.score = 0.75;
  e.image = cv::Point2d(10.5, 20.25);
  e.world = cv::Point3d(1, -2, 600);
  e.screen = cv::Point2d(800, 450);
  e.data = {{"pressure", 0.5}};
  const Event back = event_from_json(nlohmann::json::parse(to_json_line(e)));
  EXPECT_EQ(back.type, EventType::TouchDown);
  EXPECT_EQ(back.app, "desk");
  EXPECT_EQ(back.frame, 42);
  EXPECT_DOUBLE_EQ(back.t, 1.25);
  EXPECT_EQ(back.id, 3);
  EXPECT_EQ(back.label, "index");
  ASSERT_TRUE(back.score);
  EXPECT_DOUBLE_EQ(*back.score, 0.75);
  EXPECT_EQ(*back.image, cv::Point2d(10.5, 20.25));
  EXPECT_EQ(*back.world, cv::Point3d(1, -2, 600));
  EXPECT_EQ(*back.screen, cv::Point2d(800, 450));
  EXPECT_EQ(back.data["pressure"], 0.5);
}

TEST(Event, KeysThatDoNotApplyAreLeftOut) {
  const auto j = to_json(Event::make(EventType::Status, "", -1, 0));
  EXPECT_EQ(j.size(), 2u);  // type and t
  EXPECT_EQ(j["type"], "status");
}

TEST(Event, EveryTypeNameRoundTrips) {
  for (int i = 0; i <= static_cast<int>(EventType::Status); ++i) {
    const auto t = static_cast<EventType>(i);
    EXPECT_EQ(event_type_from_string(to_string(t)), t);
  }
}

TEST(Event, MalformedJsonIsAnInputError) {
  EXPECT_THROW(event_from_json(nlohmann::json::array()), InputError);
  EXPECT_THROW(event_from_json({{"t", 1}}), InputError);
  EXPECT_THROW(event_from_json({{"type", "nope"}}), InputError);
  EXPECT_THROW(event_from_json({{"type", "pose"}, {"image", {1}}}), InputError);
  EXPECT_THROW(event_from_json({{"type", "pose"}, {"frame", "x"}}), InputError);
  EXPECT_THROW(event_from_json({{"type", "pose"}, {"world", {1, "a", 3}}}), InputError);
}
