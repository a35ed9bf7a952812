#include "llctrack/render/gl_context.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "llctrack/render/gl.h"
#include "llctrack/render/renderer.h"
#include "llctrack/util/atomic_file.h"
#include "llctrack/util/error.h"
#include "render/embedded_shaders.h"
#include "render/render_test_util.h"
#include "test_paths.h"

namespace llctrack {
namespace {

namespace fs = std::filesystem;

TEST(GlContextTest, IsACoreProfileOfAtLeast33) {
  GlContext context;
  EXPECT_TRUE(context.IsCurrent());
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 33) << context.version();
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT) << context.version();
  EXPECT_FALSE(context.renderer().empty());
  EXPECT_TRUE(context.HasExtension("GL_ARB_shader_viewport_layer_array"));
  EXPECT_FALSE(context.HasExtension("GL_LLCTRACK_no_such_extension"));
}

TEST(GlContextTest, AlternatingContextsOnOneThread) {
  GlContext first;
  GlContext second;  // now current
  EXPECT_TRUE(second.IsCurrent());
  EXPECT_FALSE(first.IsCurrent());
  first.MakeCurrent();
  EXPECT_TRUE(first.IsCurrent());
  EXPECT_FALSE(second.IsCurrent());
}

// (LoadShaderSource itself may prefer a copy beside the binary, so this
// checks the embedded table directly.)
TEST(ShaderSourceTest, EmbeddedShadersAreTheFilesOfShadersFolder) {
  const auto& embedded = internal::EmbeddedShaders();
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(testing::SourcePath("shaders"))) {
    if (entry.path().extension() != ".glsl") continue;
    ++files;
    const auto found = embedded.find(entry.path().filename().string());
    ASSERT_NE(found, embedded.end()) << entry.path();
    EXPECT_EQ(found->second, ReadFileToString(entry.path())) << entry.path();
  }
  EXPECT_EQ(embedded.size(), files);
  EXPECT_GE(files, 2u);
  EXPECT_THROW(LoadShaderSource("no_such_shader.glsl"), Error);
}

// A shader beside the binary takes precedence over the embedded copy, and a
// broken one is reported with its file name.
TEST(ShaderSourceTest, FileBesideBinaryOverridesAndBrokenShaderIsReported) {
  const fs::path folder = fs::read_symlink("/proc/self/exe").parent_path() / "shaders";
  const bool made_folder = !fs::exists(folder);
  fs::create_directories(folder);
  const std::string name = "llctrack_test_broken_" + std::to_string(::getpid()) + ".frag.glsl";
  std::ofstream(folder / name) << "#version 330 core\nvoid main() { this is not glsl; }\n";
  GlContext context;
  EXPECT_EQ(LoadShaderSource(name).rfind("#version 330 core", 0), 0u);
  try {
    GlProgram program("cylinder_labels.vert.glsl", name);
    ADD_FAILURE() << "a broken shader compiled";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("shaders/" + name + ": compile error", 0), 0u)
        << e.what();
  }
  fs::remove(folder / name);
  if (made_folder) fs::remove(folder);
}

TEST(GlProgramTest, LinksTheRendererShaders) {
  GlContext context;
  GlProgram program("cylinder_labels.vert.glsl", "cylinder_labels.frag.glsl");
  EXPECT_NE(program.id(), 0u);
  EXPECT_GE(program.UniformLocation("ndc_per_window_px"), 0);
  EXPECT_EQ(program.UniformLocation("no_such_uniform"), -1);
  GlProgram moved = std::move(program);
  EXPECT_EQ(program.id(), 0u);
  EXPECT_NE(moved.id(), 0u);
}

// Read-back comes in GL window order: window row 0 is image row 0.
TEST(FramebufferTest, ReadsBackClearedRegionsInWindowRowOrder) {
  GlContext context;
  Framebuffer target(40, 30, Framebuffer::Color::kRgba8);
  target.Bind();
  glClearColor(0.0f, 0.0f, 1.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_SCISSOR_TEST);
  glScissor(5, 0, 10, 4);  // window rows 0..3, columns 5..14
  glClearColor(1.0f, 0.0f, 0.0f, 1.0f);
  glClearDepth(0.25);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  const cv::Mat rgba = target.ReadColor();
  ASSERT_EQ(rgba.type(), CV_8UC4);
  ASSERT_EQ(rgba.size(), cv::Size(40, 30));
  EXPECT_EQ(rgba.at<cv::Vec4b>(0, 5), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(rgba.at<cv::Vec4b>(3, 14), cv::Vec4b(255, 0, 0, 255));
  EXPECT_EQ(rgba.at<cv::Vec4b>(4, 5), cv::Vec4b(0, 0, 255, 255));
  EXPECT_EQ(rgba.at<cv::Vec4b>(0, 4), cv::Vec4b(0, 0, 255, 255));
  const cv::Mat depth = target.ReadDepth();
  EXPECT_FLOAT_EQ(depth.at<float>(2, 10), 0.25f);
  EXPECT_FLOAT_EQ(depth.at<float>(20, 10), 1.0f);

  Framebuffer labels(8, 8, Framebuffer::Color::kR8ui);
  labels.Bind();
  const GLuint seven[4] = {7, 0, 0, 0};
  glClearBufferuiv(GL_COLOR, 0, seven);
  const cv::Mat read = labels.ReadColor();
  ASSERT_EQ(read.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(read != 7), 0);
  EXPECT_THROW(Framebuffer(0, 8), Error);
}

// Contexts are created and destroyed many times (a tracker per clip, a test
// per context) without leaking state: every round renders the same image.
TEST(GlContextTest, RepeatedCreationAndDestructionRendersTheSame) {
  std::mt19937_64 rng(11);
  const BodyGeometry body = testing::PosedBody(rng, Eigen::Vector3d(0, 950, 0), 0.4);
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(0, 1200, 4000), Eigen::Vector3d(0, 900, 0), 160, 120, 50.0);
  cv::Mat first;
  for (int round = 0; round < 12; ++round) {
    GlContext context;
    Renderer renderer(context);
    const cv::Mat labels = renderer.Render(body, camera, 160, 120).labels;
    if (first.empty()) {
      first = labels;
      ASSERT_GT(cv::countNonZero(first), 500);
    } else {
      EXPECT_EQ(cv::countNonZero(labels != first), 0) << "round " << round;
    }
  }
}

// One context per thread: two threads render different bodies at the same
// time and each gets what a single-threaded render gives.
TEST(GlContextTest, TwoThreadsWithOwnContextsRenderConcurrently) {
  std::mt19937_64 rng(12);
  const Camera camera =
      LookAtCamera(Eigen::Vector3d(500, 1300, 4000), Eigen::Vector3d(0, 900, 0), 160, 120, 50.0);
  const BodyGeometry bodies[2] = {testing::PosedBody(rng, Eigen::Vector3d(0, 950, 0), 0.0),
                                  testing::PosedBody(rng, Eigen::Vector3d(200, 950, 0), 2.0)};
  cv::Mat expected[2];
  {
    GlContext context;
    Renderer renderer(context);
    for (int i = 0; i < 2; ++i) expected[i] = renderer.Render(bodies[i], camera, 160, 120).labels;
  }
  ASSERT_GT(cv::countNonZero(expected[0] != expected[1]), 100);
  int mismatches[2] = {0, 0};
  auto work = [&](int i) {
    GlContext context;
    Renderer renderer(context);
    for (int repeat = 0; repeat < 30; ++repeat) {
      const cv::Mat labels = renderer.Render(bodies[i], camera, 160, 120).labels;
      mismatches[i] += cv::countNonZero(labels != expected[i]) > 0;
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(mismatches[0], 0);
  EXPECT_EQ(mismatches[1], 0);
}

// The preference sets LP_NUM_THREADS=0 only where the environment is silent:
// a value the user chose stays.
TEST(GlContextTest, RasterizingPreferenceKeepsTheUsersSetting) {
  const char* before = std::getenv("LP_NUM_THREADS");
  const std::string saved = before ? before : "";
  unsetenv("LP_NUM_THREADS");
  PreferRasterizingOnDrawingThreads();
  ASSERT_NE(std::getenv("LP_NUM_THREADS"), nullptr);
  EXPECT_STREQ(std::getenv("LP_NUM_THREADS"), "0");
  setenv("LP_NUM_THREADS", "3", 1);
  PreferRasterizingOnDrawingThreads();
  EXPECT_STREQ(std::getenv("LP_NUM_THREADS"), "3");
  if (before) {
    setenv("LP_NUM_THREADS", saved.c_str(), 1);
  } else {
    unsetenv("LP_NUM_THREADS");
  }
}

}  // namespace
}  // namespace llctrack
