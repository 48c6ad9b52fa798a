#pragma once
// The renderer's shader sources (shaders.cpp); private to render/src.
namespace crushlab::render::shaders {

extern const char* const kVertex;
extern const char* const kFragment;
extern const char* const kMeshVertex;
extern const char* const kMeshFragment;
extern const char* const kRockVertex;
extern const char* const kRockFragment;
extern const char* const kShadowSphereVertex;
extern const char* const kShadowSphereFragment;
extern const char* const kDepthOnlyFragment;

}  // namespace crushlab::render::shaders
