// chessarm vision locate|squares|move: the perception pipeline on image files.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/image_io.hpp"
#include "chessarm/vision/move_inference.hpp"
#include "chessarm/vision/squares.hpp"
#include "chessarm/vision/tags.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"
#include "commands/vision_location.hpp"
#include "commands/vision_reference.hpp"
#include "config/app_config.hpp"

namespace chessarm::app {
namespace {

constexpr const char* kDefaultCamera = "assets/cameras/sim_1280x720.yaml";

struct Common {
  vision::CameraModel camera;
  board::BoardGeometry geometry;
  vision::TagDetectorOptions tags;
  vision::PoseOptions pose;
};

void declare_common(cli::ArgParser& p) {
  p.option("camera", "CAM.yaml", "camera intrinsics (OpenCV FileStorage)", kDefaultCamera)
      .option("decimate", "F", "AprilTag quad_decimate", "2")
      .option("min-tags", "N", "minimum accepted tags for a pose", "2")
      .option("min-margin", "M", "minimum AprilTag decision margin", "25")
      .flag("json", "machine-readable output");
}

// Returns 0 or an exit code (message printed).
int load_common(const cli::ArgParser& p, Common* c) {
  const std::string cam_path = resolve_data_path(p.get_or("camera", kDefaultCamera));
  auto cam = vision::CameraModel::load(cam_path);
  if (!cam) {
    std::fprintf(stderr, "error: vision: %s\n", cam.error().message.c_str());
    return 2;
  }
  c->camera = *cam;
  c->tags.quad_decimate = p.get_double("decimate").value_or(2.0);
  c->tags.min_decision_margin = p.get_double("min-margin").value_or(25.0);
  c->pose.min_tags = static_cast<int>(p.get_int("min-tags").value_or(2));
  c->tags.validate();
  c->pose.validate();
  return 0;
}

// `expected`: the size the image must have (a reference frame: that of the image), or none.
int load_image(const std::string& path, cv::Mat* img, std::optional<cv::Size> expected = {}) {
  auto decoded = vision::read_image(path);
  if (!decoded) {
    std::fprintf(stderr, "error: vision: image '%s': %s\n", path.c_str(), decoded.error().c_str());
    return 2;
  }
  *img = std::move(*decoded);
  if (expected && (img->cols != expected->width || img->rows != expected->height)) {
    std::fprintf(stderr, "error: vision: image '%s' is %dx%d but the first image is %dx%d (the "
                 "camera is fixed)\n", path.c_str(), img->cols, img->rows, expected->width,
                 expected->height);
    return 2;
  }
  return 0;
}

nlohmann::json pose_json(const vision::BoardPose& pose) {
  const Eigen::Matrix4d T = pose.X_CB.matrix();
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) m.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  nlohmann::json rej = nlohmann::json::array();
  for (const auto& r : pose.rejected) rej.push_back({{"id", r.id}, {"reason", r.reason}});
  return {{"X_CB", m},        {"tags_used", pose.tags_used}, {"rms_error_px", pose.rms_error_px},
          {"max_error_px", pose.max_error_px}, {"manual", pose.manual}, {"rejected", rej}};
}

void print_pose(const vision::BoardPose& pose) {
  const Eigen::Vector3d t = pose.X_CB.translation() * 1000.0;
  const Eigen::AngleAxisd aa(pose.X_CB.linear());
  std::printf("board pose X_CB: translation [%.1f, %.1f, %.1f] mm, rotation %.2f deg about "
              "[%.3f, %.3f, %.3f]\n",
              t.x(), t.y(), t.z(), aa.angle() * 180.0 / M_PI, aa.axis().x(), aa.axis().y(),
              aa.axis().z());
  if (pose.manual) {
    std::printf("from 4 manual corners\n");
  } else {
    std::printf("tags used (%zu):", pose.tags_used.size());
    for (int id : pose.tags_used) std::printf(" %d", id);
    std::printf("\n");
  }
  std::printf("reprojection error: rms %.2f px, max %.2f px\n", pose.rms_error_px,
              pose.max_error_px);
  for (const auto& r : pose.rejected) std::printf("rejected: %s\n", r.reason.c_str());
}

LocateInputs locate_inputs(const Common& c, std::string placement = {}) {
  return {c.camera, c.geometry, c.tags, c.pose, std::move(placement)};
}

// Board location (vision_location.hpp), then the camera + pose the renderer classifier needs;
// `note` says when that camera is estimated (for the renderer classifier's output).
int get_pose(const cli::ArgParser& p, const Common& c, const cv::Mat& img,
             const std::string& placement, vision::CameraModel* cam, vision::BoardPose* pose,
             vision::BoardLocation* loc, std::string* note) {
  vision::TagDetections dets;
  const LocateInputs in = locate_inputs(c, placement);
  if (int rc = locate_from_args(p, in, img, true, loc, &dets)) return rc;
  const vision::ClassifierPose cp = vision::classifier_pose(*loc, c.camera, c.geometry, img.size());
  *cam = cp.camera;
  pose->X_CB = cp.X_CB;
  pose->manual = loc->source != vision::LocationSource::kTags;
  if (cp.estimated) *note = "note: vision: " + cp.note + "\n";
  return 0;
}

// 64 characters a1..h8 of a FEN's pieces ('.' empty).
std::string placement_of(const board::Position& pos) {
  std::string s(64, '.');
  for (int i = 0; i < 64; ++i) {
    if (const auto pc = pos.piece_on(board::Square(i))) s[static_cast<size_t>(i)] = pc->to_char();
  }
  return s;
}

int run_locate(const Args& args) {
  cli::ArgParser p("vision locate",
                   "find where the board is in an image: the AprilTags (all tag corners in one "
                   "PnP), else the 8x8 grid; or --corners");
  p.positional("IMAGE", "camera image");
  declare_common(p);
  declare_location_options(p);
  p.option("fen", "FEN", "position shown (decides which grid corner is a1 from the pieces)");
  p.option("overlay", "OUT.png", "write the image with the grid, a1 and (tags) the board axes drawn");
  p.parse(args);
  Common c;
  if (int rc = load_common(p, &c)) return rc;
  std::string placement;
  if (p.has("fen")) {
    auto pos = board::Position::from_fen(*p.get("fen"));
    if (!pos) {
      std::fprintf(stderr, "error: vision locate: --fen: %s\n", pos.error().message.c_str());
      return 2;
    }
    placement = placement_of(*pos);
  }
  cv::Mat img;
  if (int rc = load_image(*p.get("IMAGE"), &img)) return rc;
  vision::BoardLocation loc;
  vision::TagDetections dets;
  vision::BoardPose pose;
  if (int rc = locate_from_args(p, locate_inputs(c, placement), img, false, &loc, &dets, &pose)) {
    return rc;
  }
  const bool tags = loc.source == vision::LocationSource::kTags;
  if (p.has("overlay")) {
    cv::Mat out = img.clone();
    if (tags) {
      std::vector<cv::Point3d> grid;
      for (int j = 0; j <= 8; ++j) {
        for (int i = 0; i <= 8; ++i) grid.push_back(vision::board_squares_to_B({double(i), double(j)}, c.geometry));
      }
      vision::draw_pose_overlay(out, c.camera, pose, dets, grid, 8, 0.1);
    } else {
      draw_location(out, loc);
    }
    if (!cv::imwrite(*p.get("overlay"), out)) {
      std::fprintf(stderr, "error: vision: cannot write '%s'\n", p.get("overlay")->c_str());
      return 1;
    }
  }
  if (p.has("json")) {
    nlohmann::json j = location_json(loc);
    if (tags) j.update(pose_json(pose));
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_location(loc);
    if (tags) print_pose(pose);
  }
  return 0;
}

int run_squares(const Args& args) {
  cli::ArgParser p("vision squares",
                   "read the 64 squares (empty / white / black) from an image");
  p.positional("IMAGE", "camera image");
  declare_common(p);
  declare_location_options(p);
  declare_reference_options(p);
  p.option("rectified", "OUT.png", "write the top-down rectified board image");
  p.parse(args);
  Common c;
  if (int rc = load_common(p, &c)) return rc;
  cv::Mat img;
  if (int rc = load_image(*p.get("IMAGE"), &img)) return rc;
  std::optional<board::Position> ref_pos;
  if (p.has("reference") && p.has("reference-fen")) {
    auto pos = board::Position::from_fen(*p.get("reference-fen"));
    if (!pos) {
      std::fprintf(stderr, "error: vision squares: --reference-fen: %s\n",
                   pos.error().message.c_str());
      return 2;
    }
    ref_pos = *pos;
  }
  vision::BoardPose pose;
  vision::CameraModel cam;
  vision::BoardLocation loc;
  std::string note;
  if (int rc = get_pose(p, c, img, "", &cam, &pose, &loc, &note)) {
    return rc;
  }
  const auto classifier = classifier_from_args(p, "vision squares", loc, false);
  if (!classifier) return 2;
  vision::SquareObservations obs;
  if (*classifier == vision::ReaderClassifier::kSet) {
    const vision::BoardView view = board_view_of(loc, c.camera, c.geometry, img.size());
    vision::SetModel model;
    if (int rc = learn_reference(p, "vision squares", img.size(), view, nullptr, {}, &model)) {
      return rc;
    }
    auto read = model.classify(img, view);
    if (!read) {
      std::fprintf(stderr, "error: vision squares: %s\n", read.error().message.c_str());
      return 1;
    }
    obs = *read;
  } else {
    if (p.has("reference") != p.has("reference-fen")) {
      std::fprintf(stderr, "error: vision squares: --reference and --reference-fen go together\n");
      return 2;
    }
    std::optional<vision::SquareReference> ref;
    if (ref_pos) {
      cv::Mat rimg;
      if (int rc = load_image(*p.get("reference"), &rimg, img.size())) return rc;
      ref = vision::make_reference(rimg, cam, pose.X_CB, c.geometry, *ref_pos);
    }
    std::fputs(note.c_str(), stderr);
    obs = vision::observe_squares(img, cam, pose.X_CB, c.geometry, ref ? &*ref : nullptr);
  }
  if (p.has("rectified")) {
    const cv::Mat top = vision::rectified_board(img, cam, pose.X_CB, c.geometry);
    if (!cv::imwrite(*p.get("rectified"), top)) {
      std::fprintf(stderr, "error: vision: cannot write '%s'\n", p.get("rectified")->c_str());
      return 1;
    }
  }
  if (p.has("json")) {
    nlohmann::json sq = nlohmann::json::object();
    for (int i = 0; i < 64; ++i) {
      const auto& o = obs.squares[static_cast<size_t>(i)];
      sq[board::Square(i).to_string()] = {{"state", std::string(1, vision::to_char(o.state))},
                                          {"confidence", o.confidence},
                                          {"visible", o.visible_fraction}};
    }
    std::printf("%s\n", nlohmann::json{{"squares", obs.to_string()}, {"per_square", sq},
                                       {"pose", pose_json(pose)}, {"location", location_json(loc)}}
                            .dump(2)
                            .c_str());
  } else {
    std::printf("%s%s\n", obs.diagram().c_str(), obs.to_string().c_str());
    std::string unsure;
    for (int i = 0; i < 64; ++i) {
      if (obs.squares[static_cast<size_t>(i)].confidence < 0.3) {
        unsure += " " + board::Square(i).to_string();
      }
    }
    if (!unsure.empty()) std::printf("unreadable (confidence < 0.3):%s\n", unsure.c_str());
  }
  return 0;
}

int run_move(const Args& args) {
  cli::ArgParser p("vision move",
                   "infer the move played between two images of the board (before, after)");
  p.positional("BEFORE", "image with the board in --fen").positional("AFTER", "image after the move");
  declare_common(p);
  declare_location_options(p);
  p.option("fen", "FEN", "position shown in BEFORE (side to move = who moved)");
  p.option("promotion", "q|r|b|n", "piece chosen for a promotion (asked otherwise)");
  declare_reference_options(p);
  p.parse(args);
  if (!p.has("fen")) throw cli::UsageError("vision move: --fen FEN is required");
  auto pos = board::Position::from_fen(*p.get("fen"));
  if (!pos) {
    std::fprintf(stderr, "error: vision move: --fen: %s\n", pos.error().message.c_str());
    return 2;
  }
  Common c;
  if (int rc = load_common(p, &c)) return rc;
  cv::Mat before, after;
  if (int rc = load_image(*p.get("BEFORE"), &before)) return rc;
  if (int rc = load_image(*p.get("AFTER"), &after, before.size())) return rc;
  vision::BoardPose pose;
  vision::CameraModel cam;
  vision::BoardLocation loc;
  std::string note;
  if (int rc = get_pose(p, c, before, placement_of(*pos), &cam, &pose, &loc, &note)) return rc;
  const auto classifier = classifier_from_args(p, "vision move", loc, true);
  if (!classifier) return 2;
  // The camera is fixed between the two frames: the location in BEFORE serves both (a hand or
  // a piece in AFTER may hide tags or grid corners).
  vision::SquareObservations ob, oa;
  std::optional<vision::SquareChanges> changes;
  if (*classifier == vision::ReaderClassifier::kSet) {
    const vision::BoardView view = board_view_of(loc, c.camera, c.geometry, before.size());
    vision::SetModel model;
    if (int rc = learn_reference(p, "vision move", before.size(), view, &before, *pos, &model)) {
      return rc;
    }
    auto b = model.classify(before, view);
    auto a = model.classify(after, view);
    auto ch = vision::square_changes(before, view, after, view);
    for (const std::string& e : {b ? std::string() : b.error().message,
                                 a ? std::string() : a.error().message,
                                 ch ? std::string() : ch.error().message}) {
      if (!e.empty()) {
        std::fprintf(stderr, "error: vision move: %s\n", e.c_str());
        return 1;
      }
    }
    ob = *b;
    oa = *a;
    changes = *ch;
  } else {
    if (p.has("reference")) {
      throw cli::UsageError("vision move: --reference is for --classifier set");
    }
    std::fputs(note.c_str(), stderr);
    const auto ref = vision::make_reference(before, cam, pose.X_CB, c.geometry, *pos);
    ob = vision::observe_squares(before, cam, pose.X_CB, c.geometry, &ref);
    oa = vision::observe_squares(after, cam, pose.X_CB, c.geometry, &ref);
  }
  vision::InferenceOptions io;
  if (p.has("promotion")) {
    const std::string s = *p.get("promotion");
    if (s == "q") io.promotion = board::PieceType::kQueen;
    else if (s == "r") io.promotion = board::PieceType::kRook;
    else if (s == "b") io.promotion = board::PieceType::kBishop;
    else if (s == "n") io.promotion = board::PieceType::kKnight;
    else throw cli::UsageError("vision move: --promotion '" + s + "': must be q, r, b or n");
  }
  auto r = changes ? vision::infer_move_by_change(*pos, oa, *changes, io)
                   : vision::infer_move(*pos, ob, oa, io);
  if (!r) {
    if (p.has("json")) {
      std::printf("%s\n", nlohmann::json{{"ok", false},
                                         {"code", static_cast<int>(r.error().code)},
                                         {"error", r.error().message},
                                         {"before", ob.to_string()},
                                         {"after", oa.to_string()}}
                              .dump(2)
                              .c_str());
    } else {
      std::fprintf(stderr, "error: vision move: %s\n", r.error().message.c_str());
    }
    return 1;
  }
  const std::string uci = board::to_uci(r->move), san = board::to_san(*pos, r->move);
  if (p.has("json")) {
    nlohmann::json ranked = nlohmann::json::array();
    for (const auto& m : r->ranked) ranked.push_back({{"uci", board::to_uci(m.move)}, {"cost", m.cost}});
    std::printf("%s\n", nlohmann::json{{"ok", true}, {"uci", uci}, {"san", san},
                                       {"cost", r->cost}, {"margin", r->margin},
                                       {"ranked", ranked}}
                            .dump(2)
                            .c_str());
  } else {
    std::printf("%s (%s)  cost %.2f, margin %.2f over the next candidate\n", san.c_str(),
                uci.c_str(), r->cost, r->margin);
  }
  return 0;
}

}  // namespace

// vision types (vision_types.cpp).
int run_vision_types(const Args& args);

int run_vision(const Args& args) {
  static const char* kUsage =
      "usage: chessarm vision locate|squares|move|accuracy ... (each takes --help)\n"
      "  locate IMAGE [--corners x1,y1,...,x4,y4 | --grid [--white-side S] [--fen FEN]]\n"
      "         [--camera CAM.yaml] [--overlay out.png] [--json]\n"
      "  squares IMAGE [--corners ... | --grid | tag options]\n"
      "         [--reference IMG --reference-fen FEN [--reference-corners ...]] [--json]\n"
      "  move BEFORE AFTER --fen FEN [--corners ... | --grid] [--classifier set|renderer]\n"
      "         [--reference IMG --reference-fen FEN] [--promotion q|r|b|n] [--json]\n"
      "  accuracy [--seeds 7,11,2027] [--games 10,10,20] [--plies 20] [--json]\n"
      "  types [--starts 20] [--seed 1] [--play-view] [--margin M] | --real DIR\n";
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  const Args rest(args.begin() + 1, args.end());
  if (args[0] == "locate") return run_locate(rest);
  if (args[0] == "squares") return run_squares(rest);
  if (args[0] == "move") return run_move(rest);
  if (args[0] == "accuracy") return run_vision_accuracy(rest);
  if (args[0] == "types") return run_vision_types(rest);
  std::fprintf(stderr, "error: vision: unknown action '%s' (locate, squares, move, accuracy or types)\n",
               args[0].c_str());
  return 2;
}

}  // namespace chessarm::app
