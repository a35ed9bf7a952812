#include "llctrack/body/subject.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "body_test_util.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace {

using testing::AssetPath;
using ::testing::HasSubstr;
using testing::MakeStickSkeleton;

std::string TempPath(const std::string& name) {
  static const testing::ProcessScratch scratch("llctrack_body_subject_test");
  return scratch.File(name);
}

TEST(Subject, RestStatureOfHandMadeAndCmuSkeletons) {
  // Stick figure: head end site 400 mm above the root, toe tips 800 below.
  EXPECT_NEAR(RestStatureMm(MakeStickSkeleton()), 1200.0, 1e-9);
  for (const char* asf : {"cmu/amc/07/07.asf", "cmu/amc/39/39.asf"}) {
    const double stature = RestStatureMm(ReadAsf(AssetPath(asf)));
    EXPECT_GT(stature, 1400) << asf;
    EXPECT_LT(stature, 1700) << asf;
  }
}

TEST(Subject, DefaultRadiiArePlausibleForAnAdult) {
  const Skeleton skeleton = ReadAsf(AssetPath("cmu/amc/07/07.asf"));
  const Subject subject = DefaultSubject(skeleton);
  EXPECT_EQ(subject.skeleton_name, skeleton.name);
  EXPECT_TRUE(subject.include_feet);
  // Adult ranges (mm): radius of the torso 100-200, head 60-110, thigh at
  // the hip 60-110, shin 30-70, upper arm 30-70, forearm 20-55, foot 20-60.
  auto expect_range = [&](BodyPart part, double low, double high) {
    const PartRadii& r = subject.Radii(part);
    for (double radius : {r.start_mm, r.end_mm}) {
      EXPECT_GT(radius, low) << BodyPartName(part);
      EXPECT_LT(radius, high) << BodyPartName(part);
    }
  };
  expect_range(BodyPart::kTorso, 100, 200);
  expect_range(BodyPart::kHead, 60, 110);
  expect_range(BodyPart::kLeftUpperLeg, 45, 110);
  expect_range(BodyPart::kRightLowerLeg, 30, 70);
  expect_range(BodyPart::kLeftUpperArm, 30, 70);
  expect_range(BodyPart::kRightLowerArm, 20, 55);
  expect_range(BodyPart::kLeftFoot, 20, 60);
  // Limbs taper towards their distal end; left and right are equal.
  EXPECT_GT(subject.Radii(BodyPart::kLeftUpperLeg).start_mm,
            subject.Radii(BodyPart::kLeftUpperLeg).end_mm);
  EXPECT_EQ(subject.Radii(BodyPart::kLeftLowerArm).start_mm,
            subject.Radii(BodyPart::kRightLowerArm).start_mm);
  // Proportional to stature: a skeleton scaled by 1.1 gets 1.1x the radii.
  Skeleton taller = skeleton;
  for (Joint& joint : taller.joints) {
    joint.offset_mm *= 1.1;
    if (joint.end_site_mm) *joint.end_site_mm *= 1.1;
  }
  EXPECT_NEAR(DefaultSubject(taller).Radii(BodyPart::kTorso).start_mm,
              1.1 * subject.Radii(BodyPart::kTorso).start_mm, 1e-9);
}

TEST(Subject, BoneLengthsRunFromEachJointToItsChildrenOrEndSite) {
  const auto lengths = BoneLengthsMm(MakeStickSkeleton());
  const std::map<std::string, double> by_name(lengths.begin(), lengths.end());
  EXPECT_EQ(by_name.at("lowerback"), 100.0);  // to upperback
  EXPECT_EQ(by_name.at("lhumerus"), 250.0);   // to lradius
  EXPECT_EQ(by_name.at("lfemur"), 400.0);     // to ltibia
  EXPECT_EQ(by_name.at("head"), 100.0);       // to its end site
  EXPECT_EQ(by_name.at("ltoes"), 50.0);
  EXPECT_EQ(by_name.at("lwrist"), 0.0);  // neither children nor an end site
  // Children that start at different points: one length per child.
  EXPECT_EQ(by_name.count("upperback"), 0u);
  EXPECT_EQ(by_name.at("upperback->lowerneck"), 100.0);
  EXPECT_DOUBLE_EQ(by_name.at("upperback->lhumerus"), std::hypot(150.0, 100.0));
  EXPECT_EQ(by_name.at("root->lowerback"), 0.0);
  EXPECT_EQ(by_name.at("root->lfemur"), 100.0);
  EXPECT_EQ(by_name.count("root"), 0u);
  EXPECT_EQ(lengths.size(), 20u - 2u + 3u + 3u);
}

// subject.json's bone lengths are the ASF's, bone by bone, under the ASF's
// own names, and the file reads back to the same body.
TEST(Subject, WrittenBoneLengthsAreTheAsfsByName) {
  for (const char* asf : {"cmu/amc/07/07.asf", "cmu/amc/39/39.asf"}) {
    const Skeleton skeleton = ReadAsf(AssetPath(asf));
    const std::string path = TempPath("asf_subject.json");
    WriteSubjectJson(path, DefaultSubject(skeleton));
    const nlohmann::json json = ReadJsonFile(path);
    EXPECT_EQ(json["version"], 2);
    const nlohmann::json& written = json["skeleton"]["bone_lengths_mm"];
    const std::map<std::string, double> expected = testing::AsfBoneLengthsFromText(AssetPath(asf));
    ASSERT_EQ(expected.size(), 30u) << asf;
    for (const auto& [bone, length] : expected) {
      ASSERT_TRUE(written.contains(bone)) << asf << " " << bone;
      // 1e-3: the file's directions are unit vectors to 6 digits only.
      EXPECT_NEAR(written[bone].get<double>(), length, 1e-3) << asf << " " << bone;
    }
    // And nothing else but the root, which is no ASF bone: its children start at it.
    EXPECT_EQ(written.size(), expected.size() + 1) << asf;
    EXPECT_EQ(written["root"], 0.0) << asf;
    std::string why;
    EXPECT_TRUE(ReadSubjectJson(path).Matches(skeleton, &why)) << asf << ": " << why;
  }
}

// A version-1 file (each joint keyed with its parent's bone) still reads,
// matches its skeleton and is written back as version 1.
TEST(Subject, VersionOneFilesKeyedByJointStillMatch) {
  const Skeleton skeleton = ReadAsf(AssetPath("cmu/amc/39/39.asf"));
  nlohmann::json json = SubjectToJson(DefaultSubject(skeleton));
  nlohmann::json old_lengths = nlohmann::json::object();
  for (const auto& [name, length] : JointOffsetLengthsMm(skeleton)) old_lengths[name] = length;
  json["version"] = 1;
  json["skeleton"]["bone_lengths_mm"] = old_lengths;
  const Subject old = SubjectFromJson(json, "old.json");
  EXPECT_TRUE(old.legacy_offset_keys);
  std::string why;
  EXPECT_TRUE(old.Matches(skeleton, &why)) << why;
  EXPECT_EQ(SubjectToJson(old), json);
  // The same keys read as version 2 name other bones' lengths: no match.
  json["version"] = 2;
  EXPECT_FALSE(SubjectFromJson(json, "new.json").Matches(skeleton, &why));
  EXPECT_THAT(why, HasSubstr("bone"));
  // Made current against its skeleton, it is version 2 and matches.
  const Subject current = WithBoneLengthsOf(old, skeleton);
  EXPECT_FALSE(current.legacy_offset_keys);
  EXPECT_TRUE(current.Matches(skeleton, &why)) << why;
  EXPECT_EQ(SubjectToJson(current)["version"], 2);
}

TEST(Subject, JsonFileRoundTrip) {
  const Skeleton skeleton = ReadAsf(AssetPath("cmu/amc/39/39.asf"));
  Subject subject = DefaultSubject(skeleton);
  subject.Radii(BodyPart::kHead) = {91.5, 88.25};
  subject.include_feet = false;
  subject.head_length_scale = 1.25;
  const std::string path = TempPath("subject.json");
  WriteSubjectJson(path, subject);
  const Subject back = ReadSubjectJson(path);
  EXPECT_EQ(back.skeleton_name, subject.skeleton_name);
  EXPECT_FALSE(back.include_feet);
  EXPECT_EQ(back.head_length_scale, 1.25);
  for (int i = 0; i < kNumBodyParts; ++i) {
    EXPECT_EQ(back.radii[i].start_mm, subject.radii[i].start_mm);
    EXPECT_EQ(back.radii[i].end_mm, subject.radii[i].end_mm);
  }
  std::string why;
  EXPECT_TRUE(back.Matches(skeleton, &why)) << why;
  EXPECT_EQ(SubjectToJson(back), SubjectToJson(subject));
}

TEST(Subject, FilesWithoutAHeadLengthScaleMeanTheBonesOwnLength) {
  nlohmann::json json = SubjectToJson(DefaultSubject(MakeStickSkeleton()));
  json["head_length_scale"] = 1.4;
  EXPECT_EQ(SubjectFromJson(json, "s.json").head_length_scale, 1.4);
  json.erase("head_length_scale");
  EXPECT_EQ(SubjectFromJson(json, "s.json").head_length_scale, 1.0);
}

TEST(Subject, DetectsAnotherSkeleton) {
  const Subject subject_07 = DefaultSubject(ReadAsf(AssetPath("cmu/amc/07/07.asf")));
  const Skeleton skeleton_39 = ReadAsf(AssetPath("cmu/amc/39/39.asf"));
  std::string why;
  // Both CMU skeletons are named "VICON": the bone lengths tell them apart.
  ASSERT_EQ(subject_07.skeleton_name, skeleton_39.name);
  EXPECT_FALSE(subject_07.Matches(skeleton_39, &why));
  EXPECT_THAT(why, HasSubstr("bone"));
  Skeleton renamed = MakeStickSkeleton();
  const Subject stick = DefaultSubject(renamed);
  renamed.name = "other";
  EXPECT_FALSE(stick.Matches(renamed, &why));
  EXPECT_THAT(why, HasSubstr("other"));
  Skeleton fewer = MakeStickSkeleton();
  fewer.joints.pop_back();
  EXPECT_FALSE(stick.Matches(fewer, &why));
}

class MalformedSubject : public ::testing::Test {
 protected:
  void ExpectError(const nlohmann::json& json, const std::string& fragment) {
    const std::string path = TempPath("bad_subject.json");
    std::ofstream(path) << json.dump();
    try {
      ReadSubjectJson(path);
      ADD_FAILURE() << "no error; expected '" << fragment << "'";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ": ")) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(fragment)) << e.what();
    }
  }
  nlohmann::json good_ = SubjectToJson(DefaultSubject(MakeStickSkeleton()));
};

TEST_F(MalformedSubject, MissingKeys) {
  for (const char* key : {"format", "version", "skeleton", "include_feet", "radii_mm"}) {
    nlohmann::json j = good_;
    j.erase(key);
    ExpectError(j, key);
  }
  nlohmann::json j = good_;
  j["radii_mm"].erase("head");
  ExpectError(j, "radii_mm.head missing");
  j = good_;
  j["skeleton"].erase("bone_lengths_mm");
  ExpectError(j, "bone_lengths_mm");
}

TEST_F(MalformedSubject, WrongValues) {
  nlohmann::json j = good_;
  j["radii_mm"]["torso"] = {120};
  ExpectError(j, "radii_mm.torso");
  j = good_;
  j["radii_mm"]["left_foot"][1] = -3;
  ExpectError(j, "radii_mm.left_foot[1] must be finite and > 0");
  j = good_;
  j["radii_mm"]["head"][0] = "big";
  ExpectError(j, "must be a number");
  j = good_;
  j["radii_mm"]["tail"] = {1, 1};
  ExpectError(j, "unknown body part 'tail'");
  j = good_;
  j["include_feet"] = 1;
  ExpectError(j, "include_feet");
  j = good_;
  j["format"] = "llctrack.init";
  ExpectError(j, "format");
  j = good_;
  j["version"] = 3;
  ExpectError(j, "version");
  j = good_;
  j["skeleton"]["bone_lengths_mm"]["ltibia"] = -1;
  ExpectError(j, "bone_lengths_mm.ltibia");
  j = good_;
  j["head_length_scale"] = 0;
  ExpectError(j, "head_length_scale must be finite and > 0");
  j = good_;
  j["head_length_scale"] = 3.5;
  ExpectError(j, "head_length_scale must be at most 3");
}

TEST_F(MalformedSubject, NotJsonAtAll) {
  const std::string path = TempPath("garbage_subject.json");
  std::ofstream(path) << "{\"format\": \"llctrack.subject\",\n \"version\": NaN}";
  try {
    ReadSubjectJson(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ":2:")) << e.what();
  }
  EXPECT_THROW(ReadSubjectJson(TempPath("missing.json")), Error);
}

}  // namespace
}  // namespace llctrack
