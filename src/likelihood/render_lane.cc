#include "likelihood/render_lane.h"

#include "llctrack/render/gl_context.h"
#include "llctrack/util/error.h"

namespace llctrack::internal {

RenderLane::RenderLane(const RenderOptions& options, bool shader_chamfer) {
  thread_ = std::thread([this, options, shader_chamfer] { Loop(options, shader_chamfer); });
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return ready_; });
  if (error_) {
    lock.unlock();
    thread_.join();
    std::rethrow_exception(error_);
  }
}

RenderLane::~RenderLane() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !job_pending_; });
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RenderLane::Loop(const RenderOptions& options, bool shader_chamfer) {
  std::unique_ptr<GlContext> context;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<ShaderChamfer> chamfer;
  try {
    context = std::make_unique<GlContext>();
    renderer = std::make_unique<Renderer>(*context, options);
    if (shader_chamfer) chamfer = std::make_unique<ShaderChamfer>(*context);
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    ready_ = true;
    changed_.notify_all();
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  ready_ = true;
  changed_.notify_all();
  while (true) {
    changed_.wait(lock, [this] { return job_pending_ || stop_; });
    if (stop_ && !job_pending_) break;
    lock.unlock();
    std::exception_ptr error;
    try {
      job_(*renderer, chamfer.get());
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    job_pending_ = false;
    changed_.notify_all();
  }
  lock.unlock();
  chamfer.reset();  // GL objects before their context, on this thread
  renderer.reset();
  context.reset();
}

void RenderLane::Start(Job job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    LLCTRACK_CHECK(!job_pending_) << "RenderLane::Start while a job is in flight";
    job_ = std::move(job);
    error_ = nullptr;
    job_pending_ = true;
  }
  changed_.notify_all();
}

void RenderLane::Wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !job_pending_; });
  job_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace llctrack::internal
