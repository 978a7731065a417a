#include "chessarm/vision/opencv_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace chessarm::vision {

struct OpenCvYaml::Impl {
  YAML::Node root;
};

namespace {

constexpr std::size_t kMaxFileBytes = 1 << 20;

Unexpected<std::string> error(std::string message) {
  return Unexpected<std::string>(std::move(message));
}

std::string quoted(std::string_view key) { return "'" + std::string(key) + "'"; }

Expected<double, std::string> to_real(const YAML::Node& n, const std::string& what) {
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    return error(what + " must be a finite number");
  }
  return v;
}

/// Scalars from these files name files, FENs and methods: control characters (a NUL above
/// all) and outer spaces would not survive cv::FileStorage's writer and are never meant.
Expected<std::string, std::string> to_text(const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) return error(what + " must be a string");
  const std::string& v = n.Scalar();
  for (const char c : v) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) {
      return error(what + " contains a control character");
    }
  }
  // cv::FileStorage writes such a string unquoted, and YAML drops the space on reading.
  if (!v.empty() && (v.front() == ' ' || v.back() == ' ')) {
    return error(what + " begins or ends with a space");
  }
  return v;
}

/// yaml-cpp throws on most queries of a node that does not exist; every accessor checks
/// IsDefined() first, and this catches what is left (a conversion of a strange node).
template <class F>
auto guarded(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const YAML::Exception& e) {
    return error(what + ": " + e.msg);
  }
}

}  // namespace

Expected<OpenCvYaml, std::string> OpenCvYaml::load(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) return error("cannot be opened for reading");
  if (bytes > kMaxFileBytes) return error("larger than 1 MiB: not a calibration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return error("cannot be opened for reading");
  std::string text(static_cast<std::size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse(text);
}

Expected<OpenCvYaml, std::string> OpenCvYaml::parse(std::string_view text) {
  std::string body(text);
  // FileStorage's header "%YAML:1.0" is not a valid YAML directive; blank it (keeping the
  // line count, so yaml-cpp's line numbers stay right).
  if (body.rfind("%YAML", 0) == 0) {
    const std::size_t eol = body.find('\n');
    body.replace(0, eol == std::string::npos ? body.size() : eol, "");
  }
  auto impl = std::make_shared<Impl>();
  try {
    impl->root = YAML::Load(body);
  } catch (const YAML::Exception& e) {
    return error("not valid YAML (line " + std::to_string(e.mark.line + 1) + ": " + e.msg + ")");
  }
  if (!impl->root.IsMap()) return error("not a YAML mapping of keys to values");
  return OpenCvYaml(std::move(impl));
}

bool OpenCvYaml::has(std::string_view key) const {
  try {
    const YAML::Node n = impl_->root[std::string(key)];
    return n.IsDefined() && !n.IsNull();
  } catch (const YAML::Exception&) {
    return false;
  }
}

Expected<int, std::string> OpenCvYaml::integer(std::string_view key) const {
  return guarded(quoted(key), [&]() -> Expected<int, std::string> {
    const YAML::Node n = impl_->root[std::string(key)];
    if (!n.IsDefined() || n.IsNull()) return error("missing key " + quoted(key));
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
      return error(quoted(key) + " must be an integer");
    }
    return v;
  });
}

Expected<double, std::string> OpenCvYaml::real(std::string_view key) const {
  return guarded(quoted(key), [&]() -> Expected<double, std::string> {
    const YAML::Node n = impl_->root[std::string(key)];
    if (!n.IsDefined() || n.IsNull()) return error("missing key " + quoted(key));
    return to_real(n, quoted(key));
  });
}

Expected<std::string, std::string> OpenCvYaml::text(std::string_view key) const {
  return guarded(quoted(key), [&]() -> Expected<std::string, std::string> {
    const YAML::Node n = impl_->root[std::string(key)];
    if (!n.IsDefined() || n.IsNull()) return error("missing key " + quoted(key));
    return to_text(n, quoted(key));
  });
}

Expected<std::vector<std::string>, std::string> OpenCvYaml::list(std::string_view key) const {
  return guarded(quoted(key), [&]() -> Expected<std::vector<std::string>, std::string> {
    const YAML::Node n = impl_->root[std::string(key)];
    std::vector<std::string> out;
    if (!n.IsDefined() || n.IsNull()) return out;
    if (!n.IsSequence()) return error(quoted(key) + " must be a list");
    for (std::size_t i = 0; i < n.size(); ++i) {
      auto v = to_text(n[i], quoted(key) + " entry " + std::to_string(i + 1));
      if (!v) return error(v.error());
      out.push_back(std::move(*v));
    }
    return out;
  });
}

Expected<cv::Mat, std::string> OpenCvYaml::matrix(std::string_view key, int max_elements) const {
  return guarded(quoted(key), [&]() -> Expected<cv::Mat, std::string> {
    const YAML::Node n = impl_->root[std::string(key)];
    if (!n.IsDefined() || n.IsNull()) return error("missing key " + quoted(key));
    int rows = 1, cols = 0;
    if (n.IsMap()) {
      const YAML::Node r = n["rows"], c = n["cols"];
      if (!r.IsDefined() || !c.IsDefined() || !r.IsScalar() || !c.IsScalar() ||
          !YAML::convert<int>::decode(r, rows) || !YAML::convert<int>::decode(c, cols)) {
        return error(quoted(key) + ": rows and cols must be integers");
      }
      if (rows < 0 || cols < 0 || static_cast<long long>(rows) * cols > max_elements) {
        return error(quoted(key) + " is " + std::to_string(rows) + "x" + std::to_string(cols) +
                     ": at most " + std::to_string(max_elements) + " entries");
      }
    }
    const YAML::Node data = n.IsMap() ? n["data"] : n;
    const bool no_data = !data.IsDefined() || data.IsNull();
    if (n.IsMap() && rows * cols == 0 && no_data) return cv::Mat();
    if (no_data || !data.IsSequence()) {
      return error(quoted(key) + ": data must be a list of numbers");
    }
    if (!n.IsMap()) {
      if (data.size() > static_cast<std::size_t>(max_elements)) {
        return error(quoted(key) + " has " + std::to_string(data.size()) + " entries: at most " +
                     std::to_string(max_elements));
      }
      cols = static_cast<int>(data.size());
    }
    if (data.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
      return error(quoted(key) + " declares " + std::to_string(rows) + "x" + std::to_string(cols) +
                   " but holds " + std::to_string(data.size()) + " numbers");
    }
    if (rows * cols == 0) return cv::Mat();
    cv::Mat m(rows, cols, CV_64F);
    for (int i = 0; i < rows * cols; ++i) {
      auto v = to_real(data[static_cast<std::size_t>(i)],
                       quoted(key) + " entry " + std::to_string(i + 1));
      if (!v) return error(v.error());
      m.at<double>(i / cols, i % cols) = *v;
    }
    return m;
  });
}

}  // namespace chessarm::vision
