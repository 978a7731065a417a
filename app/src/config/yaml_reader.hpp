#pragma once
/// Strict reading of one YAML mapping into typed fields: every key must be known (an unknown
/// key is an error naming the key, its section and the file), every value must have the
/// expected type and pass its rule. Errors are std::invalid_argument (STYLE.md channel 2).

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace chessarm::app::config {

class Section {
 public:
  /// `path` is the dotted name of this section ("engine"), `file` the file name for messages.
  Section(const YAML::Node& node, std::string path, std::string file);

  /// Reads `key` into `out` when present (the default stays otherwise).
  void get(const std::string& key, double& out);
  void get(const std::string& key, int& out);
  void get(const std::string& key, bool& out);
  void get(const std::string& key, std::string& out);
  void get(const std::string& key, std::vector<double>& out);
  void get(const std::string& key, std::map<std::string, std::string>& out);
  /// A nested section; `fn` reads it. Absent: fn is not called.
  void section(const std::string& key, const std::function<void(Section&)>& fn);
  /// A list of mappings ("tags: [{id: 0, ...}, ...]"); `fn` reads each, named key[i].
  /// Absent: fn is not called. Returns the number of entries read.
  std::size_t list(const std::string& key, const std::function<void(Section&)>& fn);

  /// Throws for any key that no get()/section() call asked for.
  void finish() const;

  /// "engine.elo = 99999 in config.yaml: must be in [500, 3500]"
  [[noreturn]] void error(const std::string& key, const std::string& value,
                          const std::string& rule) const;
  const std::string& path() const { return path_; }

 private:
  YAML::Node find(const std::string& key);

  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::vector<std::string> seen_;
};

}  // namespace chessarm::app::config
