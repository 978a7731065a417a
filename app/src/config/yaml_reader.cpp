#include "config/yaml_reader.hpp"

#include <algorithm>

namespace chessarm::app::config {

Section::Section(const YAML::Node& node, std::string path, std::string file)
    : node_(node), path_(std::move(path)), file_(std::move(file)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw std::invalid_argument((path_.empty() ? std::string("top level") : path_) + " in " +
                                file_ + ": must be a mapping of key: value");
  }
}

YAML::Node Section::find(const std::string& key) {
  seen_.push_back(key);
  if (!node_ || node_.IsNull()) return {};
  return node_[key];
}

void Section::error(const std::string& key, const std::string& value,
                    const std::string& rule) const {
  const std::string name = path_.empty() ? key : path_ + "." + key;
  throw std::invalid_argument(name + " = " + value + " in " + file_ + ": " + rule);
}

namespace {
std::string text_of(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}
}  // namespace

void Section::get(const std::string& key, double& out) {
  YAML::Node n = find(key);
  if (!n) return;
  try {
    out = n.as<double>();
  } catch (const YAML::Exception&) {
    error(key, text_of(n), "must be a number");
  }
}

void Section::get(const std::string& key, int& out) {
  YAML::Node n = find(key);
  if (!n) return;
  try {
    out = n.as<int>();
  } catch (const YAML::Exception&) {
    error(key, text_of(n), "must be an integer");
  }
}

void Section::get(const std::string& key, bool& out) {
  YAML::Node n = find(key);
  if (!n) return;
  try {
    out = n.as<bool>();
  } catch (const YAML::Exception&) {
    error(key, text_of(n), "must be true or false");
  }
}

void Section::get(const std::string& key, std::string& out) {
  YAML::Node n = find(key);
  if (!n) return;
  if (!n.IsScalar()) error(key, text_of(n), "must be a text value");
  out = n.Scalar();
}

void Section::get(const std::string& key, std::vector<double>& out) {
  YAML::Node n = find(key);
  if (!n) return;
  if (!n.IsSequence()) error(key, text_of(n), "must be a list of numbers");
  out.clear();
  for (const auto& item : n) {
    try {
      out.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      error(key, text_of(n), "must be a list of numbers");
    }
  }
}

void Section::get(const std::string& key, std::map<std::string, std::string>& out) {
  YAML::Node n = find(key);
  if (!n) return;
  if (!n.IsMap()) error(key, text_of(n), "must be a mapping of name: value");
  for (const auto& kv : n) {
    if (!kv.second.IsScalar()) error(key, text_of(n), "values must be plain text or numbers");
    out[kv.first.as<std::string>()] = kv.second.Scalar();
  }
}

void Section::section(const std::string& key, const std::function<void(Section&)>& fn) {
  YAML::Node n = find(key);
  if (!n) return;
  Section child(n, path_.empty() ? key : path_ + "." + key, file_);
  fn(child);
  child.finish();
}

std::size_t Section::list(const std::string& key, const std::function<void(Section&)>& fn) {
  YAML::Node n = find(key);
  if (!n) return 0;
  if (!n.IsSequence()) error(key, text_of(n), "must be a list of mappings");
  const std::string name = path_.empty() ? key : path_ + "." + key;
  for (std::size_t i = 0; i < n.size(); ++i) {
    Section child(n[i], name + "[" + std::to_string(i) + "]", file_);
    if (!n[i].IsMap()) error(key + "[" + std::to_string(i) + "]", text_of(n[i]), "must be a mapping");
    fn(child);
    child.finish();
  }
  return n.size();
}

void Section::finish() const {
  if (!node_ || node_.IsNull()) return;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {
      throw std::invalid_argument((path_.empty() ? std::string("top level") : path_) + " in " +
                                  file_ + ": keys must be plain names");
    }
    const std::string key = kv.first.Scalar();
    if (std::find(seen_.begin(), seen_.end(), key) == seen_.end()) {
      const std::string name = path_.empty() ? key : path_ + "." + key;
      throw std::invalid_argument("unknown key '" + name + "' in " + file_);
    }
  }
}

}  // namespace chessarm::app::config
