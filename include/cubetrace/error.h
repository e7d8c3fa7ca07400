// Error types of cubetrace. Every failure a user can cause carries a kind that maps to the
// command-line tools' exit codes, and a message that names the file or flag and the problem.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace cubetrace {

/// What went wrong, as the tools report it. The numeric values are the tools' exit codes.
enum class ErrorKind : int {
    Internal = 1,  ///< a bug or an unexpected driver failure
    Usage = 2,     ///< bad command-line flag or option value
    Input = 3,     ///< missing, malformed or unwritable file
    NoOpenGL = 4,  ///< no OpenGL 4.5 core context could be created
};

/// The exception every cubetrace function throws for errors it detects.
class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const noexcept { return kind_; }
    int exitCode() const noexcept { return static_cast<int>(kind_); }

private:
    ErrorKind kind_;
};

namespace detail {
// Collects a message with operator<< and throws when the statement ends. Used only through
// CT_CHECK / CT_CHECK_AS; throwing from the destructor is deliberate (pbrt-v4 CHECK style).
class CheckFailure {
public:
    CheckFailure(ErrorKind kind, const char* file, int line, const char* condition) : kind_(kind) {
        if (kind == ErrorKind::Internal) stream_ << file << ":" << line << ": check failed: " << condition << ": ";
    }
    CheckFailure(const CheckFailure&) = delete;
    CheckFailure& operator=(const CheckFailure&) = delete;
    ~CheckFailure() noexcept(false) { throw Error(kind_, stream_.str()); }
    template <typename T>
    CheckFailure& operator<<(const T& value) {
        stream_ << value;
        return *this;
    }

private:
    ErrorKind kind_;
    std::ostringstream stream_;
};
}  // namespace detail

}  // namespace cubetrace

/// Always-on precondition check: `CT_CHECK(n > 0) << "n is " << n;` throws Error(Internal).
#define CT_CHECK(cond) CT_CHECK_AS(::cubetrace::ErrorKind::Internal, cond)
/// Check whose failure is the user's: `CT_CHECK_AS(ErrorKind::Input, ok) << path << ": ...";`
#define CT_CHECK_AS(kind, cond) \
    if (cond) {                 \
    } else                      \
        ::cubetrace::detail::CheckFailure((kind), __FILE__, __LINE__, #cond)

#ifdef NDEBUG
#define CT_DCHECK(cond) \
    if (true) {         \
    } else              \
        ::cubetrace::detail::CheckFailure(::cubetrace::ErrorKind::Internal, __FILE__, __LINE__, #cond)
#else
#define CT_DCHECK(cond) CT_CHECK(cond)
#endif
