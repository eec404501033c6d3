#include "json_output.hpp"

#include <cstdio>

#include <CLI/CLI.hpp>

#include "command.hpp"

namespace tofnav::app {

void add_json_options(CLI::App& cmd, JsonOutput& out, const std::string& what,
                      bool legacy_file_value) {
  if (legacy_file_value) {
    // `--json` alone: stdout; `--json FILE` (deprecated, before --json-out existed): a file.
    auto legacy = std::make_shared<std::string>();
    cmd.add_option("--json", *legacy,
                   "Print JSON to stdout: " + what +
                       " (deprecated: --json FILE writes FILE, use --json-out FILE)")
        ->expected(0, 1)
        ->each([&out, legacy](const std::string& value) {
          if (value.empty()) {
            out.to_stdout = true;
          } else {
            out.file = value;
          }
        });
    // `each` is not called for a flag given without a value: the count says it was given.
    cmd.callback([&cmd, &out] {
      if (cmd.count("--json") > 0 && out.file.empty()) out.to_stdout = true;
    });
  } else {
    cmd.add_flag("--json", out.to_stdout, "Print JSON to stdout: " + what);
  }
  cmd.add_option("--json-out", out.file, "Write the JSON to this file instead (" + what + ")");
}

JsonWriter::JsonWriter(const JsonOutput& output) : to_stdout_(output.to_stdout) {
  if (output.file.empty()) return;
  file_.open(output.file);
  if (!file_) throw CommandError{output.file + ": cannot open for writing"};
}

void JsonWriter::write(const std::string& text) {
  if (to_stdout_) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fputc('\n', stdout);
    std::fflush(stdout);
  }
  if (file_.is_open()) file_ << text << '\n' << std::flush;
}

}  // namespace tofnav::app
