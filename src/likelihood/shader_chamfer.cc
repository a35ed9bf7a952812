#include "likelihood/shader_chamfer.h"

#include <algorithm>
#include <cmath>

#include "llctrack/render/gl.h"
#include "llctrack/util/error.h"

namespace llctrack::internal {
namespace {

constexpr int kWordsPerTileSums = 8;  // tile_chamfer.comp.glsl's sums[] per tile
constexpr GLint kLabelUnit = 0;

// tile_chamfer.comp.glsl's TileInfo (std430).
struct TileInfo {
  std::int32_t roi[4];
  std::uint32_t edge_word_offset;
  std::uint32_t unused[3];
};
static_assert(sizeof(TileInfo) == 32, "TileInfo must match the shader's std430 layout");

bool HasComputeShaders(const GlContext& context) {
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  return major * 10 + minor >= 43 || (context.HasExtension("GL_ARB_compute_shader") &&
                                      context.HasExtension("GL_ARB_shader_storage_buffer_object"));
}

GlContext& RequireComputeShaders(GlContext& context) {
  if (!context.IsCurrent()) context.MakeCurrent();
  if (!HasComputeShaders(context)) {
    throw Error("raster scoring 'shader': the OpenGL context (" + context.version() + ", " +
                context.renderer() + ") has no compute shaders (OpenGL 4.3)");
  }
  return context;
}

std::uint32_t ToFixed(float value, int shift) {
  return static_cast<std::uint32_t>(std::llround(std::ldexp(static_cast<double>(value), shift)));
}

void Upload(GLuint buffer, const void* data, std::size_t bytes) {
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, buffer);
  // At least one word: a zero-sized store is not bindable.
  glBufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 4)),
               bytes > 0 ? data : nullptr, GL_DYNAMIC_DRAW);
}

}  // namespace

ShaderChamfer::ShaderChamfer(GlContext& context)
    : context_(RequireComputeShaders(context)), program_("tile_chamfer.comp.glsl") {
  glGenBuffers(kNumBuffers, buffers_);
}

ShaderChamfer::~ShaderChamfer() {
  if (!context_.IsCurrent()) context_.MakeCurrent();
  glDeleteBuffers(kNumBuffers, buffers_);
}

int ShaderChamfer::FixedShift(int truncation_px) {
  int shift = 23;
  while (shift > 0 && (std::uint64_t{static_cast<std::uint32_t>(truncation_px)} << shift) >=
                          (std::uint64_t{1} << 32)) {
    --shift;
  }
  return shift;
}

void ShaderChamfer::SetObservation(const Observation& observation, std::uint64_t id) {
  if (has_observation_ && id == observation_id_) return;
  if (!context_.IsCurrent()) context_.MakeCurrent();
  const int width = observation.width(), height = observation.height();
  const int truncation = observation.truncation_px;
  const int shift = FixedShift(truncation);
  const std::size_t pixels = static_cast<std::size_t>(width) * height;

  scratch_.resize(pixels);
  for (int y = 0; y < height; ++y) {
    const float* row = observation.edge_distance.ptr<float>(y);
    for (int x = 0; x < width; ++x)
      scratch_[std::size_t{1} * y * width + x] = ToFixed(row[x], shift);
  }
  Upload(buffers_[kDistance], scratch_.data(), pixels * sizeof(std::uint32_t));
  silhouette_row_words_ = (width + 31) / 32 + 1;
  scratch_.assign(static_cast<std::size_t>(silhouette_row_words_) * height, 0);
  for (int y = 0; y < height; ++y) {
    const uchar* row = observation.silhouette.ptr<uchar>(y);
    std::uint32_t* bits = scratch_.data() + static_cast<std::size_t>(y) * silhouette_row_words_;
    for (int x = 0; x < width; ++x) {
      if (row[x] != 0) bits[x / 32] |= std::uint32_t{1} << (x % 32);
    }
  }
  Upload(buffers_[kSilhouette], scratch_.data(), scratch_.size() * sizeof(std::uint32_t));

  scratch_.clear();
  for (const cv::Point& p : observation.edge_points) {
    scratch_.push_back(static_cast<std::uint32_t>(p.x));
    scratch_.push_back(static_cast<std::uint32_t>(p.y));
  }
  Upload(buffers_[kEdges], scratch_.data(), scratch_.size() * sizeof(std::uint32_t));

  // min(sqrt(d2), T) as the CPU stages compute it (float), d2 = 0 .. T^2 + 1.
  scratch_.clear();
  const float t = static_cast<float>(truncation);
  for (int d2 = 0; d2 <= truncation * truncation + 1; ++d2) {
    scratch_.push_back(ToFixed(std::min(t, std::sqrt(static_cast<float>(d2))), shift));
  }
  Upload(buffers_[kRoots], scratch_.data(), scratch_.size() * sizeof(std::uint32_t));
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);

  image_size_ = cv::Size(width, height);
  truncation_px_ = truncation;
  num_observed_edges_ = static_cast<int>(observation.edge_points.size());
  observation_id_ = id;
  has_observation_ = true;
}

void ShaderChamfer::Score(const LabelLayers& layers, const std::vector<TileRequest>& requests,
                          bool with_silhouette, std::vector<TileSums>* sums) {
  LLCTRACK_CHECK(has_observation_) << "ShaderChamfer::Score before SetObservation";
  LLCTRACK_CHECK(layers.first + layers.count <= requests.size());
  if (layers.count == 0) return;
  if (!context_.IsCurrent()) context_.MakeCurrent();
  const cv::Rect image(cv::Point(), image_size_);

  std::vector<TileInfo> tiles(layers.count);
  std::size_t words = 0;
  for (std::size_t i = 0; i < layers.count; ++i) {
    const cv::Rect& roi = requests[layers.first + i].roi;
    LLCTRACK_CHECK((roi & image) == roi && !roi.empty()) << "tile outside the likelihood image";
    tiles[i] = TileInfo{
        {roi.x, roi.y, roi.width, roi.height}, static_cast<std::uint32_t>(words), {0, 0, 0}};
    // tile_chamfer.comp.glsl: model bits and edge bits.
    words += 2 * ((static_cast<std::size_t>(roi.width) + 31) / 32) * roi.height;
  }
  Upload(buffers_[kTiles], tiles.data(), tiles.size() * sizeof(TileInfo));
  if (words > model_edge_capacity_) {
    Upload(buffers_[kModelEdges], nullptr, words * sizeof(std::uint32_t));
    model_edge_capacity_ = words;
  }
  Upload(buffers_[kSums], nullptr, layers.count * kWordsPerTileSums * sizeof(std::uint32_t));
  for (int b = 0; b < kNumBuffers; ++b) {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, static_cast<GLuint>(b), buffers_[b]);
  }

  program_.Use();
  glUniform1i(program_.UniformLocation("labels"), kLabelUnit);
  glUniform2i(program_.UniformLocation("image_size"), image_size_.width, image_size_.height);
  glUniform1i(program_.UniformLocation("truncation"), truncation_px_);
  glUniform1i(program_.UniformLocation("num_observed_edges"), num_observed_edges_);
  glUniform1i(program_.UniformLocation("with_silhouette"), with_silhouette ? 1 : 0);
  glUniform1i(program_.UniformLocation("silhouette_row_words"), silhouette_row_words_);
  glActiveTexture(GL_TEXTURE0 + kLabelUnit);
  glBindTexture(GL_TEXTURE_2D_ARRAY, layers.texture);
  glDispatchCompute(static_cast<GLuint>(layers.count), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);

  scratch_.resize(layers.count * kWordsPerTileSums);
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, buffers_[kSums]);
  glGetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0,
                     static_cast<GLsizeiptr>(scratch_.size() * sizeof(std::uint32_t)),
                     scratch_.data());
  glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
  glUseProgram(0);
  for (std::size_t i = 0; i < layers.count; ++i) {
    const std::uint32_t* s = scratch_.data() + i * kWordsPerTileSums;
    TileSums tile;
    tile.model_edge_points = s[0];
    tile.model_to_obs_fixed = std::uint64_t{s[1]} | (std::uint64_t{s[2]} << 32);
    tile.obs_to_model_fixed = std::uint64_t{s[3]} | (std::uint64_t{s[4]} << 32);
    tile.model_area = s[5];
    tile.intersection = s[6];
    sums->push_back(tile);
  }
}

CostTerms ShaderChamfer::Costs(const TileSums& sums, const Observation& observation,
                               const LikelihoodOptions& options) {
  const double truncation = observation.truncation_px;
  const double unit = std::ldexp(1.0, -FixedShift(observation.truncation_px));
  CostTerms terms;
  terms.model_edge_points = static_cast<int>(sums.model_edge_points);
  terms.model_to_obs = sums.model_edge_points > 0 ? static_cast<double>(sums.model_to_obs_fixed) *
                                                        unit / sums.model_edge_points
                                                  : truncation;
  terms.obs_to_model = observation.edge_points.empty()
                           ? truncation
                           : static_cast<double>(sums.obs_to_model_fixed) * unit /
                                 static_cast<double>(observation.edge_points.size());
  if (options.silhouette_weight > 0.0) {
    const int model_area = static_cast<int>(sums.model_area);
    const int intersection = static_cast<int>(sums.intersection);
    const int union_area = model_area + observation.silhouette_area_px - intersection;
    terms.silhouette = union_area > 0 ? 1.0 - static_cast<double>(intersection) / union_area : 0.0;
  }
  terms.total = TotalCost(terms, options);
  return terms;
}

}  // namespace llctrack::internal
