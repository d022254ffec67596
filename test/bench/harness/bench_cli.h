// Command-line pieces shared by the two benchmark tools (CLI11).
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>
#include <regex>
#include <string>

namespace atlas::bench {

// Refuses a --filter that std::regex cannot compile (it would throw later, mid-run).
inline CLI::Validator RegexCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          std::regex compiled(text);
        } catch (const std::regex_error&) {
          return "not a regular expression: " + text;
        }
        return {};
      },
      "REGEX");
}

// Parses argv. Returns -1 to go on, else the exit code: 0 after --help, 2 for a usage error
// (the reason on one stderr line).
inline int ParseCommandLine(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << " (see --help)\n";
    return 2;
  }
  return -1;
}

}  // namespace atlas::bench
