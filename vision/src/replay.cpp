#include "chessarm/vision/replay.hpp"

#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "chessarm/vision/board_location.hpp"
#include "chessarm/vision/image_io.hpp"
#include "chessarm/vision/opencv_yaml.hpp"
#include "replay_loop.hpp"

namespace chessarm::vision {
namespace fs = std::filesystem;

using detail::parse_piece;

Expected<ReplayManifest, ReplayError> load_manifest(const std::string& dir) {
  const std::string path = (fs::path(dir) / "manifest.yaml").string();
  if (!fs::exists(path)) {
    return fail(ReplayErrorCode::kManifest, path + ": no manifest (a replay folder holds "
                                                   "manifest.yaml and the frames)");
  }
  auto doc = OpenCvYaml::load(path);
  if (!doc) return fail(ReplayErrorCode::kManifest, path + ": " + doc.error());
  const auto bad = [&](const std::string& message) {
    return fail(ReplayErrorCode::kManifest, path + ": " + message);
  };
  ReplayManifest m;
  auto start_fen = doc->text("start_fen");
  if (!start_fen) return bad(start_fen.error());
  m.start_fen = *start_fen;
  for (auto [key, target] : {std::pair{"name", &m.name}, std::pair{"camera", &m.camera_file},
                             std::pair{"board_corners_px", &m.board_corners_px},
                             std::pair{"classifier", &m.classifier}}) {
    if (!doc->has(key)) continue;
    auto v = doc->text(key);
    if (!v) return bad(v.error());
    *target = *v;
  }
  double stable = m.stable_frames;
  for (auto [key, target] :
       {std::pair{"square_size_m", &m.square_size_m}, std::pair{"border_width_m", &m.border_width_m},
        std::pair{"quad_decimate", &m.quad_decimate}, std::pair{"stable_frames", &stable}}) {
    if (!doc->has(key)) continue;
    auto v = doc->real(key);
    if (!v) return bad(v.error());
    *target = *v;
  }
  if (stable != std::floor(stable) || stable < 2 || stable > 10) {
    std::ostringstream v;
    v << stable;
    return bad("stable_frames = " + v.str() + ": must be an integer in [2, 10]");
  }
  m.stable_frames = static_cast<int>(stable);
  if (!m.classifier.empty() && !parse_reader_classifier(m.classifier)) {
    return bad("classifier '" + m.classifier + "': must be renderer or set");
  }
  if (!m.board_corners_px.empty()) {
    auto px = parse_corners(m.board_corners_px);
    if (!px) return bad("board_corners_px: " + px.error().message);
  }
  for (auto [key, target] : {std::pair{"frames", &m.frames}, std::pair{"promotions", &m.promotions},
                             std::pair{"expected_uci", &m.expected_uci}}) {
    auto v = doc->list(key);
    if (!v) return bad(v.error());
    for (const std::string& item : *v) {
      // OpenCV's writer cannot escape a double quote: such an entry would not load back the same.
      if (item.find('"') != std::string::npos) {
        return bad(std::string(key) + " entry '" + item + "': must not contain a double quote");
      }
    }
    *target = std::move(*v);
  }
  if (m.frames.empty()) {
    return fail(ReplayErrorCode::kManifest, path + ": key 'frames' is missing or empty");
  }
  for (const auto& p : m.promotions) {
    if (!parse_piece(p)) {
      std::string message = path;
      message.append(": promotions entry '").append(p).append("': must be q, r, b or n");
      return fail(ReplayErrorCode::kManifest, std::move(message));
    }
  }
  if (!board::Position::from_fen(m.start_fen)) {
    return fail(ReplayErrorCode::kManifest,
                path + ": start_fen: " + board::Position::from_fen(m.start_fen).error().message);
  }
  return m;
}

Status<ReplayError> save_manifest(const std::string& dir, const ReplayManifest& m) {
  const std::string path = (fs::path(dir) / "manifest.yaml").string();
  try {
    cv::FileStorage out(path, cv::FileStorage::WRITE);
    if (!out.isOpened()) return fail(ReplayErrorCode::kManifest, path + ": cannot be written");
    // cv::write, not <<, for free text: operator<< takes a value that begins with '[', ']',
    // '{' or '}' as a structure bracket, and the save fails (found by fuzz_manifest).
    cv::write(out, "name", m.name);
    cv::write(out, "camera", m.camera_file);
    if (!m.board_corners_px.empty()) cv::write(out, "board_corners_px", m.board_corners_px);
    if (!m.classifier.empty()) cv::write(out, "classifier", m.classifier);
    out << "start_fen" << m.start_fen << "square_size_m" << m.square_size_m
        << "border_width_m" << m.border_width_m << "quad_decimate" << m.quad_decimate << "stable_frames" << m.stable_frames;
    out << "frames" << m.frames;
    out << "promotions" << m.promotions;
    out << "expected_uci" << m.expected_uci;
  } catch (const cv::Exception& e) {
    return fail(ReplayErrorCode::kManifest, path + ": " + e.what());
  }
  return {};
}

Expected<ReplayResult, ReplayError> replay(
    const std::string& dir, const std::function<void(const ReplayMove&)>& on_move,
    const std::function<void(int, const FrameResult&)>& on_frame) {
  auto manifest = load_manifest(dir);
  if (!manifest) return fail(manifest.error().code, manifest.error().message);
  detail::LoopSetup setup;
  if (!manifest->board_corners_px.empty()) setup.corners = parse_corners(manifest->board_corners_px).value();
  const std::string camera_path = (fs::path(dir) / manifest->camera_file).string();
  auto camera = CameraModel::load(camera_path);
  // With the corners given no intrinsics are needed: a missing camera file is not an error.
  if (!camera && !setup.corners) return fail(ReplayErrorCode::kCamera, camera.error().message);
  if (camera) setup.camera = *camera;

  ReplayResult result;
  result.manifest = *manifest;
  result.start = board::Position::from_fen(manifest->start_fen).value();
  board::BoardGeometry geometry;
  geometry.square_size_m = manifest->square_size_m;
  geometry.border_width_m = manifest->border_width_m;
  geometry.tags = board::BoardGeometry::default_tags(geometry.square_size_m,
                                                     geometry.border_width_m, 0.025);
  try {
    geometry.validate();
  } catch (const std::invalid_argument& e) {
    return fail(ReplayErrorCode::kManifest, dir + "/manifest.yaml: " + e.what());
  }
  setup.start = result.start;
  setup.geometry = geometry;
  setup.options.tags.quad_decimate = manifest->quad_decimate;
  setup.options.stability.window = manifest->stable_frames;
  setup.promotions = manifest->promotions;
  if (!manifest->classifier.empty()) setup.classifier = parse_reader_classifier(manifest->classifier);
  setup.event = manifest->name.empty() ? "chessarm replay" : manifest->name;
  setup.site = "chessarm replay " + dir;
  const auto& frames = manifest->frames;
  const detail::FrameSource source = [&](int i, cv::Mat* frame, std::string* label,
                                         std::string* error) {
    const auto k = static_cast<size_t>(i);
    if (k >= frames.size()) return detail::FrameRead::kEnd;
    *label = frames[k];
    auto decoded = read_image((fs::path(dir) / frames[k]).string());
    if (!decoded) {
      *error = "cannot be read as an image: " + decoded.error();
      return detail::FrameRead::kError;
    }
    *frame = std::move(*decoded);
    return detail::FrameRead::kFrame;
  };
  detail::run_replay(setup, source, on_move, on_frame, &result);
  return result;
}

SceneDescription jittered_scene(const board::Position& position,
                                const board::BoardGeometry& geometry, double jitter_m,
                                uint64_t seed) {
  SceneDescription scene = SceneDescription::from_position(position, geometry);
  if (jitter_m <= 0) return scene;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& p : scene.pieces) {
    const double r = jitter_m * std::sqrt(u(rng)), a = 2 * M_PI * u(rng);
    p.x_m += r * std::cos(a);
    p.y_m += r * std::sin(a);
  }
  return scene;
}

Status<ReplayError> record_game(const std::string& dir, const board::Position& start,
                                const std::vector<std::string>& moves_uci,
                                const RecordOptions& options) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(ReplayErrorCode::kManifest, dir + ": " + ec.message());
  ReplayManifest m;
  m.name = options.name;
  m.start_fen = start.to_fen();
  m.square_size_m = options.geometry.square_size_m;
  m.border_width_m = options.geometry.border_width_m;
  m.quad_decimate = options.quad_decimate;
  m.stable_frames = std::max(2, options.frames_per_ply);
  auto saved = options.camera.save((fs::path(dir) / m.camera_file).string());
  if (!saved) return fail(ReplayErrorCode::kCamera, saved.error().message);

  std::vector<board::Position> positions = {start};
  for (const auto& u : moves_uci) {
    auto mv = board::parse_uci(positions.back(), u);
    if (!mv) {
      throw std::invalid_argument("record_game: move '" + u + "' in " +
                                  positions.back().to_fen() + ": " + mv.error().message);
    }
    if (mv->promotion) m.promotions.emplace_back(1, u.back());
    m.expected_uci.push_back(u);
    positions.push_back(positions.back().play(*mv));
  }
  Renderer renderer;
  const std::string ext = options.jpeg_quality > 0 ? ".jpg" : ".png";
  std::vector<int> params;
  if (options.jpeg_quality > 0) params = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
  int frame = 0;
  for (size_t ply = 0; ply < positions.size(); ++ply) {
    SceneDescription scene = jittered_scene(positions[ply], options.geometry,
                                            options.placement_jitter_m, 1000 + ply);
    std::vector<SceneDescription> shots;
    if (options.hand_every > 0 && ply > 0 && ply % static_cast<size_t>(options.hand_every) == 0) {
      SceneDescription hand = scene;
      Occluder o;
      const double L = options.geometry.outer_size_m();
      const auto slot = static_cast<double>((ply * 37) % 10);
      o.p_B_palm = Eigen::Vector3d(0.3 * L + 0.4 * L * slot / 10.0, 0.35 * L, 0.12);
      hand.occluder = o;
      shots.push_back(hand);
    }
    for (int k = 0; k < options.frames_per_ply; ++k) shots.push_back(scene);
    for (const auto& s : shots) {
      RenderOptions ro = options.render;
      ro.seed = options.render.seed + static_cast<uint64_t>(frame) * 7919;
      const cv::Mat img = renderer.render(s, options.camera, options.X_CB, ro);
      char name[32];
      std::snprintf(name, sizeof name, "%03d%s", frame, ext.c_str());
      if (!cv::imwrite((fs::path(dir) / name).string(), img, params)) {
        return fail(ReplayErrorCode::kFrame, std::string("cannot write ") + name);
      }
      m.frames.emplace_back(name);
      ++frame;
    }
  }
  return save_manifest(dir, m);
}

}  // namespace chessarm::vision
