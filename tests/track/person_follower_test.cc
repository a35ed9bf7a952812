// The person follower (track/person_follower.h): a box followed on drawn
// foreground through a walk, a turn, another person passing close by, a
// crossing told apart by colour (behind the person, and in front of it), and a
// few frames behind an occluder; resized by perspective
// against a person's box projected by the camera itself; bad options refused.
#include "llctrack/track/person_follower.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>
#include <vector>

#include "llctrack/util/error.h"

namespace llctrack {
namespace {

constexpr int kWidth = 400, kHeight = 300;

cv::Mat Frame() { return cv::Mat::zeros(kHeight, kWidth, CV_8UC1); }

void Draw(cv::Mat* frame, const cv::Rect2d& box) {
  cv::rectangle(
      *frame,
      cv::Rect(cv::Point(std::lround(box.x), std::lround(box.y)),
               cv::Point(std::lround(box.x + box.width), std::lround(box.y + box.height))),
      cv::Scalar(255), cv::FILLED);
}

// A frame whose colour is white on the foreground (the colour model off).
cv::Mat Bgr(const cv::Mat& mask) {
  cv::Mat bgr;
  cv::cvtColor(mask, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

double CentreDistance(const cv::Rect2d& a, const cv::Rect2d& b) {
  return std::hypot(a.x + a.width / 2 - b.x - b.width / 2, a.y + a.height / 2 - b.y - b.height / 2);
}

Camera PinholeCamera() {
  Camera camera;
  camera.width = kWidth;
  camera.height = kHeight;
  camera.K << 300, 0, 200, 0, 300, 150, 0, 0, 1;
  return camera;
}

TEST(PersonFollowerTest, FollowsAWalkerThroughATurn) {
  // 20 x 60 px, 6 px per frame to the right for 15 frames, then 6 px per
  // frame up (away from the camera) for 15: a turn the box must take.
  cv::Rect2d person(60, 150, 20, 60);
  PersonFollower follower(PersonFollowerOptions(), person, PinholeCamera(), std::nullopt, cv::Mat(),
                          cv::Mat());
  for (int f = 1; f <= 30; ++f) {
    if (f <= 15) {
      person.x += 6;
    } else {
      person.y -= 6;
    }
    cv::Mat frame = Frame();
    Draw(&frame, person);
    EXPECT_TRUE(follower.Update(Bgr(frame), frame)) << "frame " << f;
    EXPECT_LT(CentreDistance(follower.box(), person), 3.0) << "frame " << f;
  }
  EXPECT_NEAR(follower.velocity().x, 0.0, 0.5);
  EXPECT_NEAR(follower.velocity().y, -6.0, 0.5);
}

TEST(PersonFollowerTest, KeepsItsPersonWhenAnotherPassesCloseBy) {
  // Another person walks the other way just below the path (8 px between
  // them), inside the search window but never under the box.
  cv::Rect2d person(40, 120, 20, 60), other(340, 188, 20, 60);
  PersonFollower follower(PersonFollowerOptions(), person, PinholeCamera(), std::nullopt, cv::Mat(),
                          cv::Mat());
  for (int f = 1; f <= 40; ++f) {
    person.x += 7;
    other.x -= 7;
    cv::Mat frame = Frame();
    Draw(&frame, person);
    Draw(&frame, other);
    follower.Update(Bgr(frame), frame);
    ASSERT_LT(CentreDistance(follower.box(), person), 4.0) << "frame " << f;
  }
}

TEST(PersonFollowerTest, CoastsBehindAnOccluderAndFindsThePersonAgain) {
  cv::Rect2d person(40, 120, 20, 60);
  PersonFollower follower(PersonFollowerOptions(), person, PinholeCamera(), std::nullopt, cv::Mat(),
                          cv::Mat());
  for (int f = 1; f <= 24; ++f) {
    person.x += 8;
    cv::Mat frame = Frame();
    const bool hidden = f >= 10 && f < 14;
    if (!hidden) Draw(&frame, person);
    EXPECT_EQ(follower.Update(Bgr(frame), frame), !hidden) << "frame " << f;
    if (!hidden) {
      EXPECT_LT(CentreDistance(follower.box(), person), 3.0) << "frame " << f;
    }
  }
  // A person that stays away long enough stops the box.
  PersonFollowerOptions options;
  options.max_coast_frames = 2;
  PersonFollower stopped(options, cv::Rect2d(40, 120, 20, 60), PinholeCamera(), std::nullopt,
                         cv::Mat(), cv::Mat());
  cv::Rect2d walker(40, 120, 20, 60);
  for (int f = 1; f <= 5; ++f) {
    walker.x += 8;
    cv::Mat frame = Frame();
    Draw(&frame, walker);
    stopped.Update(Bgr(frame), frame);
  }
  for (int f = 0; f < 3; ++f) stopped.Update(Bgr(Frame()), Frame());
  EXPECT_EQ(stopped.velocity(), cv::Point2d(0, 0));
  const cv::Rect2d parked = stopped.box();
  stopped.Update(Bgr(Frame()), Frame());
  EXPECT_EQ(stopped.box(), parked);
}

TEST(PersonFollowerTest, KeepsItsPersonThroughACrossingByColour) {
  // A red person walks right and a taller blue one walks left past it, in
  // front, along the same row: the box is on the red person after they part.
  const cv::Scalar red(0, 0, 200), blue(200, 60, 0);
  auto run = [&]() {
    const PersonFollowerOptions options;
    cv::Rect2d person(200, 120, 20, 60);
    cv::Rect2d other(330, 110, 30, 75);
    const auto draw = [&](cv::Mat* bgr, cv::Mat* mask) {
      *bgr = cv::Mat::zeros(kHeight, kWidth, CV_8UC3);
      *mask = Frame();
      // The other person passes behind the red one.
      for (const auto& [box, colour] : {std::pair{person, red}, std::pair{other, blue}}) {
        const cv::Rect pixels(static_cast<int>(box.x), static_cast<int>(box.y),
                              static_cast<int>(box.width), static_cast<int>(box.height));
        cv::rectangle(*bgr, pixels, colour, cv::FILLED);
        cv::rectangle(*mask, pixels, cv::Scalar(255), cv::FILLED);
      }
    };
    cv::Mat bgr, mask;
    draw(&bgr, &mask);
    PersonFollower follower(options, person, PinholeCamera(), std::nullopt, bgr, mask);
    double worst = 0;
    for (int f = 1; f <= 40; ++f) {
      person.x += 2;
      other.x -= 6;
      draw(&bgr, &mask);
      follower.Update(bgr, mask);
      if (f > 30) worst = std::max(worst, CentreDistance(follower.box(), person));
    }
    return worst;
  };
  EXPECT_LT(run(), 4.0);
}

// A person in a red jacket and blue trousers walks right; on frames 11-13
// someone in a green jacket and the same trousers stands where it would be,
// hiding it. Returns whether the person was found on each of frames 1-16.
std::vector<bool> FoundBehindSomeoneInGreen(const PersonFollowerOptions& options) {
  const cv::Scalar red(0, 0, 200), green(0, 160, 0), trousers(160, 90, 40);
  cv::Rect2d person(100, 120, 20, 60);
  const auto draw = [&](const cv::Scalar& jacket, cv::Mat* bgr, cv::Mat* mask) {
    *bgr = cv::Mat::zeros(kHeight, kWidth, CV_8UC3);
    *mask = Frame();
    // An ellipse, so that no part of the person lies outside the follower's
    // ellipse, where it would count as someone else's colours.
    cv::ellipse(*mask,
                cv::Point(std::lround(person.x + person.width / 2),
                          std::lround(person.y + person.height / 2)),
                cv::Size(std::lround(person.width / 2), std::lround(person.height / 2)), 0, 0, 360,
                cv::Scalar(255), cv::FILLED);
    bgr->setTo(trousers, *mask);
    cv::Mat top = cv::Mat::zeros(mask->size(), CV_8UC1);
    (*mask)(cv::Rect(0, 0, kWidth, std::lround(person.y + person.height / 2)))
        .copyTo(top(cv::Rect(0, 0, kWidth, std::lround(person.y + person.height / 2))));
    bgr->setTo(jacket, top);
  };
  cv::Mat bgr, mask;
  draw(red, &bgr, &mask);
  PersonFollower follower(options, person, PinholeCamera(), std::nullopt, bgr, mask);
  std::vector<bool> found;
  for (int f = 1; f <= 16; ++f) {
    person.x += 4;
    draw(f >= 11 && f <= 13 ? green : red, &bgr, &mask);
    found.push_back(follower.Update(bgr, mask));
  }
  return found;
}

TEST(PersonFollowerTest, CoastsWhileSomeoneOfOtherColoursHidesThePerson) {
  const std::vector<bool> found = FoundBehindSomeoneInGreen(PersonFollowerOptions());
  for (int f = 1; f <= 16; ++f) EXPECT_EQ(found[f - 1], f < 11 || f > 13) << "frame " << f;
  // Without the purity test the shared trousers fill the box well enough for
  // the other person to be taken for the person.
  PersonFollowerOptions off;
  off.min_purity_ratio = 0;
  for (bool f : FoundBehindSomeoneInGreen(off)) EXPECT_TRUE(f);
}

// The image box of a 1700 x 500 mm upright rectangle standing on the ground
// at (x, z), by the camera's own projection.
cv::Rect2d ProjectedPerson(const Camera& camera, double ground_y, double x, double z) {
  const Eigen::Vector2d foot = camera.Project({x, ground_y, z});
  const Eigen::Vector2d head = camera.Project({x, ground_y + 1700, z});
  const Eigen::Vector2d side = camera.Project({x + 250, ground_y, z});
  const double half_width = std::abs(side.x() - foot.x());
  return {foot.x() - half_width, head.y(), 2 * half_width, foot.y() - head.y()};
}

TEST(PersonFollowerTest, TheBoxKeepsItsWorldSizeOnTheGround) {
  // A camera 3 m above the ground (world +Y up, ground at y = -100 mm),
  // pitched 20 degrees down; the person walks from 6 m to 12 m away.
  Camera camera = PinholeCamera();
  const double pitch = 20.0 * M_PI / 180.0;
  // cam_from_world: camera y down, z forward; world y up.
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, 1).asDiagonal();
  camera.R = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() * flip;
  const Eigen::Vector3d centre(0, 2900, 0);
  camera.t = -camera.R * centre;
  const double ground_y = -100;
  const cv::Rect2d start = ProjectedPerson(camera, ground_y, 0, 6000);
  ASSERT_GT(start.height, 40);
  PersonFollower follower(PersonFollowerOptions(), start, camera, ground_y, cv::Mat(), cv::Mat());
  cv::Rect2d person = start;
  for (int f = 1; f <= 30; ++f) {
    person = ProjectedPerson(camera, ground_y, 20.0 * f, 6000 + 200.0 * f);
    cv::Mat frame = Frame();
    Draw(&frame, person);
    ASSERT_TRUE(follower.Update(Bgr(frame), frame)) << "frame " << f;
  }
  EXPECT_LT(person.height, 0.6 * start.height);
  EXPECT_NEAR(follower.box().height, person.height, 0.05 * person.height);
  EXPECT_NEAR(follower.box().width, person.width, 0.06 * person.width);
  EXPECT_LT(CentreDistance(follower.box(), person), 3.0);
  // Without the ground, the box keeps its start size.
  PersonFollower flat(PersonFollowerOptions(), start, camera, std::nullopt, cv::Mat(), cv::Mat());
  cv::Mat frame = Frame();
  Draw(&frame, start);
  flat.Update(Bgr(frame), frame);
  EXPECT_DOUBLE_EQ(flat.box().height, start.height);
}

TEST(PersonFollowerTest, RefusesBadOptionsAndAnEmptyBox) {
  std::string error;
  EXPECT_TRUE(PersonFollowerOptions().Check(&error)) << error;
  PersonFollowerOptions bad;
  bad.velocity_gain = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("velocity_gain"), std::string::npos);
  bad = PersonFollowerOptions();
  bad.min_fill = 1;
  EXPECT_FALSE(bad.Check(&error));
  bad = PersonFollowerOptions();
  bad.iterations = 0;
  EXPECT_FALSE(bad.Check(&error));
  bad = PersonFollowerOptions();
  bad.max_shift = 0;
  EXPECT_FALSE(bad.Check(&error));
  bad = PersonFollowerOptions();
  bad.others_memory = 1;
  EXPECT_FALSE(bad.Check(&error));
  bad = PersonFollowerOptions();
  bad.search_margin = -1;
  EXPECT_FALSE(bad.Check(&error));
  bad = PersonFollowerOptions();
  bad.min_purity_ratio = 1;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("min_purity_ratio"), std::string::npos);
  EXPECT_THROW(PersonFollower(PersonFollowerOptions(), cv::Rect2d(10, 10, 0, 20), PinholeCamera(),
                              {}, cv::Mat(), cv::Mat()),
               Error);
}

}  // namespace
}  // namespace llctrack
