// A second drawing thread for the raster likelihood: its own OpenGL context
// and renderer, created, used and destroyed on a thread of its own, which
// draws the render passes it is handed while the caller draws others.
//
// Internal to the likelihood module. Why: llvmpipe runs a draw call's vertex
// work on the calling thread, so one context keeps one core busy and the
// second idle however many threads the CPU stages get; two contexts on two
// threads draw concurrently (render/gl_context.h). A tile's pixels do not
// depend on which context drew it (the same rasteriser and state).
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>

#include "likelihood/shader_chamfer.h"
#include "llctrack/render/renderer.h"

namespace llctrack::internal {

class RenderLane {
 public:
  // Starts the thread, which makes its GlContext and Renderer, and with
  // shader_chamfer its ShaderChamfer; throws llctrack::Error (the thread's
  // own) when it cannot.
  explicit RenderLane(const RenderOptions& options, bool shader_chamfer = false);
  // Waits for a job in flight, then ends the thread (its GL objects first).
  ~RenderLane();
  RenderLane(const RenderLane&) = delete;
  RenderLane& operator=(const RenderLane&) = delete;

  // Runs job(renderer, chamfer) on the lane's thread (chamfer is null
  // without shader_chamfer); returns at once. One job at a time: Start again
  // only after Wait.
  using Job = std::function<void(Renderer&, ShaderChamfer*)>;
  void Start(Job job);
  // Blocks until the job has run; rethrows what it threw.
  void Wait();

 private:
  void Loop(const RenderOptions& options, bool shader_chamfer);

  std::mutex mutex_;
  std::condition_variable changed_;
  Job job_;
  bool job_pending_ = false;
  bool ready_ = false;  // the thread made its renderer (or failed to)
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace llctrack::internal
