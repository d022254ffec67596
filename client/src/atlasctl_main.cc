// atlasctl: the robot and admin command line of octoatlas. Wires the subcommands (one file
// each) into CLI11 and turns parse failures into exit code 2 with one line on stderr.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "cli_common.h"

namespace {

std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace atlas::client;
  CLI::App app{"atlasctl: upload, query and inspect submaps of an octoatlas server (atlasd)"};
  app.set_version_flag("--version", std::string("atlasctl ") + ATLAS_VERSION);
  app.require_subcommand(1);
  GlobalOptions globals;
  CommandOutcome outcome;
  AddGlobalOptions(app, globals);

  AddUploadCommand(app, globals, outcome);
  AddListCommand(app, globals, outcome);
  AddGetCommand(app, globals, outcome);
  AddDeleteCommand(app, globals, outcome);
  AddRegionCommand(app, globals, outcome);
  AddGridCommand(app, globals, outcome);
  AddRenderCommand(app, globals, outcome);
  AddGraphCommand(app, globals, outcome);
  AddJobsCommand(app, globals, outcome);
  AddStatusCommand(app, globals, outcome);
  AddAlignCommand(app, globals, outcome);
  AddMergeCommand(app, globals, outcome);
  AddTokenCommand(app, outcome);
  AddEdgeCommand(app, globals, outcome);
  AddLinkCommand(app, globals, outcome);
  AddRealignCommand(app, globals, outcome);
  AddAnchorCommand(app, globals, outcome);
  AddBackupCommand(app, globals, outcome);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string where;
    for (const CLI::App* sub : app.get_subcommands()) where = sub->get_name() + ": ";
    std::cerr << "atlasctl: " << where << OneLine(e.what()) << " (see --help)" << std::endl;
    return kExitUsage;
  } catch (const std::exception& e) {
    // Third-party code (OctoMap, Graphviz wrappers) may throw; it still ends as one line.
    std::string where;
    for (const CLI::App* sub : app.get_subcommands()) where = sub->get_name() + ": ";
    std::cerr << "atlasctl: " << where << "INTERNAL: " << OneLine(e.what()) << std::endl;
    return kExitError;
  }
  return outcome.exit_code;
}
