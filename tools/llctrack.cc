// llctrack: monocular 3-D tracking of walking people with a coordinated
// mixture of factor analyzers (Li, Yang, Sclaroff, Tian).
#include <cstdio>
#include <exception>

#include "commands.h"
#include "llctrack/util/error.h"
#include "llctrack/util/signals.h"

int main(int argc, char** argv) {
  CLI::App app{
      "llctrack: track the 3-D pose of a walking person from one calibrated camera.\n"
      "Learn a latent walking model from motion capture, synthesise test videos,\n"
      "track with a multiple hypothesis tracker in the latent space, and evaluate."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "llctrack 0.1.0");
  llctrack::tools::AddLearnCommand(app);
  llctrack::tools::AddEvalCommand(app);
  llctrack::tools::AddExperimentCommand(app);
  llctrack::tools::AddOverlayCommand(app);
  llctrack::tools::AddSynthCommand(app);
  llctrack::tools::AddLikelihoodCompareCommand(app);
  llctrack::tools::AddTrackCommand(app);
  llctrack::tools::AddCameraImportCommand(app);
  llctrack::tools::AddBackgroundCommand(app);

  llctrack::InstallTerminationHandlers();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return llctrack::kUserErrorExitCode;
  } catch (const llctrack::Error& e) {
    std::fprintf(stderr, "llctrack: error: %s\n", e.what());
    return llctrack::kUserErrorExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "llctrack: error: %s\n", e.what());
    return llctrack::kUserErrorExitCode;
  }
  return 0;
}
