// Method `envmap`: one radiance lookup of a probe in the reflected direction.
#pragma once

#include "methods/method.h"

namespace cubetrace {

class EnvmapMethod final : public ReflectionMethod {
public:
    explicit EnvmapMethod(const gl::ShaderSources& shaders);
    std::string_view name() const override { return "envmap"; }
    bool usesProbes() const override { return true; }
    void trace(const FrameInputs& inputs, ReflectionTarget& target) override;

private:
    gl::Program program_;
    gl::VertexArray emptyVao_;
    gl::Sampler linear_, nearest_;
};

}  // namespace cubetrace
