// Camera calibration files: OpenCV FileStorage YAML (see docs/formats/camera.md).
#include <Eigen/Core>  // before opencv2/core/eigen.hpp, which requires it
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <system_error>

#include "llctrack/camera/camera.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// OpenCV's messages span several lines ("... in function ... at file:line");
// our errors are one line.
std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

// OpenCV 4.6's parsers put "file(line): problem" in cv::Exception::func (and
// the parser's name in ::err); turn that into our "path:line: problem".
[[noreturn]] void ThrowOpenCvReadError(const std::string& path, const cv::Exception& e) {
  if (e.code == cv::Error::StsParseError) {
    const std::string& where = e.func;
    const size_t open = where.rfind('(');
    const size_t close = where.find("): ", open == std::string::npos ? 0 : open);
    if (open != std::string::npos && close != std::string::npos) {
      const std::string line = where.substr(open + 1, close - open - 1);
      const bool numeric =
          !line.empty() && line.find_first_not_of("0123456789") == std::string::npos;
      if (numeric) {
        ThrowParseError(path, std::stoi(line),
                        "malformed YAML: " + FirstLine(where.substr(close + 3)));
      }
    }
    ThrowFileError(path, "malformed YAML: " + FirstLine(where));
  }
  ThrowFileError(path, "not a readable OpenCV FileStorage file (" + FirstLine(e.err) + ")");
}

// YAML allows no C0 control characters other than tab, LF and CR (nor DEL).
// Checked before OpenCV parses the file: its 4.6 parser loops forever on a NUL
// byte inside a block (found by fuzzing; tests/fuzz/corpus/camera_yaml).
void RejectControlCharacters(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) ThrowFileError(path, "cannot open camera file");
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  int line = 1;
  int column = 1;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && byte != '\t' && byte != '\n' && byte != '\r') || byte == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof(code), "0x%02x", byte);
      ThrowParseError(path, line, column,
                      std::string("control character ") + code + " is not allowed in YAML");
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

cv::FileNode RequiredNode(const cv::FileStorage& storage, const std::string& path,
                          const std::string& key) {
  cv::FileNode node = storage[key];
  if (node.empty() || node.isNone()) ThrowFileError(path, "missing key '" + key + "'");
  return node;
}

int ReadImageSize(const cv::FileStorage& storage, const std::string& path, const std::string& key) {
  const cv::FileNode node = RequiredNode(storage, path, key);
  if (!node.isInt()) ThrowFileError(path, "'" + key + "' must be an integer");
  const int value = static_cast<int>(node);
  if (value <= 0) ThrowFileError(path, "'" + key + "' must be positive");
  return value;
}

cv::Mat ReadMatrix(const cv::FileStorage& storage, const std::string& path,
                   const std::string& key) {
  const cv::FileNode node = RequiredNode(storage, path, key);
  // An !!opencv-matrix is a map with rows/cols/dt/data. It is read field by
  // field rather than with `node >> cv::Mat`, which trusts rows/cols and can
  // allocate gigabytes for a corrupted file (found by the camera_yaml fuzzer).
  if (!node.isMap()) ThrowFileError(path, "'" + key + "' is not an OpenCV matrix");
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  constexpr int kMaxSide = 16;  // calibration matrices are at most 3x3 / 1x14
  if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 || static_cast<int>(cols) < 1 ||
      static_cast<int>(rows) > kMaxSide || static_cast<int>(cols) > kMaxSide)
    ThrowFileError(path, "'" + key + "' needs integer rows and cols between 1 and 16");
  if (!node["dt"].isString() || static_cast<std::string>(node["dt"]).size() != 1)
    ThrowFileError(path, "'" + key + "' must have one channel (dt: d or f)");
  const int n = static_cast<int>(rows) * static_cast<int>(cols);
  if (!data.isSeq() || static_cast<int>(data.size()) != n)
    ThrowFileError(path, "'" + key + "' data must list " + std::to_string(n) + " numbers");
  cv::Mat matrix(static_cast<int>(rows), static_cast<int>(cols), CV_64F);
  for (int i = 0; i < n; ++i) {
    const cv::FileNode value = data[i];
    if (!value.isReal() && !value.isInt())
      ThrowFileError(path, "'" + key + "' data must be numbers");
    matrix.at<double>(i / matrix.cols, i % matrix.cols) = static_cast<double>(value);
  }
  return matrix;
}

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> ReadFixedMatrix(const cv::FileStorage& storage,
                                                  const std::string& path, const std::string& key) {
  const cv::Mat matrix = ReadMatrix(storage, path, key);
  if (matrix.rows != Rows || matrix.cols != Cols) {
    ThrowFileError(path, "'" + key + "' must be " + std::to_string(Rows) + "x" +
                             std::to_string(Cols) + ", not " + std::to_string(matrix.rows) + "x" +
                             std::to_string(matrix.cols));
  }
  Eigen::Matrix<double, Rows, Cols> result;
  cv::cv2eigen(matrix, result);
  return result;
}

// OpenCV writes 4, 5, 8, 12 or 14 coefficients depending on the flags used in
// calibration; the first five are always k1 k2 p1 p2 k3. Higher-order terms
// are accepted only when zero, since Project() does not model them.
Eigen::Matrix<double, 5, 1> ReadDistortion(const cv::FileStorage& storage,
                                           const std::string& path) {
  const std::string key = "distortion_coefficients";
  const cv::Mat matrix = ReadMatrix(storage, path, key);
  if (matrix.rows != 1 && matrix.cols != 1) ThrowFileError(path, "'" + key + "' must be a vector");
  const cv::Mat values = matrix.reshape(1, 1);
  const int count = values.cols;
  if (count < 4) ThrowFileError(path, "'" + key + "' needs at least 4 coefficients");
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();
  for (int i = 0; i < count; ++i) {
    const double value = values.at<double>(0, i);
    if (i < 5) {
      distortion[i] = value;
    } else if (value != 0.0) {
      ThrowFileError(path, "'" + key +
                               "' has non-zero coefficients beyond k3 (only the 5-coefficient "
                               "model k1 k2 p1 p2 k3 is supported)");
    }
  }
  return distortion;
}

Camera ReadCameraFromStorage(const cv::FileStorage& storage, const std::string& path) {
  Camera camera;
  const cv::FileNode name = storage["name"];
  if (!name.empty() && !name.isNone()) {
    if (!name.isString()) ThrowFileError(path, "'name' must be a string");
    camera.name = static_cast<std::string>(name);
  }
  camera.width = ReadImageSize(storage, path, "image_width");
  camera.height = ReadImageSize(storage, path, "image_height");
  camera.K = ReadFixedMatrix<3, 3>(storage, path, "camera_matrix");
  camera.distortion = ReadDistortion(storage, path);
  camera.R = ReadFixedMatrix<3, 3>(storage, path, "rotation");
  camera.t = ReadFixedMatrix<3, 1>(storage, path, "translation");
  return camera;
}

}  // namespace

Camera ReadCameraYaml(const std::string& path) {
  Camera camera;
  try {
    // Checked first because OpenCV also logs its own error for a missing file.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) ThrowFileError(path, "no such camera file");
    if (std::filesystem::file_size(path, ec) == 0) ThrowFileError(path, "empty camera file");
    RejectControlCharacters(path);
    cv::FileStorage storage;
    if (!storage.open(path, cv::FileStorage::READ) || !storage.isOpened()) {
      ThrowFileError(path, "cannot open camera file");
    }
    camera = ReadCameraFromStorage(storage, path);
  } catch (const cv::Exception& e) {
    // Raised by OpenCV's parser on malformed YAML (and on a few bad values).
    ThrowOpenCvReadError(path, e);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's parser lets a few standard exceptions escape on corrupted
    // files (std::length_error from a garbled block; found by fuzzing).
    ThrowFileError(path, std::string("malformed YAML (") + e.what() + ")");
  }
  camera.Validate(path);
  return camera;
}

void WriteCameraYaml(const std::string& path, const Camera& camera) {
  camera.Validate(path);
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec)) {
    ThrowFileError(path, "cannot write: folder does not exist");
  }
  WriteAtomicallyWith(path, [&](const std::filesystem::path& temporary) {
    try {
      cv::FileStorage storage(temporary.string(),
                              cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
      if (!storage.isOpened())
        ThrowFileError(path, "cannot write (folder missing or not writable)");
      if (!camera.name.empty()) storage << "name" << camera.name;
      storage << "image_width" << camera.width;
      storage << "image_height" << camera.height;
      cv::Mat matrix;
      cv::eigen2cv(camera.K, matrix);
      storage << "camera_matrix" << matrix;
      const Eigen::Matrix<double, 1, 5> distortion_row = camera.distortion.transpose();
      cv::eigen2cv(distortion_row, matrix);
      storage << "distortion_coefficients" << matrix;
      cv::eigen2cv(camera.R, matrix);
      storage << "rotation" << matrix;
      cv::eigen2cv(camera.t, matrix);
      storage << "translation" << matrix;
      storage.release();
    } catch (const cv::Exception& e) {
      ThrowFileError(path, "cannot write camera file: " + FirstLine(e.err));
    }
  });
}

}  // namespace llctrack
