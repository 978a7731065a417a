// chessarm: one binary, one subcommand per job (DESIGN.md, "CLI").
#include <cstdio>
#include <exception>
#include <string>
#include <string_view>

#include "cli/args.hpp"
#include "commands/commands.hpp"

namespace {

void print_help() {
  std::printf("usage: chessarm SUBCOMMAND [options]   (chessarm SUBCOMMAND --help for details)\n\n");
  for (const auto& c : chessarm::app::commands()) std::printf("  %-14s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h") {
    print_help();
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  chessarm::app::Args args(argv + 2, argv + argc);
  for (const auto& c : chessarm::app::commands()) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const chessarm::cli::HelpRequested& help) {
      std::fputs(help.what(), stdout);
      return 0;
    } catch (const chessarm::cli::UsageError& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "error: unknown subcommand '%s' (chessarm --help lists them)\n",
               name.c_str());
  return 2;
}
