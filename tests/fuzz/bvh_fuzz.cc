// Fuzzes ReadBvh (and WriteBvh on what it accepts): any input must parse or
// throw llctrack::Error — no crash, hang, leak or undefined behaviour.
#include <cstdio>
#include <string>

#include "fuzz_input.h"
#include "llctrack/mocap/bvh.h"
#include "llctrack/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  llctrack::fuzz::FuzzInputFile file(data, size, ".bvh");
  try {
    const llctrack::Motion motion = llctrack::ReadBvh(file.path());
    if (motion.NumFrames() <= 4 && motion.skeleton.joints.size() <= 64) {
      const std::string out = file.path() + ".out.bvh";
      llctrack::WriteBvh(out, motion);
      std::remove(out.c_str());
    }
  } catch (const llctrack::Error&) {
  }
  return 0;
}
