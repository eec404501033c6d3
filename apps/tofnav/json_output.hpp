#pragma once
// The one --json convention of every command: `--json` prints the command's JSON to stdout,
// `--json-out FILE` writes it to FILE. Commands that used to take a file after --json
// (`track --json FILE`) keep that spelling working, as a deprecated form.

#include <fstream>
#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace tofnav::app {

struct JsonOutput {
  bool to_stdout = false;  ///< --json
  std::string file;        ///< --json-out FILE (or the deprecated --json FILE)
  bool enabled() const { return to_stdout || !file.empty(); }
};

/// Declares --json and --json-out on `cmd`; `what` says what the JSON holds ("one object per
/// frame"). With `legacy_file_value`, `--json FILE` is still taken as --json-out FILE.
void add_json_options(CLI::App& cmd, JsonOutput& out, const std::string& what,
                      bool legacy_file_value = false);

/// Writes JSON text to stdout and/or the file of a JsonOutput, flushed line by line.
class JsonWriter {
 public:
  /// Opens the file; throws CommandError when it cannot be written.
  explicit JsonWriter(const JsonOutput& output);
  bool enabled() const { return to_stdout_ || file_.is_open(); }
  /// `text` and a newline.
  void write(const std::string& text);

 private:
  bool to_stdout_ = false;
  std::ofstream file_;
};

}  // namespace tofnav::app
