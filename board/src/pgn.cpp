// PGN reader and writer (PGN standard, Steven J. Edwards, 1994: section 8 import/export).
#include "chessarm/board/pgn.hpp"

#include <cctype>
#include <string>
#include <vector>

#include "chessarm/board/notation.hpp"

namespace chessarm::board {

namespace {

enum class Tok {
  kEnd,
  kLBracket,
  kRBracket,
  kString,
  kSymbol,
  kMoveNumber,
  kResult,
  kNag,
  kSuffix,
  kComment,
  kLParen,
  kRParen,
  kError,
};

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  int line = 1;
  int column = 1;
};

std::string collapse_ws(std::string_view s) {
  std::string out;
  bool space = false;
  for (char c : s) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = !out.empty();
    } else {
      if (space) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {}

  size_t offset() const { return pos_; }
  int line() const { return line_; }

  Token next() {
    skip_space();
    Token t;
    t.line = line_;
    t.column = col_;
    if (pos_ >= text_.size()) return t;
    const char c = text_[pos_];
    if (c == '[') return single(t, Tok::kLBracket);
    if (c == ']') return single(t, Tok::kRBracket);
    if (c == '(') return single(t, Tok::kLParen);
    if (c == ')') return single(t, Tok::kRParen);
    if (c == '"') return string_token(t);
    if (c == '{') return brace_comment(t);
    if (c == ';') {
      advance();
      const size_t start = pos_;
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      t.kind = Tok::kComment;
      t.text = collapse_ws(text_.substr(start, pos_ - start));
      return t;
    }
    if (c == '$') {
      advance();
      const size_t start = pos_;
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_])))
        advance();
      if (pos_ == start || pos_ - start > 3)
        return error(t, "NAG '$' must be followed by 1-3 digits");
      t.kind = Tok::kNag;
      t.text = std::string(text_.substr(start, pos_ - start));
      return t;
    }
    if (c == '!' || c == '?') {
      const size_t start = pos_;
      while (pos_ < text_.size() && (text_[pos_] == '!' || text_[pos_] == '?')) advance();
      t.kind = Tok::kSuffix;
      t.text = std::string(text_.substr(start, pos_ - start));
      return t;
    }
    if (c == '*') return single(t, Tok::kResult);
    for (std::string_view r : {"1/2-1/2", "1-0", "0-1"}) {
      if (text_.substr(pos_, r.size()) == r && !symbol_char_at(pos_ + r.size())) {
        for (size_t i = 0; i < r.size(); ++i) advance();
        t.kind = Tok::kResult;
        t.text = std::string(r);
        return t;
      }
    }
    if (std::isdigit(static_cast<unsigned char>(c))) {
      size_t p = pos_;
      while (p < text_.size() && std::isdigit(static_cast<unsigned char>(text_[p]))) ++p;
      if (p < text_.size() && text_[p] == '.') {
        const size_t start = pos_;
        while (pos_ < p) advance();
        while (pos_ < text_.size() && text_[pos_] == '.') advance();
        t.kind = Tok::kMoveNumber;
        t.text = std::string(text_.substr(start, pos_ - start));
        return t;
      }
      if (p < text_.size() && !symbol_char_at(p) && c != '0') {
        // A bare number (move number without its period): accepted and ignored.
        const size_t start = pos_;
        while (pos_ < p) advance();
        t.kind = Tok::kMoveNumber;
        t.text = std::string(text_.substr(start, pos_ - start));
        return t;
      }
    }
    if (symbol_char_at(pos_)) {
      const size_t start = pos_;
      while (symbol_char_at(pos_)) advance();
      t.kind = Tok::kSymbol;
      t.text = std::string(text_.substr(start, pos_ - start));
      return t;
    }
    return error(t, "unexpected character '" + std::string(1, c) + "'");
  }

  /// After an error: skip to the start of the next game (a line beginning with '[' that
  /// follows movetext). `in_movetext`: the error happened after the tag section.
  void skip_to_next_game(bool in_movetext) {
    // Finish the current line first.
    while (pos_ < text_.size() && text_[pos_] != '\n') advance();
    while (pos_ < text_.size()) {
      advance();  // the '\n'
      size_t p = pos_;
      while (p < text_.size() && (text_[p] == ' ' || text_[p] == '\t' || text_[p] == '\r')) ++p;
      if (p < text_.size() && text_[p] == '[' && in_movetext) return;
      if (p < text_.size() && text_[p] != '\n' && text_[p] != '[') in_movetext = true;
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
    }
  }

 private:
  bool symbol_char_at(size_t p) const {
    if (p >= text_.size()) return false;
    const char c = text_[p];
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '+' || c == '#' ||
           c == '=' || c == ':' || c == '-' || c == '/';
  }
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }
  void skip_space() {
    for (;;) {
      while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_])))
        advance();
      // "%" in the first column escapes the rest of the line (section 6).
      if (pos_ < text_.size() && text_[pos_] == '%' && col_ == 1) {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
        continue;
      }
      return;
    }
  }
  Token single(Token t, Tok kind) {
    t.kind = kind;
    t.text = std::string(1, text_[pos_]);
    advance();
    return t;
  }
  Token error(Token t, std::string message) {
    t.kind = Tok::kError;
    t.text = std::move(message);
    return t;
  }
  Token string_token(Token t) {
    advance();
    std::string value;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') return error(t, "unterminated string (strings end on the same line)");
      if (c == '\\') {
        advance();
        if (pos_ < text_.size() && (text_[pos_] == '"' || text_[pos_] == '\\')) {
          value += text_[pos_];
          advance();
          continue;
        }
        return error(t, R"msg(bad escape in string (only \" and \\ are allowed))msg");
      }
      advance();
      if (c == '"') {
        t.kind = Tok::kString;
        t.text = std::move(value);
        return t;
      }
      value += c;
    }
    return error(t, "unterminated string");
  }
  Token brace_comment(Token t) {
    advance();
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '}') advance();
    if (pos_ >= text_.size()) return error(t, "unterminated comment '{' (no closing '}')");
    t.kind = Tok::kComment;
    t.text = collapse_ws(text_.substr(start, pos_ - start));
    advance();
    return t;
  }

  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

int suffix_nag(std::string_view s) {
  if (s == "!") return 1;
  if (s == "?") return 2;
  if (s == "!!") return 3;
  if (s == "??") return 4;
  if (s == "!?") return 5;
  if (s == "?!") return 6;
  return 0;
}

struct ParseFailure {
  PgnError error;
};

class GameParser {
 public:
  explicit GameParser(Lexer& lexer) : lex_(lexer) {}

  bool in_movetext() const { return in_movetext_; }

  // Parses one game starting at the current token `tok`. Returns nullopt at end of input.
  Expected<PgnGame, PgnError> parse(Token tok) {
    PgnGame game;
    cur_ = std::move(tok);
    in_movetext_ = false;
    bool set_up = false;
    std::string fen;
    Token fen_token;
    while (cur_.kind == Tok::kLBracket) {
      const Token open = cur_;
      advance();
      if (cur_.kind != Tok::kSymbol) return error(cur_, "expected a tag name after '['");
      std::string name = cur_.text;
      for (char c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
          return error(cur_, "bad tag name '" + name + "' (letters, digits, '_')");
      }
      advance();
      if (cur_.kind != Tok::kString)
        return error(cur_, "expected a quoted value after tag name " + name);
      const Token value = cur_;
      advance();
      if (cur_.kind != Tok::kRBracket) return error(cur_, "expected ']' to close tag " + name);
      for (const auto& [n, v] : game.tags) {
        if (n == name) return error(open, "duplicate tag " + name);
      }
      if (name == "SetUp") set_up = value.text == "1";
      if (name == "FEN") {
        fen = value.text;
        fen_token = value;
      }
      game.tags.emplace_back(std::move(name), value.text);
      advance();
    }
    in_movetext_ = true;
    if (!fen.empty() || set_up) {
      if (fen.empty()) return error(cur_, "SetUp \"1\" without a FEN tag");
      auto pos = Position::from_fen(fen);
      if (!pos) {
        return Unexpected<PgnError>(
            PgnError{PgnErrorCode::kBadFen, fen_token.line, fen_token.column,
                     location(fen_token) + "bad FEN tag: " + pos.error().message});
      }
      game.start = *pos;
    }
    if (cur_.kind == Tok::kEnd && game.tags.empty())
      return error(cur_, "no game here", PgnErrorCode::kNoGame);
    auto status = parse_line(game.start, game.mainline, 0, &game.result);
    if (!status) return Unexpected<PgnError>(status.error());
    return game;
  }

 private:
  static std::string location(const Token& t) {
    return "line " + std::to_string(t.line) + ", column " + std::to_string(t.column) + ": ";
  }
  Unexpected<PgnError> error(const Token& t, const std::string& what,
                             PgnErrorCode code = PgnErrorCode::kSyntax) {
    const std::string msg = t.kind == Tok::kError ? t.text : what;
    return Unexpected<PgnError>(PgnError{code, t.line, t.column, location(t) + msg});
  }
  void advance() { cur_ = lex_.next(); }

  // Parses moves from `pos` into `line` until ')' (depth > 0) or a result (depth 0).
  Status<PgnError> parse_line(const Position& start, PgnLine& line, int depth,
                              std::string* result) {
    Position pos = start;
    Position before = start;  // position before the last move of this line
    for (;;) {
      switch (cur_.kind) {
        case Tok::kMoveNumber:
          advance();
          break;
        case Tok::kSymbol: {
          auto move = parse_san(pos, cur_.text);
          if (!move) {
            return error(cur_, "move '" + cur_.text + "': " + move.error().message,
                         PgnErrorCode::kIllegalMove);
          }
          PgnNode node;
          node.move = *move;
          node.san = to_san(pos, *move);
          line.nodes.push_back(std::move(node));
          before = pos;
          pos = pos.play(*move);
          advance();
          break;
        }
        case Tok::kSuffix:
        case Tok::kNag: {
          if (line.nodes.empty())
            return error(cur_, "annotation '" + cur_.text + "' before any move");
          const int nag = cur_.kind == Tok::kNag ? std::stoi(cur_.text) : suffix_nag(cur_.text);
          if (nag == 0 && cur_.kind == Tok::kSuffix)
            return error(cur_, "unknown move suffix '" + cur_.text + "'");
          if (nag > 255) return error(cur_, "NAG $" + cur_.text + " out of range 0..255");
          line.nodes.back().nags.push_back(nag);
          advance();
          break;
        }
        case Tok::kComment:
          if (line.nodes.empty()) {
            line.comments_before.push_back(cur_.text);
          } else {
            line.nodes.back().comments.push_back(cur_.text);
          }
          advance();
          break;
        case Tok::kLParen: {
          if (line.nodes.empty()) return error(cur_, "variation '(' before any move");
          if (depth >= 64) return error(cur_, "variations nested deeper than 64");
          const Token open = cur_;
          advance();
          PgnLine variation;
          auto st = parse_line(before, variation, depth + 1, nullptr);
          if (!st) return st;
          if (variation.nodes.empty()) return error(open, "empty variation");
          line.nodes.back().variations.push_back(std::move(variation));
          break;
        }
        case Tok::kRParen:
          if (depth == 0) return error(cur_, "')' without a matching '('");
          advance();
          return {};
        case Tok::kResult:
          if (depth > 0) return error(cur_, "game result '" + cur_.text + "' inside a variation");
          *result = cur_.text;
          advance();
          return {};
        case Tok::kEnd:
          return error(cur_, depth > 0
                                 ? "unterminated variation (missing ')')"
                                 : "missing game termination marker (1-0, 0-1, 1/2-1/2 or *)");
        case Tok::kLBracket:
          return error(cur_, depth > 0 ? "unterminated variation (missing ')')"
                                       : "tag '[' in movetext: missing game termination marker "
                                         "before the next game");
        default:
          return error(cur_, "unexpected '" + cur_.text + "' in movetext");
      }
    }
  }

 public:
  Token cur_;

 private:
  Lexer& lex_;
  bool in_movetext_ = false;
};

// ---- writer ----

std::string escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// Movetext as tokens; "(" is glued to the token after it and ")" to the token before it.
class Tokens {
 public:
  void word(std::string w) {
    if (open_) {
      w = "(" + w;
      open_ = false;
    }
    words_.push_back(std::move(w));
  }
  void open() { open_ = true; }
  void close() { words_.back() += ")"; }
  void comment(const std::string& c) {
    std::string clean;
    for (char ch : c) clean += ch == '}' ? ')' : ch;  // '}' cannot appear inside a comment
    clean = collapse_ws(clean);
    std::vector<std::string> words;
    size_t i = 0;
    while (i < clean.size()) {
      const size_t j = clean.find(' ', i);
      words.push_back(clean.substr(i, j == std::string::npos ? std::string::npos : j - i));
      if (j == std::string::npos) break;
      i = j + 1;
    }
    if (words.empty()) words.emplace_back();
    words.front() = "{" + words.front();
    words.back() += "}";
    for (auto& w : words) word(std::move(w));
  }
  // Joins with single spaces into lines of at most 79 characters (section 8.2.2.1 of the PGN
  // standard limits export lines to 79 characters plus the newline, i.e. 80 columns).
  std::string wrap() const {
    std::string out;
    std::string line;
    for (const auto& w : words_) {
      if (!line.empty() && line.size() + 1 + w.size() > 79) {
        out += line + '\n';
        line.clear();
      }
      if (!line.empty()) line += ' ';
      line += w;
    }
    if (!line.empty()) out += line + '\n';
    return out;
  }

 private:
  std::vector<std::string> words_;
  bool open_ = false;
};

void write_line(Tokens& w, const PgnLine& line, Position pos) {
  for (const auto& c : line.comments_before) w.comment(c);
  bool need_number = true;  // black's move needs "N..." at line start, after comments/variations
  for (const PgnNode& node : line.nodes) {
    const bool white = pos.side_to_move() == Color::kWhite;
    if (white) {
      w.word(std::to_string(pos.fullmove_number()) + ".");
    } else if (need_number) {
      w.word(std::to_string(pos.fullmove_number()) + "...");
    }
    w.word(to_san(pos, node.move));
    need_number = false;
    for (int nag : node.nags) w.word("$" + std::to_string(nag));
    for (const auto& c : node.comments) {
      w.comment(c);
      need_number = true;
    }
    for (const PgnLine& v : node.variations) {
      w.open();
      write_line(w, v, pos);
      w.close();
      need_number = true;
    }
    pos = pos.play(node.move);
  }
}

}  // namespace

std::string PgnGame::tag(std::string_view name) const {
  for (const auto& [n, v] : tags) {
    if (n == name) return v;
  }
  return "";
}

void PgnGame::set_tag(std::string name, std::string value) {
  for (auto& [n, v] : tags) {
    if (n == name) {
      v = std::move(value);
      return;
    }
  }
  tags.emplace_back(std::move(name), std::move(value));
}

Game PgnGame::to_game() const {
  Game g(start);
  for (const PgnNode& n : mainline.nodes) {
    auto st = g.play(n.move);
    CHESSARM_ASSERT_MSG(st.has_value(), "PgnGame::to_game: illegal move in the main line");
  }
  return g;
}

std::vector<PgnReadResult> read_pgn(std::string_view text) {
  std::vector<PgnReadResult> results;
  Lexer lex(text);
  GameParser parser(lex);
  Token tok = lex.next();
  while (tok.kind != Tok::kEnd) {
    const int first_line = tok.line;
    auto game = parser.parse(tok);
    if (game) {
      results.push_back({first_line, std::move(game)});
      // parse() consumed the result token; the current token starts the next game.
      tok = parser.cur_;
    } else {
      const bool in_movetext = parser.in_movetext();
      results.push_back({first_line, std::move(game)});
      if (in_movetext && parser.cur_.kind == Tok::kLBracket) {
        tok = parser.cur_;  // the next game's tags began where this one lacked its result
      } else {
        lex.skip_to_next_game(in_movetext);
        tok = lex.next();
      }
    }
  }
  return results;
}

std::string write_pgn(const PgnGame& game) {
  static const char* const kRoster[7] = {"Event", "Site",  "Date",  "Round",
                                         "White", "Black", "Result"};
  std::string out;
  auto tag_line = [&](const std::string& name, const std::string& value) {
    out += "[" + name + " \"" + escape(value) + "\"]\n";
  };
  for (const char* name : kRoster) {
    std::string value = game.tag(name);
    if (std::string_view(name) == "Result") {
      value = game.result;
    } else if (value.empty()) {
      value = std::string_view(name) == "Date" ? "????.??.??" : "?";
    }
    tag_line(name, value);
  }
  const bool custom_start = !(game.start == Position::start());
  for (const auto& [name, value] : game.tags) {
    bool roster = false;
    for (const char* r : kRoster) roster = roster || name == r;
    if (roster || name == "SetUp" || name == "FEN") continue;
    tag_line(name, value);
  }
  if (custom_start) {
    tag_line("SetUp", "1");
    tag_line("FEN", game.start.to_fen());
  }
  out += '\n';
  Tokens w;
  write_line(w, game.mainline, game.start);
  w.word(game.result);
  out += w.wrap();
  return out;
}

}  // namespace chessarm::board
