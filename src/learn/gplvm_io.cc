// Gplvm <-> JSON and the standalone GPLVM file (docs/formats/gplvm.md).
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <vector>

#include "llctrack/learn/gplvm.h"
#include "llctrack/util/error.h"
#include "llctrack/util/json_io.h"

namespace llctrack {
namespace {

constexpr const char* kFormatName = "llctrack-gplvm";
constexpr int kFormatVersion = kGplvmJsonVersion;

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as in zlib and PNG.
std::uint32_t Crc32(const std::string& bytes) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const unsigned char byte : bytes) crc = table[(crc ^ byte) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string Hex32(std::uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof(text), "%08x", value);
  return text;
}

// The checksum covers the model's compact dump. nlohmann writes object keys
// sorted and every double in the shortest form that parses back to the same
// bits, so reading and re-dumping an intact model reproduces the bytes.
std::string ModelChecksum(const nlohmann::json& model) { return Hex32(Crc32(model.dump())); }

nlohmann::json VectorToJson(const Eigen::VectorXd& v) {
  nlohmann::json array = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) array.push_back(v[i]);
  return array;
}

nlohmann::json MatrixToJson(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(VectorToJson(m.row(r).transpose()));
  return rows;
}

[[noreturn]] void ThrowShape(const std::string& source, const std::string& key,
                             const std::string& expected, const std::string& found) {
  ThrowFileError(source, "key '" + key + "' must be " + expected + " (" + found + ")");
}

std::string ExpectedRow(Eigen::Index size) {
  return "an array of " + std::to_string(size) + " finite numbers";
}

// Sizes come from the file, so they are checked against the arrays before
// anything of that size is allocated (a corrupted "pose_dim" must not ask
// for gigabytes).
void CheckRowShape(const nlohmann::json& array, const std::string& key, Eigen::Index size,
                   const std::string& what, const std::string& source) {
  if (!array.is_array()) ThrowShape(source, key, ExpectedRow(size), what + " is not an array");
  if (static_cast<Eigen::Index>(array.size()) != size) {
    ThrowShape(source, key, ExpectedRow(size), what + " has " + std::to_string(array.size()));
  }
}

void ReadRow(const nlohmann::json& array, const std::string& key, Eigen::Index size,
             const std::string& what, const std::string& source, double* out) {
  CheckRowShape(array, key, size, what, source);
  const std::string expected = ExpectedRow(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    const nlohmann::json& item = array[static_cast<size_t>(i)];
    if (!item.is_number() || !std::isfinite(item.get<double>())) {
      ThrowShape(source, key, expected,
                 what + " entry " + std::to_string(i) + " is not a finite number");
    }
    out[i] = item.get<double>();
  }
}

Eigen::VectorXd ReadVector(const nlohmann::json& object, const std::string& key, Eigen::Index size,
                           const std::string& source) {
  const nlohmann::json& array = RequireKey(object, key, source);
  CheckRowShape(array, key, size, "the array", source);
  Eigen::VectorXd v(size);
  ReadRow(array, key, size, "the array", source, v.data());
  return v;
}

Eigen::MatrixXd ReadMatrix(const nlohmann::json& object, const std::string& key, Eigen::Index rows,
                           Eigen::Index cols, const std::string& source) {
  const nlohmann::json& array = RequireKey(object, key, source);
  const std::string expected =
      "an array of " + std::to_string(rows) + " rows of " + std::to_string(cols) + " numbers";
  if (!array.is_array()) ThrowShape(source, key, expected, "not an array");
  if (static_cast<Eigen::Index>(array.size()) != rows) {
    ThrowShape(source, key, expected, std::to_string(array.size()) + " rows");
  }
  for (Eigen::Index r = 0; r < rows; ++r) {
    CheckRowShape(array[static_cast<size_t>(r)], key, cols, "row " + std::to_string(r), source);
  }
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    ReadRow(array[static_cast<size_t>(r)], key, cols, "row " + std::to_string(r), source,
            m.data() + r * cols);
  }
  return m;
}

int ReadCount(const nlohmann::json& object, const std::string& key, int minimum,
              const std::string& source) {
  const nlohmann::json& value = RequireKey(object, key, source);
  if (!value.is_number_integer() || value.get<long long>() < minimum ||
      value.get<long long>() > 1'000'000'000) {
    ThrowFileError(source, "key '" + key + "' must be an integer >= " + std::to_string(minimum));
  }
  return value.get<int>();
}

double ReadPositive(const nlohmann::json& object, const std::string& key,
                    const std::string& source) {
  const double value = RequireNumber(object, key, source);
  if (!(value > 0)) ThrowFileError(source, "key '" + key + "' must be positive");
  return value;
}

// M distinct frame indices in [0, n).
std::vector<int> ReadActiveIndices(const nlohmann::json& object, int m, int n,
                                   const std::string& source) {
  const nlohmann::json& array = RequireKey(object, "active_indices", source);
  const std::string expected = "an array of " + std::to_string(m) +
                               " distinct frame indices in [0, " + std::to_string(n) + ")";
  if (!array.is_array() || static_cast<int>(array.size()) != m) {
    ThrowShape(source, "active_indices", expected,
               array.is_array() ? std::to_string(array.size()) + " entries" : "not an array");
  }
  std::vector<int> indices;
  std::vector<bool> used(n, false);
  for (const nlohmann::json& item : array) {
    if (!item.is_number_integer() || item.get<long long>() < 0 || item.get<long long>() >= n ||
        used[item.get<size_t>()]) {
      ThrowShape(source, "active_indices", expected, "entry " + item.dump());
    }
    indices.push_back(item.get<int>());
    used[item.get<size_t>()] = true;
  }
  return indices;
}

nlohmann::json DynamicsToJson(const LatentDynamics& d) {
  return {{"displacement_mean", VectorToJson(d.displacement_mean)},
          {"displacement_covariance", MatrixToJson(d.displacement_covariance)},
          {"displacement_count", d.displacement_count},
          {"acceleration_mean", VectorToJson(d.acceleration_mean)},
          {"acceleration_covariance", MatrixToJson(d.acceleration_covariance)},
          {"acceleration_count", d.acceleration_count}};
}

LatentDynamics DynamicsFromJson(const nlohmann::json& json, int q, const std::string& source) {
  LatentDynamics d;
  d.displacement_mean = ReadVector(json, "displacement_mean", q, source);
  d.displacement_covariance = ReadMatrix(json, "displacement_covariance", q, q, source);
  d.displacement_count = ReadCount(json, "displacement_count", 0, source);
  d.acceleration_mean = ReadVector(json, "acceleration_mean", q, source);
  d.acceleration_covariance = ReadMatrix(json, "acceleration_covariance", q, q, source);
  d.acceleration_count = ReadCount(json, "acceleration_count", 0, source);
  return d;
}

}  // namespace

nlohmann::json Gplvm::ToJson() const {
  LLCTRACK_CHECK(LatentDims() > 0) << "cannot serialise an empty GPLVM";
  return {{"latent_dim", LatentDims()},
          {"pose_dim", PoseDims()},
          {"num_training_points", NumTrainingPoints()},
          {"active_set_size", ActiveSetSize()},
          {"pose_mean", VectorToJson(pose_mean_)},
          {"pose_scale", VectorToJson(pose_scale_)},
          {"kernel",
           {{"rbf_variance", kernel_.rbf_variance},
            {"inverse_width", kernel_.inverse_width},
            {"bias", kernel_.bias},
            {"noise_variance", kernel_.noise_variance}}},
          {"latent_points", MatrixToJson(latent_)},
          {"active_indices", active_indices_},
          {"weights", MatrixToJson(weights_)},
          {"variance_reduction", MatrixToJson(variance_reduction_)},
          {"dynamics", DynamicsToJson(dynamics_)}};
}

Gplvm Gplvm::FromJson(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) ThrowFileError(source, "a GPLVM must be a JSON object");
  const int q = ReadCount(json, "latent_dim", 1, source);
  const int d = ReadCount(json, "pose_dim", 1, source);
  const int n = ReadCount(json, "num_training_points", 1, source);
  const int m = ReadCount(json, "active_set_size", 1, source);
  Gplvm model;
  model.pose_mean_ = ReadVector(json, "pose_mean", d, source);
  model.pose_scale_ = ReadVector(json, "pose_scale", d, source);
  if (!(model.pose_scale_.array() > 0).all()) {
    ThrowFileError(source, "key 'pose_scale' must hold positive numbers");
  }
  const nlohmann::json& kernel = RequireKey(json, "kernel", source);
  model.kernel_.rbf_variance = ReadPositive(kernel, "rbf_variance", source);
  model.kernel_.inverse_width = ReadPositive(kernel, "inverse_width", source);
  model.kernel_.bias = RequireNumber(kernel, "bias", source);
  if (model.kernel_.bias < 0) ThrowFileError(source, "key 'bias' must not be negative");
  model.kernel_.noise_variance = ReadPositive(kernel, "noise_variance", source);
  model.latent_ = ReadMatrix(json, "latent_points", n, q, source);
  model.active_indices_ = ReadActiveIndices(json, m, n, source);
  model.active_set_.resize(m, q);
  for (int k = 0; k < m; ++k)
    model.active_set_.row(k) = model.latent_.row(model.active_indices_[k]);
  model.weights_ = ReadMatrix(json, "weights", m, d, source);
  model.variance_reduction_ = ReadMatrix(json, "variance_reduction", m, m, source);
  model.dynamics_ = DynamicsFromJson(RequireKey(json, "dynamics", source), q, source);
  return model;
}

void Gplvm::Save(const std::string& path) const {
  const nlohmann::json model = ToJson();
  const nlohmann::json file = {{"format", kFormatName},
                               {"version", kFormatVersion},
                               {"crc32", ModelChecksum(model)},
                               {"model", model}};
  WriteJsonFile(path, file);
}

Gplvm Gplvm::Load(const std::string& path) {
  const nlohmann::json file = ReadJsonFile(path);
  if (!file.is_object()) ThrowFileError(path, "not a GPLVM file (expected a JSON object)");
  const nlohmann::json& format = RequireKey(file, "format", path);
  if (!format.is_string() || format.get<std::string>() != kFormatName) {
    ThrowFileError(path, std::string("not a GPLVM file (format is not \"") + kFormatName + "\")");
  }
  const nlohmann::json& version = RequireKey(file, "version", path);
  if (!version.is_number_integer() || version.get<long long>() != kFormatVersion) {
    ThrowFileError(path, "GPLVM file version " + version.dump() +
                             " is not supported (this build reads version " +
                             std::to_string(kFormatVersion) + ")");
  }
  const nlohmann::json& stored = RequireKey(file, "crc32", path);
  const nlohmann::json& model = RequireKey(file, "model", path);
  const std::string actual = ModelChecksum(model);
  if (!stored.is_string() || stored.get<std::string>() != actual) {
    ThrowFileError(path, "checksum mismatch (stored " + stored.dump() + ", contents give \"" +
                             actual + "\"): the file is corrupted");
  }
  return FromJson(model, path);
}

}  // namespace llctrack
