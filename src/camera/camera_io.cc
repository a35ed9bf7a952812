// Camera calibration files: OpenCV FileStorage YAML (see docs/formats/camera.md).
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>  // before opencv2/core/eigen.hpp, which requires it
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <system_error>
#include <type_traits>

#include "llctrack/camera/camera.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"

namespace llctrack {
namespace {

// OpenCV's messages span several lines ("... in function ... at file:line");
// our errors are one line.
std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

std::string ReadWholeFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) ThrowFileError(path, "cannot open camera file");
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

// Length of the UTF-8 sequence starting at text[i], or 0 when it is not
// valid UTF-8 (bad lead byte, missing continuation, overlong or surrogate).
size_t Utf8SequenceLength(const std::string& text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  if (lead < 0x80) return 1;
  size_t length = 0;
  unsigned int code = 0;
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2, code = lead & 0x1f;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3, code = lead & 0x0f;
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4, code = lead & 0x07;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  for (size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3f);
  }
  const unsigned int smallest[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < smallest[length] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return 0;
  return length;
}

// A YAML stream is Unicode text (here UTF-8) without C0 control characters
// other than tab, LF and CR, nor DEL; the byte is named with its position.
void CheckYamlCharacters(const std::string& path, const std::string& text) {
  int line = 1;
  int column = 1;
  const auto hex = [](unsigned char byte) {
    char code[8];
    std::snprintf(code, sizeof(code), "0x%02x", byte);
    return std::string(code);
  };
  for (size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if ((byte < 0x20 && byte != '\t' && byte != '\n' && byte != '\r') || byte == 0x7f) {
      ThrowParseError(path, line, column,
                      "control character " + hex(byte) + " is not allowed in YAML");
    }
    const size_t length = Utf8SequenceLength(text, i);
    if (length == 0)
      ThrowParseError(path, line, column, "byte " + hex(byte) + " is not valid UTF-8");
    if (byte == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
}

// OpenCV starts its files with "%YAML:1.0", which standard YAML does not
// allow (a directive is "%YAML 1.x"). That first line is blanked, so line
// numbers stay those of the file.
std::string WithoutOpenCvHeader(std::string text) {
  if (text.rfind("%YAML:", 0) == 0) text.erase(0, text.find('\n'));
  return text;
}

YAML::Node ParseYaml(const std::string& path, const std::string& text) {
  try {
    YAML::Node root = YAML::Load(WithoutOpenCvHeader(text));
    if (!root.IsMap()) ThrowFileError(path, "not a camera file (expected a map of keys)");
    return root;
  } catch (const YAML::ParserException& e) {
    if (e.mark.is_null()) ThrowFileError(path, "malformed YAML: " + e.msg);
    ThrowParseError(path, e.mark.line + 1, e.mark.column + 1, "malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    ThrowFileError(path, "malformed YAML: " + FirstLine(e.what()));
  }
}

YAML::Node RequiredNode(const YAML::Node& root, const std::string& path, const std::string& key) {
  const YAML::Node node = root[key];
  if (!node || node.IsNull()) ThrowFileError(path, "missing key '" + key + "'");
  return node;
}

// A scalar as T, or llctrack::Error "path: problem".
template <typename T>
T ScalarAs(const YAML::Node& node, const std::string& path, const std::string& problem) {
  T value{};
  if (!node || !node.IsScalar() || !YAML::convert<T>::decode(node, value)) {
    ThrowFileError(path, problem);
  }
  return value;
}

// A matrix entry. OpenCV writes NaN as ".Nan", which YAML (.nan, .NaN,
// .NAN) does not know; it is read as NaN so that validation reports a
// non-finite value rather than a non-number.
double MatrixEntry(const YAML::Node& node, const std::string& path, const std::string& problem) {
  if (node && node.IsScalar() && node.Scalar() == ".Nan") return std::nan("");
  return ScalarAs<double>(node, path, problem);
}

int ReadImageSize(const YAML::Node& root, const std::string& path, const std::string& key) {
  const int value =
      ScalarAs<int>(RequiredNode(root, path, key), path, "'" + key + "' must be an integer");
  if (value <= 0) ThrowFileError(path, "'" + key + "' must be positive");
  return value;
}

// An OpenCV matrix (!!opencv-matrix): a map with rows, cols, dt (one
// channel) and data, rows x cols numbers in row-major order.
Eigen::MatrixXd ReadMatrix(const YAML::Node& root, const std::string& path,
                           const std::string& key) {
  const YAML::Node node = RequiredNode(root, path, key);
  if (!node.IsMap()) ThrowFileError(path, "'" + key + "' is not an OpenCV matrix");
  constexpr int kMaxSide = 16;  // calibration matrices are at most 3x3 / 1x14
  const std::string bad_side = "'" + key + "' needs integer rows and cols between 1 and 16";
  const auto side = [&](const char* name) {
    const int n = ScalarAs<int>(node[name], path, bad_side);
    if (n < 1 || n > kMaxSide) ThrowFileError(path, bad_side);
    return n;
  };
  const int rows = side("rows");
  const int cols = side("cols");
  const YAML::Node dt = node["dt"];
  if (!dt || !dt.IsScalar() || dt.Scalar().size() != 1 ||
      std::string("ucwsifd").find(dt.Scalar()) == std::string::npos) {
    ThrowFileError(path, "'" + key + "' must have one channel (dt: d or f)");
  }
  const YAML::Node data = node["data"];
  if (!data || !data.IsSequence() || static_cast<int>(data.size()) != rows * cols) {
    ThrowFileError(path,
                   "'" + key + "' data must list " + std::to_string(rows * cols) + " numbers");
  }
  Eigen::MatrixXd matrix(rows, cols);
  for (int i = 0; i < rows * cols; ++i) {
    matrix(i / cols, i % cols) = MatrixEntry(data[i], path, "'" + key + "' data must be numbers");
  }
  return matrix;
}

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> ReadFixedMatrix(const YAML::Node& root, const std::string& path,
                                                  const std::string& key) {
  const Eigen::MatrixXd matrix = ReadMatrix(root, path, key);
  if (matrix.rows() != Rows || matrix.cols() != Cols) {
    ThrowFileError(path, "'" + key + "' must be " + std::to_string(Rows) + "x" +
                             std::to_string(Cols) + ", not " + std::to_string(matrix.rows()) + "x" +
                             std::to_string(matrix.cols()));
  }
  return matrix;
}

// OpenCV writes 4, 5, 8, 12 or 14 coefficients depending on the flags used in
// calibration; the first five are always k1 k2 p1 p2 k3. Higher-order terms
// are accepted only when zero, since Project() does not model them.
Eigen::Matrix<double, 5, 1> ReadDistortion(const YAML::Node& root, const std::string& path) {
  const std::string key = "distortion_coefficients";
  const Eigen::MatrixXd matrix = ReadMatrix(root, path, key);
  if (matrix.rows() != 1 && matrix.cols() != 1) {
    ThrowFileError(path, "'" + key + "' must be a vector");
  }
  const Eigen::VectorXd values = matrix.reshaped();
  if (values.size() < 4) ThrowFileError(path, "'" + key + "' needs at least 4 coefficients");
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (i < 5) {
      distortion[i] = values[i];
    } else if (values[i] != 0.0) {
      ThrowFileError(path, "'" + key +
                               "' has non-zero coefficients beyond k3 (only the 5-coefficient "
                               "model k1 k2 p1 p2 k3 is supported)");
    }
  }
  return distortion;
}

Camera ReadCameraFromYaml(const YAML::Node& root, const std::string& path) {
  Camera camera;
  const YAML::Node name = root["name"];
  if (name && !name.IsNull()) {
    if (!name.IsScalar()) ThrowFileError(path, "'name' must be a string");
    camera.name = name.Scalar();
  }
  camera.width = ReadImageSize(root, path, "image_width");
  camera.height = ReadImageSize(root, path, "image_height");
  camera.K = ReadFixedMatrix<3, 3>(root, path, "camera_matrix");
  camera.distortion = ReadDistortion(root, path);
  camera.R = ReadFixedMatrix<3, 3>(root, path, "rotation");
  camera.t = ReadFixedMatrix<3, 1>(root, path, "translation");
  const YAML::Node ground = root["ground_plane"];
  if (ground && !ground.IsNull()) {
    const Eigen::MatrixXd plane = ReadMatrix(root, path, "ground_plane");
    if (plane.size() != 4 || (plane.rows() != 1 && plane.cols() != 1)) {
      ThrowFileError(path, "'ground_plane' must be 1x4 (nx ny nz d)");
    }
    camera.ground_plane = Eigen::Vector4d(plane.reshaped());
  }
  return camera;
}

}  // namespace

// Read with yaml-cpp rather than cv::FileStorage: OpenCV 4.6's YAML parser
// never returns on some malformed files (a NUL inside a block, a run of 0xff
// after a value, a second "%YAML" directive after "---": found by fuzzing,
// tests/fuzz/corpus/camera_yaml/regression_*), and a calibration is user input.
Camera ReadCameraYaml(const std::string& path) {
  std::error_code ec;
  // Checked first: a folder or a missing file gets its own message.
  if (std::filesystem::is_directory(path, ec))
    ThrowFileError(path, "is a folder, not a camera file");
  if (!std::filesystem::is_regular_file(path, ec)) ThrowFileError(path, "no such camera file");
  const std::string text = ReadWholeFile(path);
  if (text.empty()) ThrowFileError(path, "empty camera file");
  CheckYamlCharacters(path, text);
  Camera camera = ReadCameraFromYaml(ParseYaml(path, text), path);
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
      if (camera.ground_plane) {
        const Eigen::Matrix<double, 1, 4> plane_row = camera.ground_plane->transpose();
        cv::eigen2cv(plane_row, matrix);
        storage << "ground_plane" << matrix;
      }
      storage.release();
    } catch (const cv::Exception& e) {
      ThrowFileError(path, "cannot write camera file: " + FirstLine(e.err));
    }
  });
}

}  // namespace llctrack
