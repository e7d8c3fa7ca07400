#include "gl/debug.h"

#include <iostream>

#include "gl/gl.h"

namespace cubetrace::gl {

namespace {

DebugHandler& handlerSlot() {
    static DebugHandler handler;
    return handler;
}

void GLAPIENTRY onMessage(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length,
                          const GLchar* message, const void*) {
    (void)source;
    (void)id;
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
    DebugMessage m;
    m.isError = type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH;
    m.text.assign(message, length >= 0 ? std::size_t(length) : std::char_traits<char>::length(message));
    if (handlerSlot()) handlerSlot()(m);
}

}  // namespace

void enableDebugOutput(DebugHandler handler) {
    handlerSlot() = std::move(handler);
    glEnable(GL_DEBUG_OUTPUT);
    // Synchronous so the message arrives inside the failing call, with a useful stack.
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(onMessage, nullptr);
    glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
}

void printDebugMessage(const DebugMessage& message) {
    std::cerr << (message.isError ? "GL error: " : "GL warning: ") << message.text << "\n";
}

}  // namespace cubetrace::gl
