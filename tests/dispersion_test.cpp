// Dispersion (shared/spectrum.h, core/dispersion.h): the spectral weights make white light white,
// the named glasses have their catalogue n_d and Abbe numbers, the fitted series follows the
// Sellmeier law, each spectral photon is refracted by its own wavelength's index (checked with
// Snell's law and the law's own index, photon by photon), the stored power does not depend on
// the dispersion, and an index that does not vary gives today's image.
#include <gtest/gtest.h>

#include <cmath>

#include "core/dispersion.h"
#include "core/error.h"
#include "core/scene.h"
#include "cpu/pipeline.h"
#include "render/progressive.h"
#include "render/renderer.h"
#include "shared/optics.h"
#include "shared/spectrum.h"
#include "shared/trace.h"
#include "test_scenes.h"

namespace caustics {
namespace {

using glm::dvec3;

TEST(Spectrum, UniformWavelengthsSumToWhite) {
  // The normalisation constants are the means they claim to be.
  const int n = 200000;
  dvec3 sum(0.0);
  for (int i = 0; i < n; ++i) sum += dvec3(spectral_rgb_weight(spectrum_wavelength((i + 0.5f) / n)));
  sum /= double(n);
  EXPECT_NEAR(sum.x, 1.0, 1e-4);
  EXPECT_NEAR(sum.y, 1.0, 1e-4);
  EXPECT_NEAR(sum.z, 1.0, 1e-4);
  // And the colours are the spectrum's: red at the C line, blue at F, little of either at d.
  const vec3 red = spectral_rgb_weight(FRAUNHOFER_C_NM), blue = spectral_rgb_weight(FRAUNHOFER_F_NM);
  EXPECT_GT(red.x, 5.0f * std::max(red.y, red.z));
  EXPECT_GT(blue.z, 2.0f * blue.x);
  EXPECT_LT(glm::length(spectral_rgb_weight(300.0f)), 1e-3f) << "nothing beyond the visible range";
}

struct Catalogue {
  const char* name;
  double nd, abbe;
};

TEST(Dispersion, NamedGlassesHaveTheirCatalogueIndicesAndAbbeNumbers) {
  // n_d and V_d = (n_d - 1) / (n_F - n_C) from the makers' data sheets (Schott N-BK7 1.5168 and
  // 64.17, F2 1.62004 and 36.37; fused silica 1.4585 and 67.82) and the usual figures for
  // diamond (2.4175, 55.3) and water at 20 C (1.3330, 55.8; Daimon and Masumura's fit gives
  // 1.3334 at the d line, hence its wider tolerance).
  for (const Catalogue& c : {Catalogue{"BK7", 1.5168, 64.17}, Catalogue{"flint", 1.62004, 36.37},
                             Catalogue{"fused-silica", 1.4585, 67.82},
                             Catalogue{"diamond", 2.4175, 55.3}, Catalogue{"water", 1.3330, 55.8}}) {
    SCOPED_TRACE(c.name);
    const std::optional<DispersionLaw> law = dispersion_preset(c.name);
    ASSERT_TRUE(law);
    const FittedDispersion fit = fit_dispersion(*law);
    EXPECT_NEAR(fit.ior, c.nd, std::string(c.name) == "water" ? 6e-4 : 2e-4);
    EXPECT_LT(fit.max_error, 2e-4) << "the series departs from the Sellmeier law";
    Material m{vec3(1.0f), MATERIAL_GLASS, vec3(0.0f), fit.ior, fit.dispersion, 0.0f, vec3(0.0f), 0.0f};
    const double v = (dispersive_ior(m, FRAUNHOFER_D_NM) - 1.0) /
                     (dispersive_ior(m, FRAUNHOFER_F_NM) - dispersive_ior(m, FRAUNHOFER_C_NM));
    EXPECT_NEAR(v, c.abbe, 0.02 * c.abbe);
  }
  EXPECT_FALSE(dispersion_preset("unobtainium"));
}

TEST(Dispersion, AnAbbeNumberGivesThatAbbeNumber) {
  DispersionLaw law;
  law.form = DispersionLaw::Form::abbe;
  law.nd = 1.7;
  law.abbe = 30.0;
  const FittedDispersion fit = fit_dispersion(law);
  Material m{vec3(1.0f), MATERIAL_GLASS, vec3(0.0f), fit.ior, fit.dispersion, 0.0f, vec3(0.0f), 0.0f};
  EXPECT_NEAR(fit.ior, 1.7f, 1e-6f);
  EXPECT_NEAR((dispersive_ior(m, FRAUNHOFER_D_NM) - 1.0f) /
                  (dispersive_ior(m, FRAUNHOFER_F_NM) - dispersive_ior(m, FRAUNHOFER_C_NM)),
              30.0f, 0.01f);
  EXPECT_LT(fit.max_error, 1e-6);
}

// A thick slab of dispersive glass (y in [1, 2], wide in x and z) under a point light off to the
// side: each photon enters the top face obliquely, crosses the slab refracted by its own index,
// leaves parallel to how it came, and lands on the floor displaced by an amount that depends on
// that index. The landing point, predicted in double with the law's own index (not the fitted
// series the renderer uses), for every stored photon.
Scene slab_scene(const char* glass) {
  Scene s;
  s.name = "test-slab";
  const FittedDispersion fit = fit_dispersion(*dispersion_preset(glass));
  s.materials = {test_scenes::diffuse(vec3(0.8f)),
                 Material{vec3(1.0f), MATERIAL_GLASS, vec3(0.0f), fit.ior, fit.dispersion, 0.0f, vec3(0.0f), 0.0f}};
  s.material_names = {"floor", "glass"};
  s.shapes.push_back(Shape{SHAPE_PLANE, 0, 0, 0, vec4(0.0f, 1.0f, 0.0f, 0.0f), vec4(0.0f)});
  s.shapes.push_back(Shape{SHAPE_BOX, 1, 0, 0, vec4(-20.0f, 1.0f, -20.0f, 0.0f), vec4(20.0f, 2.0f, 20.0f, 0.0f)});
  Light l{};
  l.type = LIGHT_POINT_AIMED;
  l.grid_x = l.grid_y = 64;
  l.position = vec3(-4.0f, 6.0f, 0.0f);
  l.power = vec3(100.0f);
  l.corner = vec3(-0.2f, 2.0f, -0.2f);
  l.edge_u = vec3(0.4f, 0.0f, 0.0f);
  l.edge_v = vec3(0.0f, 0.0f, 0.4f);
  s.lights.push_back(l);
  s.has_bounds = true;
  s.bounds_min = vec3(-20.0f, 0.0f, -20.0f);
  s.bounds_max = vec3(20.0f, 8.0f, 20.0f);
  finalize_scene(s);
  return s;
}

TEST(Dispersion, EachPhotonIsRefractedByItsOwnWavelengthsIndex) {
  const Scene scene = slab_scene("flint");
  const DispersionLaw law = *dispersion_preset("flint");
  RenderSettings s = default_settings(scene);
  const FrameParams frame = make_frame_params(scene, s, initial_grid(scene, s));
  ASSERT_NE(frame.flags & FRAME_SPECTRAL, 0u);
  const SceneBuffers buffers = cpu::scene_buffers(scene, frame);
  const std::vector<Photon> map = cpu::trace_photons(buffers, 2);
  double worst = 0, shortest = 1e9, longest = 0;
  int stored = 0;
  for (uint i = 0; i < map.size(); ++i) {
    const Photon& p = map[i];
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    ++stored;
    Ray ray;
    vec3 power;
    ASSERT_TRUE(emit_photon(buffers, i, ray, power));
    const dvec3 o(ray.origin), d(ray.dir);
    const double n = law.index(p.wavelength);
    // Into the top face (y = 2), Snell's law in the plane of incidence, down to y = 1, out
    // parallel to the incoming ray, down to the floor.
    const dvec3 top = o + d * ((2.0 - o.y) / d.y);
    const double sin_i = std::sqrt(d.x * d.x + d.z * d.z), sin_t = sin_i / n;
    const double tan_t = sin_t / std::sqrt(1.0 - sin_t * sin_t), tan_i = sin_i / -d.y;
    const dvec3 across = sin_i > 0 ? dvec3(d.x, 0.0, d.z) / sin_i : dvec3(0.0);
    const dvec3 floor = top + across * (1.0 * tan_t + 1.0 * tan_i);
    worst = std::max(worst, glm::length(dvec3(p.position.x, 0.0, p.position.z) -
                                        dvec3(floor.x, 0.0, floor.z)));
    shortest = std::min(shortest, double(p.wavelength));
    longest = std::max(longest, double(p.wavelength));
  }
  ASSERT_GT(stored, 4000);
  EXPECT_LT(worst, 2e-4) << "a photon landed away from Snell's law at its wavelength";
  EXPECT_LT(shortest, 385.0);  // the spectrum is covered
  EXPECT_GT(longest, 775.0);
}

// A 60-degree prism of F2 flint, its apex up, lit by a point light 1000 units away whose beam
// meets the left face near minimum deviation; a screen 10^5 units to the right. The deviation of
// the F, d and C lines, measured from where their photons land, is Snell's law's for the glass's
// Sellmeier index (shared/spectrum.h's fitted series is what the renderer bends by).
TEST(Dispersion, APrismDeviatesEachLineAsSnellsLawSays) {
  const DispersionLaw law = *dispersion_preset("flint");
  const FittedDispersion fit = fit_dispersion(law);
  const double apex = 60.0 * PI / 180.0, h = 1.0 / std::tan(apex / 2.0);
  Scene scene;
  scene.name = "test-prism";
  scene.materials = {test_scenes::diffuse(vec3(0.8f)),
                     Material{vec3(1.0f), MATERIAL_GLASS, vec3(0.0f), fit.ior, fit.dispersion, 0.0f, vec3(0.0f), 0.0f}};
  scene.material_names = {"screen", "flint"};
  scene.shapes.push_back(Shape{SHAPE_PRISM, 1, 0, 0, vec4(0.0f, 0.0f, 0.0f, 1.0f),
                               vec4(1.0f, float(h), 0.0f, 0.0f)});
  scene.shapes.push_back(Shape{SHAPE_PLANE, 0, 0, 0, vec4(-1.0f, 0.0f, 0.0f, -1e5f), vec4(0.0f)});
  // Minimum deviation at n_d: incidence asin(n sin(A/2)) from the left face's inward normal,
  // which points 30 degrees below +x.
  const double n_d = law.index(FRAUNHOFER_D_NM);
  const double incidence = std::asin(n_d * std::sin(apex / 2.0));
  const double heading = -apex / 2.0 + incidence;  // above +x
  const dvec3 dir(std::cos(heading), std::sin(heading), 0.0);
  const dvec3 face_centre(-0.5, h / 2.0, 0.0), along_face(0.5, h / 2.0, 0.0);
  Light l{};
  l.type = LIGHT_POINT_AIMED;
  l.grid_x = l.grid_y = 128;
  l.position = vec3(face_centre - 1000.0 * dir);
  l.power = vec3(1e6f);
  l.corner = vec3(face_centre - 0.05 * along_face / glm::length(along_face) - dvec3(0, 0, 0.05));
  l.edge_u = vec3(0.1 * along_face / glm::length(along_face));
  l.edge_v = vec3(0.0f, 0.0f, 0.1f);
  scene.lights.push_back(l);
  scene.has_bounds = true;
  scene.bounds_min = vec3(-1e5f, -1e5f, -10.0f);
  scene.bounds_max = vec3(1e5f, 1e5f, 10.0f);
  finalize_scene(scene);
  RenderSettings s = default_settings(scene);
  const FrameParams frame = make_frame_params(scene, s, initial_grid(scene, s));
  const SceneBuffers buffers = cpu::scene_buffers(scene, frame);
  const std::vector<Photon> map = cpu::trace_photons(buffers, 2);

  // Deviation by Snell's law for an incidence angle and an index (the prism's apex angle A):
  // refracted into the glass, onto the second face at A minus that, out again.
  auto snell_deviation = [&](double theta1, double n) {
    const double theta2 = std::asin(std::sin(theta1) / n), theta3 = apex - theta2;
    return theta1 + std::asin(n * std::sin(theta3)) - apex;
  };
  const dvec3 centre(0.0, h / 3.0, 0.0);
  const dvec3 inward(std::cos(-apex / 2.0), std::sin(-apex / 2.0), 0.0);
  const double lines[3] = {FRAUNHOFER_F_NM, FRAUNHOFER_D_NM, FRAUNHOFER_C_NM};
  double measured[3] = {}, predicted[3] = {};
  int counts[3] = {};
  for (uint i = 0; i < map.size(); ++i) {
    const Photon& p = map[i];
    if ((p.flags & PHOTON_VALID) == 0u) continue;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(p.wavelength - lines[k]) > 1.5) continue;
      Ray ray;
      vec3 power;
      ASSERT_TRUE(emit_photon(buffers, i, ray, power));
      const dvec3 in = glm::normalize(dvec3(ray.dir));
      // The way out, from the prism to where the photon landed: 10^5 units away, the exit's
      // place on the face (within a unit of the centre) moves it by 10^-5 rad at most.
      const dvec3 out = glm::normalize(dvec3(p.position) - centre);
      measured[k] += std::acos(glm::dot(in, out));
      predicted[k] += snell_deviation(std::acos(glm::dot(in, inward)), law.index(p.wavelength));
      ++counts[k];
    }
  }
  for (int k = 0; k < 3; ++k) {
    ASSERT_GT(counts[k], 20) << lines[k] << " nm";
    measured[k] /= counts[k];
    predicted[k] /= counts[k];
    EXPECT_NEAR(measured[k] * 180.0 / PI, predicted[k] * 180.0 / PI, 0.005) << lines[k] << " nm";
  }
  // Blue bends most: F2 spreads F from C by about 1.7 degrees here.
  std::printf("deviation F %.4f d %.4f C %.4f degrees (Snell: %.4f %.4f %.4f)\n",
              measured[0] * 180.0 / PI, measured[1] * 180.0 / PI, measured[2] * 180.0 / PI,
              predicted[0] * 180.0 / PI, predicted[1] * 180.0 / PI, predicted[2] * 180.0 / PI);
  EXPECT_GT(measured[0], measured[1]);
  EXPECT_GT(measured[1], measured[2]);
  EXPECT_NEAR((measured[0] - measured[2]) * 180.0 / PI, (predicted[0] - predicted[2]) * 180.0 / PI,
              0.005);
  EXPECT_GT((measured[0] - measured[2]) * 180.0 / PI, 1.0);
}

TEST(Dispersion, TheStoredPowerDoesNotDependOnTheDispersion) {
  // The same glass (n_d) with and without its dispersion: the photons' power, summed, is the
  // same per channel (the spectral weights average to 1 over the stratified wavelengths).
  auto stored_power = [](const char* glass, bool dispersive) {
    Scene scene = slab_scene(glass);
    if (!dispersive) scene.materials[1].dispersion = vec3(0.0f);
    RenderSettings s = default_settings(scene);
    const FrameParams frame = make_frame_params(scene, s, initial_grid(scene, s));
    dvec3 sum(0.0);
    for (const Photon& p : cpu::trace_photons(cpu::scene_buffers(scene, frame), 2))
      if (p.flags & PHOTON_VALID) sum += dvec3(p.power);
    return sum;
  };
  for (const char* glass : {"BK7", "flint", "diamond"}) {
    const dvec3 plain = stored_power(glass, false), spectral = stored_power(glass, true);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(spectral[c] / plain[c], 1.0, 0.01) << glass << " " << c;
  }
}

TEST(Dispersion, AnIndexThatDoesNotVaryGivesTodaysImage) {
  // The glass sphere's scene with a dispersion too small to bend anything (B = 1e-9): photons
  // and camera paths through the glass go spectral, each with its own colour, and the passes'
  // mean is the RGB image's, brightness and colour alike.
  Scene plain = load_scene("glass-sphere");
  set_photon_grid(plain, 96, 96);
  Scene spectral = plain;
  for (Material& m : spectral.materials)
    if (m.type == MATERIAL_GLASS) m.dispersion = vec3(1e-9f, 0.0f, 0.0f);
  RenderSettings s = default_settings(plain);
  s.image_width = 64;
  s.image_height = 36;
  s.grid = GRID_HASHED;
  ASSERT_NE(make_frame_params(spectral, s, initial_grid(spectral, s)).flags & FRAME_SPECTRAL, 0u);
  std::unique_ptr<Device> cpu = open_device({.backend = Backend::cpu, .threads = 2});
  auto mean_of = [&](const Scene& scene) {
    std::unique_ptr<Renderer> r = cpu->make_renderer(scene, s, {});
    ProgressiveRender passes(*r, scene, s, {});
    passes.run({.passes = 24});
    dvec3 sum(0.0);
    const Image image = passes.image();
    for (const vec3& p : image.pixels) sum += dvec3(p);
    return sum / double(image.pixels.size());
  };
  const dvec3 a = mean_of(plain), b = mean_of(spectral);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(b[c] / a[c], 1.0, 0.01) << c;
}

}  // namespace
}  // namespace caustics
