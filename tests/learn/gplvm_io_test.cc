// Gplvm's files: Save/Load, the JSON section form and the rejection of corrupt files.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "gplvm_test_data.h"
#include "llctrack/learn/gplvm.h"
#include "llctrack/learn/model_file.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

using testing::SharedModel;
using testing::TempPath;
using testing::Trained;

void ExpectIdentical(const Gplvm& a, const Gplvm& b) {
  EXPECT_EQ(a.latent_points(), b.latent_points());
  EXPECT_EQ(a.active_set(), b.active_set());
  EXPECT_EQ(a.active_indices(), b.active_indices());
  EXPECT_EQ(a.pose_mean(), b.pose_mean());
  EXPECT_EQ(a.pose_scale(), b.pose_scale());
  EXPECT_EQ(a.kernel().rbf_variance, b.kernel().rbf_variance);
  EXPECT_EQ(a.kernel().inverse_width, b.kernel().inverse_width);
  EXPECT_EQ(a.kernel().bias, b.kernel().bias);
  EXPECT_EQ(a.kernel().noise_variance, b.kernel().noise_variance);
  EXPECT_EQ(a.dynamics().displacement_mean, b.dynamics().displacement_mean);
  EXPECT_EQ(a.dynamics().displacement_covariance, b.dynamics().displacement_covariance);
  EXPECT_EQ(a.dynamics().acceleration_covariance, b.dynamics().acceleration_covariance);
  EXPECT_EQ(a.dynamics().displacement_count, b.dynamics().displacement_count);
  // Prediction depends on the stored weights and variance matrix too.
  const Eigen::MatrixXd probe = a.latent_points().topRows(17).array() + 0.123;
  EXPECT_EQ(a.MeanPose(probe), b.MeanPose(probe));
  EXPECT_EQ(a.PredictiveVariance(probe), b.PredictiveVariance(probe));
}

TEST(GplvmFile, SaveLoadRoundTripIsExact) {
  const Trained& t = SharedModel();
  const std::string path = TempPath("roundtrip.json");
  t.model.Save(path);
  const Gplvm loaded = Gplvm::Load(path);
  ExpectIdentical(t.model, loaded);
  // And again through the embeddable JSON form.
  ExpectIdentical(t.model, Gplvm::FromJson(t.model.ToJson(), "memory"));
  std::filesystem::remove(path);
}

TEST(GplvmFile, EmbedsInTheModelFileAsASection) {
  const Trained& t = SharedModel();
  ModelFile file;
  file.Set({kGplvmSectionName, kGplvmJsonVersion, t.model.ToJson()});
  const std::string path = TempPath("model.json");
  WriteModelFile(path, file);
  const ModelFile read = ReadModelFile(path);
  ExpectIdentical(
      t.model,
      Gplvm::FromJson(read.Require(kGplvmSectionName, kGplvmJsonVersion, path).content, path));
  std::filesystem::remove(path);
}

// Writes `text` to a temp file and returns the message Load throws.
std::string LoadError(const std::string& text) {
  const std::string path = TempPath("bad.json");
  WriteFileAtomically(path, text);
  std::string message = "(no error)";
  try {
    Gplvm::Load(path);
  } catch (const Error& e) {
    message = e.what();
  }
  std::filesystem::remove(path);
  return message;
}

TEST(GplvmFile, CorruptionIsRejected) {
  const Trained& t = SharedModel();
  const std::string path = TempPath("good.json");
  t.model.Save(path);
  const std::string good = ReadFileToString(path);
  std::filesystem::remove(path);

  // One changed digit inside a latent point.
  std::string flipped = good;
  const size_t at = flipped.find("\"latent_points\"");
  ASSERT_NE(at, std::string::npos);
  const size_t digit = flipped.find_first_of("123456789", flipped.find('[', at) + 20);
  flipped[digit] = flipped[digit] == '9' ? '1' : flipped[digit] + 1;
  EXPECT_NE(LoadError(flipped).find("checksum mismatch"), std::string::npos) << LoadError(flipped);

  // Truncation: a JSON parse error naming the file and position.
  const std::string truncated = LoadError(good.substr(0, good.size() / 2));
  EXPECT_NE(truncated.find("bad.json:"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("malformed JSON"), std::string::npos) << truncated;

  nlohmann::json file = nlohmann::json::parse(good);
  file["version"] = 2;
  EXPECT_NE(LoadError(file.dump()).find("version 2 is not supported"), std::string::npos);
  file["version"] = 1;
  file["format"] = "llctrack-model";
  EXPECT_NE(LoadError(file.dump()).find("not a GPLVM file"), std::string::npos);
  EXPECT_NE(LoadError("[1, 2]").find("not a GPLVM file"), std::string::npos);
  EXPECT_NE(LoadError("{}").find("key 'format' missing"), std::string::npos);

  // A model that is inconsistent in itself (as a section embedded in another
  // file, with no checksum of its own): FromJson's checks.
  nlohmann::json model = nlohmann::json::parse(good)["model"];
  model["weights"].erase(model["weights"].begin());
  EXPECT_THROW(Gplvm::FromJson(model, "edited.json"), Error);
  try {
    Gplvm::FromJson(model, "edited.json");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "edited.json: key 'weights' must be an array of 30 rows of 20 numbers (29 rows)");
  }
  model = nlohmann::json::parse(good)["model"];
  model["kernel"]["noise_variance"] = -1.0;
  EXPECT_THROW(Gplvm::FromJson(model, "edited.json"), Error);
  model = nlohmann::json::parse(good)["model"];
  model["latent_points"][4][1] = "x";
  EXPECT_THROW(Gplvm::FromJson(model, "edited.json"), Error);
  model = nlohmann::json::parse(good)["model"];
  model["active_indices"][1] = model["active_indices"][0];  // a repeated frame
  EXPECT_THROW(Gplvm::FromJson(model, "edited.json"), Error);
  model["active_indices"][1] = 200;  // past the 200 frames
  EXPECT_THROW(Gplvm::FromJson(model, "edited.json"), Error);
  EXPECT_THROW(Gplvm::Load(TempPath("missing.json")), Error);
}

}  // namespace
}  // namespace llctrack
