#include "soak/motion_log.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "game/record.hpp"

namespace chessarm::app {
namespace {

namespace fs = std::filesystem;

nlohmann::json vec(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

Eigen::VectorXd to_vec(const nlohmann::json& a) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) v[static_cast<Eigen::Index>(i)] = a[i].get<double>();
  return v;
}

// One trajectory sample: [t, q..., qd..., qdd...].
nlohmann::json point(const arm::TrajectoryPoint& p) {
  nlohmann::json a = nlohmann::json::array({p.t});
  for (const Eigen::VectorXd* v : {&p.q, &p.qd, &p.qdd}) {
    for (Eigen::Index i = 0; i < v->size(); ++i) a.push_back((*v)[i]);
  }
  return a;
}

arm::TrajectoryPoint to_point(const nlohmann::json& a, int dof) {
  if (!a.is_array() || static_cast<int>(a.size()) != 1 + 3 * dof) {
    throw std::invalid_argument("trajectory point: expected " + std::to_string(1 + 3 * dof) +
                                " numbers");
  }
  arm::TrajectoryPoint p;
  p.t = a[0].get<double>();
  p.q.resize(dof);
  p.qd.resize(dof);
  p.qdd.resize(dof);
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p.q[i] = a[1 + k].get<double>();
    p.qd[i] = a[1 + static_cast<std::size_t>(dof) + k].get<double>();
    p.qdd[i] = a[1 + 2 * static_cast<std::size_t>(dof) + k].get<double>();
  }
  return p;
}

}  // namespace

nlohmann::json to_json(const MotionRecord& r) {
  nlohmann::json steps = nlohmann::json::array();
  for (const planner::PlanStep& s : r.plan.steps) {
    if (s.kind == planner::PlanStep::Kind::kGripper) {
      steps.push_back({{"kind", "gripper"},
                       {"description", s.description},
                       {"width_m", s.gripper_width_m},
                       {"grasp", s.grasp}});
      continue;
    }
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : s.trajectory.points) pts.push_back(point(p));
    steps.push_back({{"kind", "motion"}, {"description", s.description}, {"points", pts}});
  }
  nlohmann::json X = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) X.push_back(r.X_RB(i, k));
  }
  nlohmann::json tray = nlohmann::json::array();
  for (const auto& t : r.tray) tray.push_back(t ? nlohmann::json(std::string(1, t->to_char())) : nlohmann::json());
  nlohmann::json j = {{"seq", r.seq},
                      {"ply", r.ply},
                      {"kind", r.kind},
                      {"what", r.what},
                      {"fen", r.fen},
                      {"move", r.move_uci},
                      {"q_start", vec(r.q_start)},
                      {"X_RB", X},
                      {"tray", tray},
                      {"reserve", r.reserve},
                      {"person_request", r.plan.person_request},
                      {"steps", steps}};
  if (r.kind == "resume") {
    j["original"] = r.original;
    j["done"] = r.done;
  }
  if (r.accel_scale != 1.0) j["accel_scale"] = r.accel_scale;
  return j;
}

MotionRecord motion_record_from_json(const nlohmann::json& j) {
  try {
    MotionRecord r;
    r.seq = j.at("seq").get<int>();
    r.ply = j.at("ply").get<int>();
    r.kind = j.at("kind").get<std::string>();
    r.what = j.at("what").get<std::string>();
    r.fen = j.at("fen").get<std::string>();
    r.move_uci = j.at("move").get<std::string>();
    r.q_start = to_vec(j.at("q_start"));
    const auto& X = j.at("X_RB");
    if (X.size() != 16) throw std::invalid_argument("X_RB: expected 16 numbers");
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t k = 0; k < 4; ++k) {
        r.X_RB(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = X[4 * i + k].get<double>();
      }
    }
    for (const auto& t : j.at("tray")) {
      if (t.is_null()) {
        r.tray.emplace_back(std::nullopt);
        continue;
      }
      const std::string c = t.get<std::string>();
      const auto piece = c.size() == 1 ? board::Piece::from_char(c[0]) : std::nullopt;
      if (!piece) throw std::invalid_argument("tray: '" + c + "' is not a piece letter");
      r.tray.push_back(piece);
    }
    for (const auto& b : j.at("reserve")) r.reserve.push_back(b.get<bool>());
    r.plan.person_request = j.value("person_request", "");
    const int dof = static_cast<int>(r.q_start.size());
    for (const auto& s : j.at("steps")) {
      planner::PlanStep step;
      step.description = s.at("description").get<std::string>();
      if (s.at("kind").get<std::string>() == "gripper") {
        step.kind = planner::PlanStep::Kind::kGripper;
        step.gripper_width_m = s.at("width_m").get<double>();
        step.grasp = s.at("grasp").get<bool>();
      } else {
        for (const auto& p : s.at("points")) step.trajectory.points.push_back(to_point(p, dof));
      }
      r.plan.steps.push_back(std::move(step));
    }
    r.original = j.value("original", -1);
    r.done = j.value("done", 0);
    r.accel_scale = j.value("accel_scale", 1.0);
    if (!(r.accel_scale > 0)) throw std::invalid_argument("accel_scale: must be > 0");
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("motion record: ") + e.what());
  }
}

MotionLog::MotionLog(const fs::path& game_dir) : dir_(game_dir / "motions") {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".json" || stem.empty() || stem[0] == '.') continue;
    try {
      next_ = std::max(next_, std::stoi(stem) + 1);
    } catch (const std::exception&) {
    }
  }
}

int MotionLog::write(MotionRecord record, std::string* error) {
  record.seq = next_;
  char name[32];
  std::snprintf(name, sizeof name, "%04d.json", next_);
  if (auto s = write_file_atomic(dir_ / name, to_json(record).dump() + "\n"); !s) {
    if (error) *error = s.error().message;
    return -1;
  }
  return next_++;
}

std::vector<MotionRecord> read_motion_log(const fs::path& game_dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(game_dir / "motions", ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".json" && !name.empty() && name[0] != '.') files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<MotionRecord> out;
  for (const fs::path& f : files) {
    std::ifstream in(f);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) throw std::invalid_argument(f.string() + ": not valid JSON");
    try {
      out.push_back(motion_record_from_json(j));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(f.string() + ": " + e.what());
    }
  }
  return out;
}

}  // namespace chessarm::app
