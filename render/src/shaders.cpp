// GLSL 3.30 sources of the renderer's three programs (dem impostor spheres, meshes, photo-look rock cells).
#include "shaders.hpp"

namespace crushlab::render::shaders {

// Vertex shader: a quad in the plane through the sphere's centre, normal to the line of sight,
// large enough to hold the silhouette (the tangent cone meets that plane at R d / sqrt(d^2 - R^2)).
const char* const kVertex = R"(#version 330 core
layout(location = 0) in vec2 corner;
layout(location = 1) in vec3 centre;
layout(location = 2) in float radius;
layout(location = 3) in vec3 albedo;
layout(location = 4) in uint id;
uniform mat4 view;
uniform mat4 proj;
out vec3 v_pos;
flat out vec3 v_centre;
flat out float v_radius;
flat out vec3 v_albedo;
flat out uint v_id;
void main() {
  vec3 c = (view * vec4(centre, 1.0)).xyz;
  float d = length(c);
  vec3 w = c / d;
  vec3 helper = abs(w.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 u = normalize(cross(w, helper));
  vec3 v = cross(u, w);
  float s = 1.02 * radius * d / sqrt(max(d * d - radius * radius, 1e-12));
  v_pos = c + (corner.x * u + corner.y * v) * s;
  v_centre = c;
  v_radius = radius;
  v_albedo = albedo;
  v_id = id;
  gl_Position = proj * vec4(v_pos, 1.0);
}
)";

// What every fragment shader shares: the lamp, its shadow map and the three outputs (colour, id,
// depth). lamp_visible: the share of the lamp a view-space point sees — shadow mapping (Williams
// 1978) with 3 x 3 percentage-closer filtering (Reeves, Salesin & Cook 1987): the point's depth from
// the lamp against the nearest caster's, less a bias; outside the map, lit.
#define CRUSHLAB_FRAGMENT_COMMON \
  "uniform vec3 lamp_view;\n"     \
  "uniform float intensity;\n"    \
  "uniform float ambient;\n"      \
  "uniform int shadows;\n"        \
  "uniform sampler2D shadow_map;\n" \
  "uniform mat4 lamp_from_view;\n" \
  "uniform float shadow_bias;\n"  \
  "layout(location = 0) out vec4 out_color;\n" \
  "layout(location = 1) out uint out_id;\n"    \
  "layout(location = 2) out float out_depth;\n" \
  "float lamp_visible(vec3 p) {\n" \
  "  if (shadows == 0) return 1.0;\n" \
  "  vec3 s = (lamp_from_view * vec4(p, 1.0)).xyz * 0.5 + 0.5;\n" \
  "  if (s.x < 0.0 || s.x > 1.0 || s.y < 0.0 || s.y > 1.0) return 1.0;\n" \
  "  vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));\n" \
  "  float depth = min(s.z, 1.0) - shadow_bias, seen = 0.0;\n" \
  "  for (int i = -1; i <= 1; ++i)\n" \
  "    for (int j = -1; j <= 1; ++j) seen += depth > texture(shadow_map, s.xy + vec2(i, j) * texel).r ? 0.0 : 1.0;\n" \
  "  return seen / 9.0;\n" \
  "}\n"

// Fragment shader: the ray through the pixel centre meets the sphere exactly; depth written from the hit.
const char* const kFragment = "#version 330 core\n" CRUSHLAB_FRAGMENT_COMMON R"(
in vec3 v_pos;
flat in vec3 v_centre;
flat in float v_radius;
flat in vec3 v_albedo;
flat in uint v_id;
uniform mat4 proj;
void main() {
  vec3 dir = normalize(v_pos);
  float b = dot(dir, v_centre);
  float c = dot(v_centre, v_centre) - v_radius * v_radius;
  float disc = b * b - c;
  if (disc < 0.0) discard;
  float t = b - sqrt(disc);
  vec3 hit = t * dir;
  vec3 n = (hit - v_centre) / v_radius;
  vec4 clip = proj * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
  float light = ambient + intensity * max(dot(n, lamp_view), 0.0) * lamp_visible(hit);
  out_color = vec4(clamp(v_albedo * light, 0.0, 1.0), 1.0);
  out_id = v_id;
  out_depth = -hit.z;
}
)";

const char* const kMeshVertex = R"(#version 330 core
layout(location = 0) in vec3 pos;
uniform mat4 view;
uniform mat4 proj;
out vec3 v_pos;
void main() {
  v_pos = (view * vec4(pos, 1.0)).xyz;
  gl_Position = proj * vec4(v_pos, 1.0);
}
)";

const char* const kMeshFragment = "#version 330 core\n" CRUSHLAB_FRAGMENT_COMMON R"(
in vec3 v_pos;
uniform vec3 albedo;
void main() {
  vec3 n = normalize(cross(dFdx(v_pos), dFdy(v_pos)));
  if (dot(n, v_pos) > 0.0) n = -n;  // face the camera
  out_color = vec4(clamp(albedo * (ambient + intensity * max(dot(n, lamp_view), 0.0) * lamp_visible(v_pos)), 0.0, 1.0), 1.0);
  out_id = 0u;
  out_depth = -v_pos.z;
}
)";

// Rock cells: each vertex moved by its cell's transform (a texture buffer, three texels per cell: the
// rows of [R | t]); the body-frame position carries the rock's texture with it.
const char* const kRockVertex = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
layout(location = 2) in uint cell;
uniform samplerBuffer xform;
uniform usamplerBuffer cell_id;
uniform mat4 view;
uniform mat4 proj;
out vec3 v_pos;
out vec3 v_normal;
out vec3 v_body;
flat out uint v_id;
void main() {
  int b = int(cell) * 3;
  vec4 r0 = texelFetch(xform, b), r1 = texelFetch(xform, b + 1), r2 = texelFetch(xform, b + 2);
  vec3 w = vec3(dot(r0.xyz, pos) + r0.w, dot(r1.xyz, pos) + r1.w, dot(r2.xyz, pos) + r2.w);
  vec3 n = vec3(dot(r0.xyz, nrm), dot(r1.xyz, nrm), dot(r2.xyz, nrm));
  v_pos = (view * vec4(w, 1.0)).xyz;
  v_normal = mat3(view) * n;
  v_body = pos;
  v_id = texelFetch(cell_id, int(cell)).r;
  gl_Position = proj * vec4(v_pos, 1.0);
}
)";

// Limestone: albedo from value-noise fBm (grains about 0.5 mm) with darker specks, lit with the
// qualitative Oren–Nayar model (Oren & Nayar 1994, eq. 30) for a rough diffuse surface.
const char* const kRockFragment = "#version 330 core\n" CRUSHLAB_FRAGMENT_COMMON R"(
in vec3 v_pos;
in vec3 v_normal;
in vec3 v_body;
flat in uint v_id;
uniform vec3 rock_albedo;
uniform float variation;
float hash(vec3 p) {
  p = fract(p * 0.3183099 + 0.1);
  p *= 17.0;
  return fract(p.x * p.y * p.z * (p.x + p.y + p.z));
}
float vnoise(vec3 x) {
  vec3 i = floor(x), f = fract(x);
  f = f * f * (3.0 - 2.0 * f);
  return mix(mix(mix(hash(i), hash(i + vec3(1, 0, 0)), f.x), mix(hash(i + vec3(0, 1, 0)), hash(i + vec3(1, 1, 0)), f.x), f.y),
             mix(mix(hash(i + vec3(0, 0, 1)), hash(i + vec3(1, 0, 1)), f.x), mix(hash(i + vec3(0, 1, 1)), hash(i + vec3(1, 1, 1)), f.x), f.y),
             f.z);
}
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(-v_pos);
  float nv = dot(n, v);
  if (nv < 0.0) { n = -n; nv = -nv; }
  vec3 p = v_body * 2000.0;
  float g = 0.5 * vnoise(p) + 0.25 * vnoise(2.03 * p) + 0.125 * vnoise(4.01 * p) + 0.0625 * vnoise(8.07 * p);
  float speck = step(0.8, vnoise(v_body * 9000.0));
  vec3 albedo = rock_albedo * (1.0 + variation * (2.0 * g - 0.94)) * (1.0 - 0.3 * speck);
  const float s2 = 0.25;  // sigma^2, roughness 0.5 rad
  float A = 1.0 - 0.5 * s2 / (s2 + 0.33), B = 0.45 * s2 / (s2 + 0.09);
  float nl = dot(n, lamp_view);
  float diffuse = 0.0;
  if (nl > 0.0) {
    vec3 lp = lamp_view - n * nl, vp = v - n * nv;
    float cphi = max(0.0, dot(lp, vp) / max(length(lp) * length(vp), 1e-6));
    float ti = acos(clamp(nl, 0.0, 1.0)), tr = acos(clamp(nv, 0.0, 1.0));
    float alpha = max(ti, tr), beta = min(ti, tr);
    diffuse = nl * (A + B * cphi * sin(alpha) * tan(beta));
  }
  out_color = vec4(clamp(albedo * (ambient + intensity * diffuse * lamp_visible(v_pos)), 0.0, 1.0), 1.0);
  out_id = v_id;
  out_depth = -v_pos.z;
}
)";

// The shadow pass (depth from the lamp, an orthographic view along its direction). Spheres: a quad of
// the radius about each centre, facing the lamp; the front point's depth written.
const char* const kShadowSphereVertex = R"(#version 330 core
layout(location = 0) in vec2 corner;
layout(location = 1) in vec3 centre;
layout(location = 2) in float radius;
uniform mat4 view;
uniform mat4 proj;
out vec2 v_offset;
flat out vec3 v_centre;
flat out float v_radius;
void main() {
  vec3 c = (view * vec4(centre, 1.0)).xyz;
  v_offset = corner * radius;
  v_centre = c;
  v_radius = radius;
  gl_Position = proj * vec4(c + vec3(v_offset, 0.0), 1.0);
}
)";

const char* const kShadowSphereFragment = R"(#version 330 core
in vec2 v_offset;
flat in vec3 v_centre;
flat in float v_radius;
uniform mat4 proj;
void main() {
  float r2 = v_radius * v_radius - dot(v_offset, v_offset);
  if (r2 < 0.0) discard;
  vec4 clip = proj * vec4(v_centre + vec3(v_offset, sqrt(r2)), 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
)";

// Rock cells in the shadow pass: kRockVertex with the lamp's view; depth only.
const char* const kDepthOnlyFragment = R"(#version 330 core
void main() {}
)";

}  // namespace crushlab::render::shaders
