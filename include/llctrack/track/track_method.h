// The tracking methods `llctrack track` offers, by name (paper Sec. 4):
//   mht       MhtTracker in the LLC latent space             (track/mht.h)
//   pf        ParticleFilter over all joint angles           (track/particle_filter.h)
//   apf       AnnealedParticleFilter over all joint angles
//   gplvm-pf  ParticleFilter in the GPLVM latent space, poses from the GP mean
#pragma once

#include <string>

namespace llctrack {

enum class TrackMethod { kMht, kParticleFilter, kAnnealedParticleFilter, kGplvmParticleFilter };

// "mht", "pf", "apf", "gplvm-pf".
const char* TrackMethodName(TrackMethod method);
// Throws llctrack::Error "source: unknown tracking method 'x' (expected ...)".
TrackMethod ParseTrackMethod(const std::string& name, const std::string& source);

}  // namespace llctrack
