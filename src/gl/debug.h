// KHR_debug output: GL errors become messages naming the object's debug label.
#pragma once

#include <functional>
#include <string>

namespace cubetrace::gl {

struct DebugMessage {
    bool isError = false;  ///< GL_DEBUG_TYPE_ERROR or high severity
    std::string text;
};

using DebugHandler = std::function<void(const DebugMessage&)>;

/// Turns on synchronous debug output on the current context and routes messages of medium
/// severity and above (all errors) to the handler. Replaces any earlier handler.
void enableDebugOutput(DebugHandler handler);

/// The default handler: errors and warnings to stderr.
void printDebugMessage(const DebugMessage& message);

}  // namespace cubetrace::gl
