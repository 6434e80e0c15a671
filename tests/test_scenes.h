// Scenes the tests build by hand, where a known answer needs a known geometry.
#pragma once

#include <vector>

#include "core/error.h"
#include "core/mesh.h"
#include "core/scene.h"
#include "core/settings.h"
#include "shared/optics.h"

namespace caustics::test_scenes {

inline Material diffuse(vec3 albedo) {
  return Material{albedo, MATERIAL_DIFFUSE, vec3(0.0f), 1.0f, vec3(0.0f), 0.0f, vec3(0.0f), 0.0f};
}
// Outside: air (outside_ior 0).
inline Material glass(float ior) {
  return Material{vec3(1.0f), MATERIAL_GLASS, vec3(0.0f), ior, vec3(0.0f), 0.0f, vec3(0.0f), 0.0f};
}

// A clear glass shape (n = 1.5) of radius about 1 centred at height `centre_y` over a floor at
// y = 0: a sphere of radius 1, a 2 x 2 x 2 box, or a lone blob whose surface is a sphere of
// radius 0.81. An aimed point light `height` units up sends `photons`^2 photons through the
// square [-a, a]^2 at the shape's top (y = centre_y + 1), with the power that gives 1 W per
// unit area there. Bounds [-4, 4] x [0, 8] x [-4, 4].
inline Scene glass_over_floor(uint shape_type, float centre_y, float height, float a,
                              uint photons) {
  Scene s;
  s.name = "test-glass-over-floor";
  s.materials = {diffuse(vec3(0.8f)), glass(1.5f)};
  s.material_names = {"floor", "glass"};
  s.shapes.push_back(Shape{SHAPE_PLANE, 0, 0, 0, vec4(0.0f, 1.0f, 0.0f, 0.0f), vec4(0.0f)});
  const vec3 c(0.0f, centre_y, 0.0f);
  if (shape_type == SHAPE_SPHERE) {
    s.shapes.push_back(Shape{SHAPE_SPHERE, 1, 0, 0, vec4(c, 1.0f), vec4(0.0f)});
  } else if (shape_type == SHAPE_BOX) {
    s.shapes.push_back(Shape{SHAPE_BOX, 1, 0, 0, vec4(c - vec3(1.0f), 0.0f), vec4(c + vec3(1.0f), 0.0f)});
  } else {
    // (1 - r^2/R^2)^3 = 0.3 at r = 0.81 for R = 1.4.
    s.blobs.push_back(Blob{c, 1.4f, 1.0f, 0.0f, 0.0f, 0.0f});
    s.shapes.push_back(Shape{SHAPE_METABALLS, 1, 0, 1, vec4(0.0f, 0.0f, 0.0f, 0.3f), vec4(0.0f)});
  }
  const float top = centre_y + 1.0f;
  Light l{};
  l.type = LIGHT_POINT_AIMED;
  l.grid_x = l.grid_y = photons;
  l.position = vec3(0.0f, height, 0.0f);
  l.power = vec3(4.0f * PI * (height - top) * (height - top));
  l.corner = vec3(-a, top, -a);
  l.edge_u = vec3(2.0f * a, 0.0f, 0.0f);
  l.edge_v = vec3(0.0f, 0.0f, 2.0f * a);
  s.lights.push_back(l);
  s.has_bounds = true;
  s.bounds_min = vec3(-4.0f, 0.0f, -4.0f);
  s.bounds_max = vec3(4.0f, 8.0f, 4.0f);
  s.camera.position = vec3(0.0f, 6.0f, 6.0f);
  s.camera.target = vec3(0.0f);
  finalize_scene(s);
  return s;
}

// A sphere as a lathe mesh: `rings` profile points from pole to pole, `segments` around.
inline TriangleMesh lathe_sphere(vec3 centre, float radius, uint rings, uint segments) {
  std::vector<vec2> profile;
  for (uint i = 0; i <= rings; ++i) {
    float a = PI * (float(i) / float(rings) - 0.5f);  // from the bottom pole up the outside
    profile.push_back(vec2(i == 0 || i == rings ? 0.0f : radius * std::cos(a), radius * std::sin(a)));
  }
  TriangleMesh mesh = lathe_mesh(profile, segments, 90.0f);
  for (vec3& p : mesh.positions) p += centre;
  return mesh;
}

// glass_over_floor's sphere (SHAPE_SPHERE) as a smooth lathe mesh of the given tessellation.
inline Scene glass_mesh_over_floor(float centre_y, float height, float a, uint photons,
                                   uint rings, uint segments) {
  Scene s = glass_over_floor(SHAPE_SPHERE, centre_y, height, a, photons);
  s.shapes.pop_back();
  add_mesh(s, lathe_sphere(vec3(0.0f, centre_y, 0.0f), 1.0f, rings, segments), 1u);
  finalize_scene(s);
  return s;
}

// The progressive tests' focused caustic: glass_over_floor's sphere (centre 2, light 7 up, 24^2
// photons) seen from under it onto the floor it focuses on, at 48 x 32 with a first radius of
// 0.25: a pass takes a few milliseconds on the CPU.
struct FocusedCaustic {
  Scene scene;
  RenderSettings settings;
};
inline FocusedCaustic focused_caustic() {
  FocusedCaustic f{glass_over_floor(SHAPE_SPHERE, 2.0f, 7.0f, 1.0f, 24), {}};
  f.scene.camera.position = vec3(0.0f, 0.7f, 3.0f);
  f.scene.camera.target = vec3(0.0f);
  f.settings = default_settings(f.scene);
  f.settings.image_width = 48;
  f.settings.image_height = 32;
  f.settings.eps = 0.25f;
  return f;
}

// The scene with every length times k: the same picture, if the optics do not depend on the
// scale. Powers scale by k^2 so that irradiance (power / area) and radiance stay the same;
// absorption coefficients (per unit length) by 1/k.
inline Scene scaled(Scene s, float k) {
  for (Shape& shape : s.shapes) {
    if (shape.type == SHAPE_PLANE) {
      shape.p0.w *= k;
    } else if (shape.type == SHAPE_BOX) {
      shape.p0 = vec4(vec3(shape.p0) * k, shape.p0.w);
      shape.p1 = vec4(vec3(shape.p1) * k, shape.p1.w);
    } else if (shape.type == SHAPE_SPHERE) {
      shape.p0 *= k;
    } else if (shape.type == SHAPE_PRISM) {
      shape.p0 *= k;
      shape.p1 *= k;
    }  // metaballs and meshes: their boxes are derived from the blobs and vertices
  }
  CAUSTICS_CHECK(s.waters.empty());  // a water surface's waves would need scaling too
  for (Vertex& v : s.vertices) v.position *= k;
  for (Blob& blob : s.blobs) {
    blob.center *= k;
    blob.radius *= k;
  }
  for (Material& m : s.materials) {
    m.absorption /= k;
    m.outside_absorption /= k;
  }
  for (Light& l : s.lights) {
    l.position *= k;
    l.corner *= k;
    l.edge_u *= k;
    l.edge_v *= k;
    l.power *= k * k;
  }
  s.camera.position *= k;
  s.camera.target *= k;
  s.bounds_min *= k;
  s.bounds_max *= k;
  s.defaults.eps *= k;
  finalize_scene(s);
  return s;
}

}  // namespace caustics::test_scenes
