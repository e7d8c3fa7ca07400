// Binding points shared by C++ (src/passes/bindings.h) and GLSL. Keep the two in sync.
#define BINDING_UBO_LIGHTING 0
#define BINDING_UBO_CAMERA 1
#define BINDING_SSBO_MATERIALS 0
#define BINDING_TEX_BASE_COLOR 0
