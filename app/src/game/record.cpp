#include "game/record.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace chessarm::app {
namespace {

namespace fs = std::filesystem;
using Code = RecordErrorCode;

constexpr const char* kJournal = "journal.jsonl";
constexpr const char* kPgn = "game.pgn";
constexpr const char* kSetup = "game.json";

std::string errno_text() { return std::strerror(errno); }

Status<RecordError> write_all(int fd, const std::string& text, const fs::path& path) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail(Code::kIo, "cannot write " + path.string() + ": " + errno_text());
    }
    done += static_cast<std::size_t>(n);
  }
  return {};
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

nlohmann::json to_json(const JournalEntry& e) {
  nlohmann::json j = {{"ply", e.ply},          {"uci", e.uci},         {"san", e.san},
                      {"fen_after", e.fen_after}, {"by", e.by},        {"timings", e.timings},
                      {"diagnostics", e.diagnostics}};
  if (!e.sim_truth.is_null()) j["sim_truth"] = e.sim_truth;
  return j;
}

Expected<JournalEntry, RecordError> from_json(const nlohmann::json& j, int line) {
  try {
    JournalEntry e;
    e.ply = j.at("ply").get<int>();
    e.uci = j.at("uci").get<std::string>();
    e.san = j.at("san").get<std::string>();
    e.fen_after = j.at("fen_after").get<std::string>();
    e.by = j.at("by").get<std::string>();
    e.timings = j.value("timings", nlohmann::json::object());
    e.diagnostics = j.value("diagnostics", nlohmann::json::object());
    e.sim_truth = j.value("sim_truth", nlohmann::json());
    return e;
  } catch (const nlohmann::json::exception& ex) {
    return fail(Code::kCorrupt, std::string(kJournal) + " line " + std::to_string(line) + ": " +
                                    ex.what());
  }
}

}  // namespace

Status<RecordError> write_file_atomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(Code::kIo, "cannot create " + tmp.string() + ": " + errno_text());
  if (auto s = write_all(fd, text, tmp); !s) {
    ::close(fd);
    return s;
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    return fail(Code::kIo, "cannot flush " + tmp.string() + ": " + errno_text());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    return fail(Code::kIo, "cannot rename " + tmp.string() + " to " + path.string() + ": " +
                               errno_text());
  }
  fsync_dir(path.parent_path());
  return {};
}

Expected<GameRecord, RecordError> GameRecord::create(const fs::path& dir, const GameSetup& setup) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(Code::kIo, "cannot create game folder " + dir.string() + ": " + ec.message());
  if (fs::exists(dir / kJournal)) {
    return fail(Code::kExists, dir.string() +
                                   " already holds a game (journal.jsonl); use --resume to "
                                   "continue it or choose another --game-dir");
  }
  GameRecord r;
  r.dir_ = dir;
  r.setup_ = setup;
  if (auto s = r.write_setup(); !s) return Unexpected(s.error());
  const int fd = ::open((dir / kJournal).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail(Code::kIo, "cannot create " + (dir / kJournal).string());
  ::fsync(fd);
  ::close(fd);
  fsync_dir(dir);
  return r;
}

Expected<GameRecord, RecordError> GameRecord::open(const fs::path& dir) {
  if (!fs::exists(dir / kSetup) || !fs::exists(dir / kJournal)) {
    return fail(Code::kNotFound, "no game record in " + dir.string() +
                                     " (expected game.json and journal.jsonl)");
  }
  GameRecord r;
  r.dir_ = dir;
  try {
    std::ifstream in(dir / kSetup);
    const nlohmann::json j = nlohmann::json::parse(in);
    r.setup_.start_fen = j.at("start_fen").get<std::string>();
    r.setup_.person_color = j.at("person_color").get<std::string>();
    r.setup_.settings = j.value("settings", nlohmann::json::object());
    r.result_ = j.value("result", "");
    r.reason_ = j.value("reason", "");
  } catch (const nlohmann::json::exception& ex) {
    return fail(Code::kCorrupt, (dir / kSetup).string() + ": " + ex.what());
  }
  std::ifstream in(dir / kJournal, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  std::size_t start = 0;
  std::size_t good_bytes = 0;
  int line = 0;
  while (start < text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) break;  // torn last line: the crash came mid-write
    ++line;
    const std::string one = text.substr(start, nl - start);
    nlohmann::json j = nlohmann::json::parse(one, nullptr, false);
    if (j.is_discarded()) {
      return fail(Code::kCorrupt, (dir / kJournal).string() + " line " + std::to_string(line) +
                                      ": not valid JSON");
    }
    auto e = from_json(j, line);
    if (!e) return Unexpected(e.error());
    if (e->ply != static_cast<int>(r.entries_.size()) + 1) {
      return fail(Code::kCorrupt, (dir / kJournal).string() + " line " + std::to_string(line) +
                                      ": ply " + std::to_string(e->ply) + ", expected " +
                                      std::to_string(r.entries_.size() + 1));
    }
    r.entries_.push_back(std::move(*e));
    start = nl + 1;
    good_bytes = start;
  }
  if (good_bytes < text.size()) {
    std::error_code ec;
    fs::resize_file(dir / kJournal, good_bytes, ec);
    if (ec) return fail(Code::kIo, "cannot drop the torn journal line: " + ec.message());
  }
  return r;
}

Status<RecordError> GameRecord::append(const JournalEntry& entry, const std::string& pgn_text) {
  const fs::path path = dir_ / kJournal;
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) return fail(Code::kIo, "cannot open " + path.string() + ": " + errno_text());
  const std::string line = to_json(entry).dump() + "\n";
  auto s = write_all(fd, line, path);
  if (s && ::fsync(fd) != 0) s = fail(Code::kIo, "cannot fsync " + path.string());
  ::close(fd);
  if (!s) return s;
  entries_.push_back(entry);
  return write_pgn(pgn_text);
}

Status<RecordError> GameRecord::write_pgn(const std::string& pgn_text) {
  return write_file_atomic(dir_ / kPgn, pgn_text);
}

Status<RecordError> GameRecord::finish(const std::string& result, const std::string& reason) {
  result_ = result;
  reason_ = reason;
  return write_setup();
}

Status<RecordError> GameRecord::write_setup() {
  nlohmann::json j = {{"start_fen", setup_.start_fen},
                      {"person_color", setup_.person_color},
                      {"settings", setup_.settings}};
  if (!result_.empty()) {
    j["result"] = result_;
    j["reason"] = reason_;
  }
  return write_file_atomic(dir_ / kSetup, j.dump(2) + "\n");
}

}  // namespace chessarm::app
