#pragma once
/// Expected<T, E>: a value or an error, shaped like C++23 std::expected (GCC 12 ships it only
/// in C++23 mode). Used for expected runtime outcomes (STYLE.md error channel 3).

#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "chessarm/common/assert.hpp"

namespace chessarm {

/// A module-local error: an enum code for programs and a message for people.
template <class Code>
struct Error {
  Code code;
  std::string message;
};

template <class E>
class Unexpected {
 public:
  explicit Unexpected(E e) : error_(std::move(e)) {}
  E& error() & { return error_; }
  E&& error() && { return std::move(error_); }

 private:
  E error_;
};

/// Shorthand: `return fail(Code::kTimeout, "no reply in 200 ms");`
template <class Code>
Unexpected<Error<Code>> fail(Code code, std::string message) {
  return Unexpected<Error<Code>>(Error<Code>{code, std::move(message)});
}

template <class T, class E>
class [[nodiscard]] Expected {
 public:
  using value_type = T;
  using error_type = E;

  template <class U = T>
    requires std::is_constructible_v<T, U&&>
  Expected(U&& value) : storage_(std::in_place_index<0>, std::forward<U>(value)) {}  // NOLINT
  template <class G>
  Expected(Unexpected<G> e) : storage_(std::in_place_index<1>, std::move(e).error()) {}  // NOLINT

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & {
    CHESSARM_ASSERT_MSG(has_value(), "Expected::value() on an error");
    return std::get<0>(storage_);
  }
  const T& value() const& {
    CHESSARM_ASSERT_MSG(has_value(), "Expected::value() on an error");
    return std::get<0>(storage_);
  }
  T&& value() && {
    CHESSARM_ASSERT_MSG(has_value(), "Expected::value() on an error");
    return std::get<0>(std::move(storage_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  E& error() & {
    CHESSARM_ASSERT_MSG(!has_value(), "Expected::error() on a value");
    return std::get<1>(storage_);
  }
  const E& error() const& {
    CHESSARM_ASSERT_MSG(!has_value(), "Expected::error() on a value");
    return std::get<1>(storage_);
  }

  template <class U>
  T value_or(U&& fallback) const& {
    return has_value() ? std::get<0>(storage_) : static_cast<T>(std::forward<U>(fallback));
  }

 private:
  std::variant<T, E> storage_;
};

/// Expected<void, E> equivalent: success or an error.
template <class E>
class [[nodiscard]] Status {
 public:
  Status() = default;
  template <class G>
  Status(Unexpected<G> e) : error_(std::move(e).error()), ok_(false) {}  // NOLINT

  bool has_value() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const E& error() const {
    CHESSARM_ASSERT_MSG(!ok_, "Status::error() on success");
    return error_;
  }

 private:
  E error_{};
  bool ok_ = true;
};

}  // namespace chessarm
