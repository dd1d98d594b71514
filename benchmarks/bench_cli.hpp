#pragma once
// The command line every benchmark program of deploy/bench shares: `--quick` (short runs for the
// smoke test), `--json FILE` (figures as JSON), everything else passed on to Google Benchmark.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace teleop::bench {

struct Cli {
  std::string json_path;    ///< empty: no JSON
  bool quick = false;
  std::vector<char*> args;  ///< argv for benchmark::Initialize (program name first)
  int argc() const { return static_cast<int>(args.size()); }
};

/// Parses the own flags; nullopt (after a message naming `program`) on a bad one.
inline std::optional<Cli> parse_cli(int argc, char** argv, const char* program) {
  static char quick_min_time[] = "--benchmark_min_time=0.02";
  Cli cli;
  cli.args.push_back(argv[0]);
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      cli.quick = true;
    } else if (std::strcmp(argv[i], "--json") == 0) {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: --json needs a file name\n", program);
        return std::nullopt;
      }
      cli.json_path = argv[++i];
    } else {
      cli.args.push_back(argv[i]);
    }
  }
  if (cli.quick) cli.args.insert(cli.args.begin() + 1, quick_min_time);  // an explicit flag later still wins
  return cli;
}

/// Writes j to path (if not empty); false (after a message) if the file cannot be written.
inline bool write_json(const std::string& path, const nlohmann::json& j, const char* program) {
  if (path.empty()) return true;
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) {
    std::fprintf(stderr, "%s: cannot write %s\n", program, path.c_str());
    return false;
  }
  return true;
}

}  // namespace teleop::bench
