// Errors are values (no exceptions: Debian's Emscripten builds without them).
#pragma once
#include <string>
#include <utility>

namespace egomap {

// A status: ok, or an error with a human-readable message that says what is wrong and where.
class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message), false); }
  bool ok() const { return ok_; }
  const std::string& message() const { return message_; }

 private:
  Status(std::string message, bool ok) : message_(std::move(message)), ok_(ok) {}
  std::string message_;
  bool ok_ = true;
};

// A value or the error that prevented computing it.
template <class T>
class Expected {
 public:
  Expected(T value) : value_(std::move(value)) {}  // NOLINT: implicit on purpose
  Expected(Status status) : status_(std::move(status)) {}  // NOLINT
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const std::string& message() const { return status_.message(); }
  T& value() { return value_; }
  const T& value() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }
  T& operator*() { return value_; }
  const T& operator*() const { return value_; }

 private:
  T value_{};
  Status status_;
};

}  // namespace egomap

// Propagates an error status from an expression returning Status.
#define EGOMAP_RETURN_IF_ERROR(expr)            \
  do {                                          \
    ::egomap::Status egomap_status_ = (expr);   \
    if (!egomap_status_.ok()) return egomap_status_; \
  } while (0)
