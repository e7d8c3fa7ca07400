// The one way the library includes OpenGL: epoxy loads every entry point at first use.
#pragma once

#include <epoxy/gl.h>
