#include "chessarm/board/types.hpp"

#include <string>

namespace chessarm::board {

std::string_view to_string(Color c) { return c == Color::kWhite ? "white" : "black"; }

std::string_view to_string(PieceType t) {
  switch (t) {
    case PieceType::kPawn:
      return "pawn";
    case PieceType::kKnight:
      return "knight";
    case PieceType::kBishop:
      return "bishop";
    case PieceType::kRook:
      return "rook";
    case PieceType::kQueen:
      return "queen";
    case PieceType::kKing:
      return "king";
  }
  return "?";
}

char Piece::to_char() const {
  constexpr char kLetters[] = "PNBRQK";
  const char c = kLetters[static_cast<int>(type)];
  return color == Color::kWhite ? c : static_cast<char>(c - 'A' + 'a');
}

std::optional<Piece> Piece::from_char(char c) {
  const std::string_view white = "PNBRQK";
  const std::string_view black = "pnbrqk";
  if (auto i = white.find(c); i != std::string_view::npos)
    return Piece{Color::kWhite, static_cast<PieceType>(i)};
  if (auto i = black.find(c); i != std::string_view::npos)
    return Piece{Color::kBlack, static_cast<PieceType>(i)};
  return std::nullopt;
}

std::string Piece::name() const {
  return std::string(to_string(color)) + " " + std::string(to_string(type));
}

std::optional<Square> Square::parse(std::string_view text) {
  if (text.size() != 2 || text[0] < 'a' || text[0] > 'h' || text[1] < '1' || text[1] > '8')
    return std::nullopt;
  return Square::at(text[0] - 'a', text[1] - '1');
}

std::string Square::to_string() const {
  return {static_cast<char>('a' + file()), static_cast<char>('1' + rank())};
}

}  // namespace chessarm::board
