// The JSON scene format (docs/scene-format.md is its manual): parsing with line numbers, then
// field-by-field validation into the scene model.
//
// nlohmann::json's DOM keeps no source positions, yet every error must name its line. So the
// text is parsed through nlohmann's SAX interface with our own handler, which builds the DOM and
// records, for every value, the line it starts on, keyed (once parsed) by the value's address. The lexer reads the
// text through a counting iterator, and each SAX callback reads the counter: it holds the line
// of the last non-blank character consumed, which is the end of the token just reported (a
// number is only ended by the character after it, hence "non-blank": a newline there must not
// count). The validator then walks the DOM with (value, field path) pairs, so any message can
// say "<file>:<line>: <field path>: <what>".
//
// Hostile files cost time and memory linear in their size: nesting is limited (kMaxNesting), no
// step searches an object by key except for the few fixed fields of a section, and a NUL byte
// (where nlohmann's lexer would stop reading, silently) is an error.
//
// Every object is checked for unknown fields, so a typo ("raduis") is an error, never a silently
// ignored key that leaves a default in place.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "core/checks.h"
#include "core/dispersion.h"
#include "core/error.h"
#include "core/mesh.h"
#include "core/names.h"
#include "core/scene.h"
#include "core/settings.h"
#include "shared/optics.h"
#include "shared/spectrum.h"

namespace caustics {

namespace {

// ordered_json keeps the members in file order, so materials get their indices in the order
// they are written (and messages list fields as the user wrote them).
using Json = nlohmann::ordered_json;

// ---- Parsing with line numbers ------------------------------------------------------------------

// Where the lexer is in the text: shared by the iterator copies nlohmann makes.
struct LineCounter {
  const std::string* text = nullptr;
  int line = 1;        // line of the next character to be read
  int token_line = 1;  // line of the last non-blank character read
};

// A char iterator over the text that advances the counter as the lexer consumes characters.
class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(LineCounter* counter, size_t pos) : counter_(counter), pos_(pos) {}

  reference operator*() const { return (*counter_->text)[pos_]; }
  CountingIterator& operator++() {
    char c = (*counter_->text)[pos_++];
    if (c == '\n') {
      ++counter_->line;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      counter_->token_line = counter_->line;
    }
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const CountingIterator& other) const { return pos_ == other.pos_; }
  bool operator!=(const CountingIterator& other) const { return pos_ != other.pos_; }

 private:
  LineCounter* counter_;
  size_t pos_;
};

// Deeper nesting is refused: no scene needs more than 5 levels, and the line table, the DOM and
// nlohmann's destructor all walk it. docs/errors.md states the limit.
constexpr size_t kMaxNesting = 64;

// The line of every value of the DOM, keyed by the value's address (stable once parsing is
// done). For a member it is the line of its key (where a reader looks for "the field"); for an
// array element or the root, the line its value starts on.
using LineTable = std::unordered_map<const Json*, int>;

// The SAX handler: builds the DOM like nlohmann's own, plus the lines of its values in document
// order (SAX events come in pre-order), which lines_by_value() then ties to the values' final
// addresses. Everything is linear in the text: objects are appended to without nlohmann's
// (linear) key search, duplicate keys are found with a hash set per open object, and each open
// level keeps only its own display path.
class DomBuilder {
 public:
  explicit DomBuilder(const LineCounter& counter) : counter_(counter) {
    stack_.reserve(kMaxNesting);  // the frames never move
  }

  Json root;
  // Set when parsing stopped on an error (syntax, a duplicate key, too deep).
  int error_line = 0;
  std::string error_field;
  std::string error_message;

  bool null() { return scalar(Json(nullptr)); }
  bool boolean(bool v) { return scalar(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return scalar(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return scalar(Json(v)); }
  bool number_float(Json::number_float_t v, const Json::string_t&) { return scalar(Json(v)); }
  bool string(Json::string_t& v) { return scalar(Json(std::move(v))); }
  bool binary(Json::binary_t&) { return scalar(Json()); }  // never produced by the JSON lexer

  bool start_object(std::size_t) { return open(Json::object()); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_object() {
    // Moved in once, now that the count is known: ordered_map's elements hold a const key, so
    // growing it would copy every member's whole subtree at each reallocation.
    Frame& f = stack_.back();
    Json::object_t& members = f.value->get_ref<Json::object_t&>();
    members.reserve(f.members.size());
    for (auto& m : f.members) members.Container::emplace_back(std::move(m.first), std::move(m.second));
    stack_.pop_back();
    return true;
  }
  bool end_array() {
    stack_.pop_back();
    return true;
  }

  bool key(Json::string_t& k) {
    Frame& f = stack_.back();
    // A repeated key would silently replace the first value: reject it like an unknown field.
    if (!f.keys.insert(k).second) {
      error_line = counter_.token_line;
      error_field = f.path;
      error_message = "duplicate field '" + k + "'";
      return false;
    }
    key_line_ = counter_.token_line;
    f.key = k;
    return true;
  }

  bool parse_error(std::size_t, const std::string& last_token, const Json::exception& e) {
    error_line = counter_.token_line;
    if (e.id == 406) {  // out_of_range.406: a number beyond the double range (1e400)
      error_field = next_path();
      error_message = "number out of range (got " + last_token + ")";
      return false;
    }
    // nlohmann's text is "[json.exception.parse_error.101] parse error at line L, column C:
    // syntax error while parsing ..."; we give our own line, so keep only the part after the
    // position.
    std::string what = e.what();
    size_t column = what.find("column ");
    size_t colon = column == std::string::npos ? std::string::npos : what.find(": ", column);
    error_message = colon == std::string::npos ? what : what.substr(colon + 2);
    return false;
  }

  // The line table of the finished DOM.
  LineTable lines_by_value() const {
    LineTable table;
    table.reserve(lines_.size());
    size_t next = 0;
    tie_lines(root, next, table);
    return table;
  }

 private:
  struct Frame {
    Json* value;
    std::string path;
    std::string key{};                       // objects: the member being read
    std::unordered_set<std::string> keys{};  // objects: the keys read so far
    // Objects: the members until end_object (a vector whose elements move, unlike the
    // ordered_map's; it does not grow while a member is open, so pointers into it hold).
    std::vector<std::pair<std::string, Json>> members{};
  };

  // The display path of the value about to be placed.
  std::string next_path() const {
    if (stack_.empty()) return "";
    const Frame& parent = stack_.back();
    if (parent.value->is_array())
      return parent.path + "[" + std::to_string(parent.value->size()) + "]";
    return parent.path.empty() ? parent.key : parent.path + "." + parent.key;
  }

  // Puts v where the parser is (the root, the next array element, or the member whose key was
  // just read), records its line, and returns it with its display path.
  Frame place(Json&& v) {
    if (stack_.empty()) {
      root = std::move(v);
      lines_.push_back(counter_.token_line);
      return {&root, ""};
    }
    Frame& parent = stack_.back();
    if (parent.value->is_array()) {
      std::string path = next_path();
      parent.value->push_back(std::move(v));
      lines_.push_back(counter_.token_line);
      return {&parent.value->back(), std::move(path)};
    }
    // The key is new (key() checked): no lookup.
    parent.members.emplace_back(parent.key, std::move(v));
    lines_.push_back(key_line_);
    return {&parent.members.back().second, next_path()};
  }

  bool scalar(Json&& v) {
    place(std::move(v));
    return true;
  }
  // The parent's storage does not move while a child is open (nothing else is added to the
  // parent meanwhile), so the pointer into it stays valid until the matching end_*.
  bool open(Json&& v) {
    if (stack_.size() >= kMaxNesting) {
      // The line says where; the path of 64 levels would not help to read it.
      error_line = counter_.token_line;
      error_message = "nested deeper than " + std::to_string(kMaxNesting) + " levels";
      return false;
    }
    stack_.push_back(place(std::move(v)));
    return true;
  }

  // Pre-order, as the values were placed (the nesting is at most kMaxNesting deep).
  void tie_lines(const Json& v, size_t& next, LineTable& table) const {
    table.emplace(&v, lines_[next++]);
    if (v.is_object()) {
      for (const auto& member : v.get_ref<const Json::object_t&>()) tie_lines(member.second, next, table);
    } else if (v.is_array()) {
      for (const Json& element : v) tie_lines(element, next, table);
    }
  }

  const LineCounter& counter_;
  std::vector<Frame> stack_;
  std::vector<int> lines_;  // per value, in document order
  int key_line_ = 0;        // line of the key just read
};

// ---- Validation ---------------------------------------------------------------------------------

// One value of the DOM with its path for messages ("shapes[2].radius"); its address keys the
// line table.
struct Node {
  const Json* value;
  std::string path;
  const Json& operator*() const { return *value; }
  const Json* operator->() const { return value; }
};

const char* json_kind(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
    case Json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

std::string join(std::initializer_list<const char*> names) {
  std::string s;
  for (const char* n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

std::string format_vec(vec3 v) {
  std::ostringstream s;
  s << "[" << v.x << ", " << v.y << ", " << v.z << "]";
  return s.str();
}

// The field-by-field reader. Every accessor either returns a value that is valid for the scene
// model or throws SceneError naming the field and its line.
class Reader {
 public:
  Reader(std::string file, const LineTable& lines) : file_(std::move(file)), lines_(lines) {}

  [[noreturn]] void fail(const Node& n, const std::string& what) const {
    throw SceneError(file_, line(n), n.path, what);
  }

  int line(const Node& n) const {
    auto it = lines_.find(n.value);
    return it == lines_.end() ? 0 : it->second;
  }

  // -- structure

  // Checks that n is an object holding only the given fields.
  void object(const Node& n, std::initializer_list<const char*> fields) const {
    if (!n->is_object()) fail(n, std::string("expected an object, got ") + json_kind(*n));
    for (auto it = n->begin(); it != n->end(); ++it) {
      bool known = false;
      for (const char* f : fields) known = known || it.key() == f;
      if (!known) {
        // The field's own line, the object's path: "shapes[0]: unknown field 'raduis'".
        Node field = member(n, it);
        throw SceneError(file_, line(field), n.path,
                         "unknown field '" + it.key() + "' (known: " + join(fields) + ")");
      }
    }
  }

  // The member an iterator over obj is at (no lookup: objects may be large, as materials).
  Node member(const Node& obj, Json::const_iterator it) const {
    return {&it.value(), obj.path.empty() ? it.key() : obj.path + "." + it.key()};
  }

  // A named member: a linear search, used only for the few fixed fields of an object.
  std::optional<Node> optional(const Node& obj, const std::string& key) const {
    auto it = obj->find(key);
    if (it == obj->end()) return std::nullopt;
    return member(obj, it);
  }

  Node required(const Node& obj, const std::string& key) const {
    auto it = obj->find(key);
    if (it == obj->end()) fail(obj, "missing field '" + key + "'");
    return member(obj, it);
  }

  Node element(const Node& arr, size_t i) const {
    return {&(*arr)[i], arr.path + "[" + std::to_string(i) + "]"};
  }

  // An array of `count` elements (any count when count is 0; then at least `min_count`).
  void array(const Node& n, size_t count, const char* what, size_t min_count = 0) const {
    if (!n->is_array()) fail(n, std::string("expected ") + what + ", got " + json_kind(*n));
    if (count != 0 && n->size() != count)
      fail(n, std::string("expected ") + what + ", got an array of " + std::to_string(n->size()));
    if (n->size() < min_count)
      fail(n, "expected at least " + std::to_string(min_count) + " element" +
                  (min_count == 1 ? "" : "s"));
  }

  // -- scalars

  float number(const Node& n) const {
    if (!n->is_number()) fail(n, std::string("expected a number, got ") + json_kind(*n));
    check(n, float_complaint);
    return float(n->get<double>());
  }
  float positive(const Node& n) const {
    float f = number(n);
    check(n, positive_complaint);
    return f;
  }
  float non_negative(const Node& n) const {
    float f = number(n);
    check(n, non_negative_complaint);
    return f;
  }
  // A core/checks.h check of a number; the value is printed only for the message (printing
  // every number of a large file would be a good part of its loading time).
  void check(const Node& n, std::string (*complaint)(double, const std::string&)) const {
    const double d = n->get<double>();
    if (!complaint(d, std::string()).empty()) fail(n, complaint(d, n->dump()));
  }

  uint integer(const Node& n, uint lo, uint hi) const {
    if (!n->is_number_integer())
      fail(n, std::string("expected an integer, got ") +
                  (n->is_number() ? n->dump() : std::string(json_kind(*n))));
    bool negative = !n->is_number_unsigned() && n->get<int64_t>() < 0;
    uint64_t u = negative ? 0 : n->get<uint64_t>();
    int64_t v = negative ? -1 : int64_t(std::min<uint64_t>(u, uint64_t(INT64_MAX)));
    if (!range_complaint(v, lo, hi, std::string()).empty()) fail(n, range_complaint(v, lo, hi, n->dump()));
    return uint(u);
  }

  std::string string(const Node& n) const {
    if (!n->is_string()) fail(n, std::string("expected a string, got ") + json_kind(*n));
    return n->get<std::string>();
  }

  // -- vectors and colours

  vec3 vector(const Node& n) const {
    array(n, 3, "[x, y, z]");
    return {number(element(n, 0)), number(element(n, 1)), number(element(n, 2))};
  }

  vec3 direction(const Node& n) const {
    vec3 v = vector(n);
    if (!(length(v) > 0.0f)) fail(n, "must be a non-zero vector");
    return v;
  }

  vec2 pair(const Node& n, const char* what) const {
    array(n, 2, what);
    return {number(element(n, 0)), number(element(n, 1))};
  }

  // A colour: one number for grey, or [r, g, b]. Each channel must be >= 0, and <= max_value
  // where that is finite (reflectances).
  vec3 colour(const Node& n, float max_value = std::numeric_limits<float>::infinity()) const {
    if (!n->is_number() && !n->is_array())
      fail(n, std::string("expected a number or [r, g, b], got ") + json_kind(*n));
    vec3 c;
    if (n->is_number()) {
      c = vec3(number(n));
    } else {
      array(n, 3, "a number or [r, g, b]");
      c = {number(element(n, 0)), number(element(n, 1)), number(element(n, 2))};
    }
    if (min(c.x, min(c.y, c.z)) < 0.0f)
      fail(n, "must be >= 0 in every channel (got " + n->dump() + ")");
    if (max(c.x, max(c.y, c.z)) > max_value)
      fail(n, "must be in [0, " + Json(max_value).dump() + "] in every channel (got " + n->dump() +
                  ")");
    return c;
  }

 private:
  std::string file_;
  const LineTable& lines_;
};

// ---- The sections of a scene file ---------------------------------------------------------------

void read_camera(const Reader& r, const Node& n, CameraDesc& cam) {
  r.object(n, {"position", "target", "up", "fov"});
  cam.position = r.vector(r.required(n, "position"));
  Node target = r.required(n, "target");
  cam.target = r.vector(target);
  if (!(length(cam.target - cam.position) > 0.0f)) r.fail(target, "must differ from position");
  // Far apart coordinates (3e38) overflow the view vector's length: say so, not "vertical".
  if (!std::isfinite(length(cam.target - cam.position)))
    r.fail(target, "is too far from position: the distance " + format_vec(cam.target - cam.position) +
                       " overflows a float");
  if (auto up = r.optional(n, "up")) {
    cam.up = r.direction(*up);
    if (!(length(cross(normalize(cam.target - cam.position), normalize(cam.up))) > 1e-3f))
      r.fail(*up, "is parallel to the view direction (target - position)");
  } else if (!(length(cross(normalize(cam.target - cam.position), cam.up)) > 1e-3f)) {
    r.fail(target, "the view direction is vertical: give an 'up' that is not");
  }
  if (auto fov = r.optional(n, "fov")) {
    cam.fov_y_degrees = r.number(*fov);
    if (!(cam.fov_y_degrees > 0.0f && cam.fov_y_degrees < 180.0f))
      r.fail(*fov, "must be in (0, 180) degrees (got " + fov->value->dump() + ")");
  }
}

void read_render(const Reader& r, const Node& n, RenderDefaults& d) {
  r.object(n, {"eps", "depth", "kernel", "width", "height", "exposure"});
  if (auto v = r.optional(n, "eps")) d.eps = r.positive(*v);
  if (auto v = r.optional(n, "depth")) d.max_depth = r.integer(*v, 1u, MAX_TRACE_DEPTH);
  if (auto v = r.optional(n, "kernel")) {
    std::string k = r.string(*v);
    if (!names::kernels.contains(k))
      r.fail(*v, "unknown kernel '" + k + "' (" + names::kernels.list() + ")");
    d.kernel = names::kernels.parse(k);
  }
  if (auto v = r.optional(n, "width")) d.image_width = r.integer(*v, 1u, MAX_IMAGE_SIDE);
  if (auto v = r.optional(n, "height")) d.image_height = r.integer(*v, 1u, MAX_IMAGE_SIDE);
  if (auto v = r.optional(n, "exposure")) d.exposure = r.positive(*v);
}

void read_bounds(const Reader& r, const Node& n, Scene& scene) {
  r.object(n, {"min", "max"});
  scene.bounds_min = r.vector(r.required(n, "min"));
  Node max_node = r.required(n, "max");
  scene.bounds_max = r.vector(max_node);
  vec3 lo = scene.bounds_min;
  vec3 hi = scene.bounds_max;
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    r.fail(max_node, "must exceed min on every axis (min " + format_vec(lo) + ", max " +
                         format_vec(hi) + ")");
  scene.has_bounds = true;
}

// A glass's "dispersion": a named glass ("BK7"), {"abbe": V} with the glass's ior as n_d,
// {"cauchy": [A, B, C?]} or {"sellmeier": [[B, C], ...]} (lambda in um). The named, Cauchy and
// Sellmeier forms give the index themselves: an "ior" beside them is refused.
void read_dispersion(const Reader& r, const Node& n, bool has_ior, Material& mat) {
  DispersionLaw law;
  bool gives_index = true;
  if (n->is_string()) {
    const std::string name = r.string(n);
    std::optional<DispersionLaw> preset = dispersion_preset(name);
    if (!preset)
      r.fail(n, "unknown glass '" + name + "' (" + dispersion_preset_names() + ")");
    law = *preset;
  } else if (n->is_object()) {
    r.object(n, {"abbe", "cauchy", "sellmeier"});
    if (n->size() != 1) r.fail(n, "expected one of abbe, cauchy, sellmeier");
    if (auto v = r.optional(n, "abbe")) {
      law.form = DispersionLaw::Form::abbe;
      law.abbe = r.positive(*v);
      law.nd = mat.ior;
      gives_index = false;
    } else if (auto c = r.optional(n, "cauchy")) {
      r.array(*c, 0, "[A, B] or [A, B, C]", 2);
      if ((*c)->size() > 3) r.fail(*c, "expected [A, B] or [A, B, C]");
      law.form = DispersionLaw::Form::cauchy;
      for (size_t i = 0; i < (*c)->size(); ++i) law.cauchy.push_back(r.number(r.element(*c, i)));
      if (!(law.cauchy[0] > 0.0)) r.fail(r.element(*c, 0), "A must be > 0");
    } else {
      Node s = *r.optional(n, "sellmeier");
      r.array(s, 0, "[[B, C], ...]", 1);
      if (s->size() > 6) r.fail(s, "at most 6 terms");
      law.form = DispersionLaw::Form::sellmeier;
      for (size_t i = 0; i < s->size(); ++i) {
        const vec2 bc = r.pair(r.element(s, i), "[B, C]");
        if (!(bc.y >= 0.0f)) r.fail(r.element(s, i), "C must be >= 0 (a resonance, um^2)");
        law.sellmeier.push_back({double(bc.x), double(bc.y)});
      }
    }
  } else {
    r.fail(n, std::string("expected a glass's name or an object (abbe, cauchy, sellmeier), got ") +
                  json_kind(*n));
  }
  if (gives_index && has_ior)
    r.fail(n, "gives the index itself: leave out the material's ior (or use {\"abbe\": V})");
  for (double nm : {double(SPECTRUM_MIN_NM), double(FRAUNHOFER_D_NM), double(SPECTRUM_MAX_NM)}) {
    const double index = law.index(nm);
    if (!(index > 0.0) || !std::isfinite(index))
      r.fail(n, "gives no positive index at " + std::to_string(int(nm)) + " nm");
  }
  const FittedDispersion fit = fit_dispersion(law);
  mat.ior = fit.ior;
  mat.dispersion = fit.dispersion;
}

void read_materials(const Reader& r, const Node& n, Scene& scene) {
  if (!n->is_object())
    r.fail(n, std::string("expected an object (name -> material), got ") + json_kind(*n));
  if (n->empty()) r.fail(n, "at least one material is needed");
  for (auto it = n->begin(); it != n->end(); ++it) {
    Node m = r.member(n, it);
    if (it.key().empty()) r.fail(m, "a material name must not be empty");
    if (!m->is_object()) r.fail(m, std::string("expected an object, got ") + json_kind(*m));
    Node type_node = r.required(m, "type");
    std::string type = r.string(type_node);
    Material mat{};
    mat.color = vec3(1.0f);
    mat.absorption = vec3(0.0f);
    mat.ior = 1.0f;
    if (type == "diffuse") {
      r.object(m, {"type", "albedo"});
      mat.type = MATERIAL_DIFFUSE;
      mat.color = vec3(0.8f);
      if (auto v = r.optional(m, "albedo")) mat.color = r.colour(*v, 1.0f);
    } else if (type == "mirror") {
      r.object(m, {"type", "reflectance"});
      mat.type = MATERIAL_MIRROR;
      mat.color = vec3(0.95f);
      if (auto v = r.optional(m, "reflectance")) mat.color = r.colour(*v, 1.0f);
    } else if (type == "glass") {
      r.object(m, {"type", "ior", "absorption", "dispersion", "outside"});
      mat.type = MATERIAL_GLASS;
      mat.ior = 1.5f;
      std::optional<Node> ior = r.optional(m, "ior");
      if (ior) mat.ior = r.positive(*ior);
      if (auto v = r.optional(m, "absorption")) mat.absorption = r.colour(*v);
      if (auto v = r.optional(m, "dispersion")) read_dispersion(r, *v, ior.has_value(), mat);
    } else {
      r.fail(type_node, "unknown material type '" + type + "' (diffuse, mirror, glass)");
    }
    scene.materials.push_back(mat);
    scene.material_names.push_back(it.key());
  }
  // Interfaces: a glass whose outer side is another glass (water inside a glass) takes that
  // one's index and absorption there, once every material is known.
  size_t i = 0;
  for (auto it = n->begin(); it != n->end(); ++it, ++i) {
    Node m = r.member(n, it);
    std::optional<Node> outside = r.optional(m, "outside");
    if (!outside) continue;
    const std::string name = r.string(*outside);
    if (name == "air") continue;
    auto found = std::find(scene.material_names.begin(), scene.material_names.end(), name);
    if (found == scene.material_names.end())
      r.fail(*outside, "unknown material '" + name + "' (a glass material of this file, or air)");
    const Material& other = scene.materials[size_t(found - scene.material_names.begin())];
    if (other.type != MATERIAL_GLASS)
      r.fail(*outside, "'" + name + "' is not glass: the medium outside must be glass or air");
    if (size_t(found - scene.material_names.begin()) == i)
      r.fail(*outside, "a material cannot be its own outside");
    scene.materials[i].outside_ior = other.ior;
    scene.materials[i].outside_absorption = other.absorption;
  }
}

// Material name -> index: shapes name their material, and a scene may have many of both.
using MaterialIds = std::unordered_map<std::string, uint>;

uint material_index(const Reader& r, const Node& n, const Scene& scene, const MaterialIds& ids) {
  std::string name = r.string(n);
  auto it = ids.find(name);
  if (it != ids.end()) return it->second;
  // The first few names: a scene may have thousands, and the message is one line.
  constexpr size_t kListed = 12;
  std::string known;
  for (size_t i = 0; i < std::min(kListed, scene.material_names.size()); ++i)
    known += (i ? ", " : "") + scene.material_names[i];
  if (scene.material_names.size() > kListed)
    known += ", and " + std::to_string(scene.material_names.size() - kListed) + " more";
  r.fail(n, "unknown material '" + name + "' (materials: " + known + ")");
}

void read_blobs(const Reader& r, const Node& n, Scene& scene, Shape& shape) {
  r.array(n, 0, "an array of blobs", 1);
  if (n->size() > MAX_BLOBS_PER_SHAPE)
    r.fail(n, "at most " + std::to_string(MAX_BLOBS_PER_SHAPE) + " blobs per shape (got " +
                  std::to_string(n->size()) + "); split them into several metaballs shapes");
  shape.first = uint(scene.blobs.size());
  shape.count = uint(n->size());
  float total_weight = 0.0f;
  for (size_t i = 0; i < n->size(); ++i) {
    Node b = r.element(n, i);
    r.object(b, {"center", "radius", "weight"});
    Blob blob{};
    blob.center = r.vector(r.required(b, "center"));
    blob.radius = r.positive(r.required(b, "radius"));
    blob.weight = 1.0f;
    if (auto w = r.optional(b, "weight")) blob.weight = r.positive(*w);
    total_weight += blob.weight;
    scene.blobs.push_back(blob);
  }
  if (!(shape.p0.w < total_weight))
    r.fail(n, "the threshold (" + Json(shape.p0.w).dump() +
                  ") must be below the blobs' total weight (" + Json(total_weight).dump() +
                  "), else the surface is empty");
}

// Geometry a shape would add: refused where it cannot fit in memory, since a few numbers in a
// file (a lathe's segments, a water surface's cells) or one line naming a big mesh file can ask
// for billions of triangles. About 200 bytes a triangle (its vertices, the source and leaf
// lists, the BVH and the builder's records) and 64 a vertex, with the scene's geometry so far.
void check_geometry_memory(const Reader& r, const Node& n, const Scene& scene, uint64_t triangles,
                           uint64_t vertices, const std::string& what) {
  const uint64_t needed = 200u * (triangles + scene.triangles.size()) +
                          64u * (vertices + scene.vertices.size());
  const uint64_t available = available_memory();
  if (available > 0 && needed > available)
    r.fail(n, what + " would make " + std::to_string(triangles) + " triangles, needing about " +
                  std::to_string(needed >> 20) + " MiB of memory with the scene's other geometry, but " +
                  std::to_string(available >> 20) + " MiB are available");
}

// {"scale": s or [x, y, z], "rotate": {"axis": [x, y, z], "degrees": d}, "translate": [x, y, z]}:
// scale, then rotate, then translate.
glm::mat4 read_transform(const Reader& r, const Node& n) {
  r.object(n, {"scale", "rotate", "translate"});
  glm::mat4 m(1.0f);
  if (auto t = r.optional(n, "translate")) m = glm::translate(m, r.vector(*t));
  if (auto rot = r.optional(n, "rotate")) {
    r.object(*rot, {"axis", "degrees"});
    vec3 axis = normalize(r.direction(r.required(*rot, "axis")));
    float degrees = r.number(r.required(*rot, "degrees"));
    m = glm::rotate(m, degrees * PI / 180.0f, axis);
  }
  if (auto sc = r.optional(n, "scale")) {
    vec3 v = (*sc)->is_number() ? vec3(r.positive(*sc)) : r.vector(*sc);
    if (!(v.x > 0.0f && v.y > 0.0f && v.z > 0.0f)) r.fail(*sc, "every factor must be > 0");
    m = glm::scale(m, v);
  }
  return m;
}

// How a mesh gets its shading normals: "file" (the file's where it has them, else smooth),
// "smooth" (computed, with the crease angle), "flat".
void shade_mesh(const Reader& r, const Node& n, TriangleMesh& mesh, bool has_file_normals) {
  std::string mode = "file";
  std::optional<Node> mode_node = r.optional(n, "normals");
  if (mode_node) mode = r.string(*mode_node);
  float crease = 60.0f;
  if (auto c = r.optional(n, "crease_angle")) {
    crease = r.non_negative(*c);
    if (!(crease <= 180.0f)) r.fail(*c, "must be in [0, 180] degrees");
  }
  if (mode == "flat") {
    smooth_normals(mesh, 0.0f);
  } else if (mode == "smooth" || (mode == "file" && !has_file_normals)) {
    smooth_normals(mesh, crease);
  } else if (mode == "file") {
    orient_by_normals(mesh);
  } else {
    r.fail(*mode_node, "unknown normals '" + mode + "' (file, smooth, flat)");
  }
}

// The mesh files a scene names, found relative to the scene file, each read once however many
// shapes place it (instances), with the scene materials its own materials became.
struct MeshFiles {
  std::string base_dir;
  struct Loaded {
    MeshFile file;
    std::string name;             // the file's name, for its materials' names
    std::vector<uint> materials;  // scene material of each of the file's, once one is used
  };
  std::map<std::string, Loaded> loaded;  // by the path as resolved
  double load_ms = 0.0;                  // reading and parsing them
};

// The mesh file `file_node` names, read on its first use in the scene; an instance after the
// first is checked for memory with the counts the first read found.
MeshFiles::Loaded& mesh_file(const Reader& r, const Node& file_node, const Scene& scene,
                             MeshFiles& files) {
  std::filesystem::path file(r.string(file_node));
  if (file.is_relative() && !files.base_dir.empty())
    file = std::filesystem::path(files.base_dir) / file;
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(file, ec);
  const std::string key = ec ? file.lexically_normal().string() : resolved.string();
  const std::string what = "mesh '" + file.string() + "'";
  if (auto it = files.loaded.find(key); it != files.loaded.end()) {
    uint64_t triangles = 0;
    uint64_t vertices = 0;
    for (const TriangleMesh& part : it->second.file.parts) {
      triangles += part.triangles.size();
      vertices += part.positions.size();
    }
    check_geometry_memory(r, file_node, scene, triangles, vertices, what);
    return it->second;
  }
  // A folder reads as nothing, a device (/dev/zero) as an endless file.
  const auto status = std::filesystem::status(file, ec);
  if (!ec && status.type() != std::filesystem::file_type::regular)
    r.fail(file_node, what + " is not a regular file");
  if (!ec) {
    // A text mesh takes about 30 bytes a triangle, and loading one about 200 more (above).
    const uint64_t size = std::filesystem::file_size(file, ec);
    if (!ec) check_geometry_memory(r, file_node, scene, size / 30u, size / 60u, what);
  }
  MeshFiles::Loaded loaded;
  try {
    const auto start = std::chrono::steady_clock::now();
    loaded.file = load_mesh_file(file.string());
    files.load_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  } catch (const InputError& e) {
    r.fail(file_node, e.what());
  }
  loaded.name = file.filename().string();
  loaded.materials.assign(loaded.file.materials.size(), ~0u);
  return files.loaded.emplace(key, std::move(loaded)).first->second;
}

// A mesh file's parts as shapes: each of the scene's material where the shape names one, else
// of the file's own (added to the scene's materials as "file:name", once for all instances).
void read_mesh(const Reader& r, const Node& n, Scene& scene, const MaterialIds& ids,
               MeshFiles& files) {
  r.object(n, {"type", "file", "material", "transform", "normals", "crease_angle"});
  MeshFiles::Loaded& source = mesh_file(r, r.required(n, "file"), scene, files);
  glm::mat4 transform(1.0f);
  if (auto t = r.optional(n, "transform")) transform = read_transform(r, *t);
  std::optional<Node> material = r.optional(n, "material");
  std::optional<uint> named;
  if (material) named = material_index(r, *material, scene, ids);
  for (TriangleMesh part : source.file.parts) {  // a copy: the instance's own triangles
    uint m = 0;
    if (named) {
      m = *named;
    } else if (part.material >= 0 && size_t(part.material) < source.file.materials.size()) {
      uint& made = source.materials[size_t(part.material)];
      if (made == ~0u) {
        const MeshMaterial& mm = source.file.materials[size_t(part.material)];
        scene.materials.push_back(mm.material);
        scene.material_names.push_back(
            source.name + ":" + (mm.name.empty() ? std::to_string(part.material) : mm.name));
        made = uint(scene.materials.size() - 1);
      }
      m = made;
    } else {
      r.fail(n, "missing field 'material' (the mesh file gives none for some triangles)");
    }
    const bool has_normals = !part.normals.empty();
    transform_mesh(part, transform);
    shade_mesh(r, n, part, has_normals);
    add_mesh(scene, part, m);
  }
}

// A solid of revolution: {"profile": [[radius, height], ...], "segments": n, "crease_angle":
// degrees, "transform"}; core/mesh.h's lathe_mesh says which way the profile runs.
void read_lathe(const Reader& r, const Node& n, Scene& scene, const MaterialIds& ids) {
  r.object(n, {"type", "profile", "segments", "crease_angle", "material", "transform"});
  Node profile_node = r.required(n, "profile");
  r.array(profile_node, 0, "an array of [radius, height] points", 2);
  std::vector<vec2> profile;
  for (size_t i = 0; i < profile_node->size(); ++i) {
    Node p = r.element(profile_node, i);
    vec2 v = r.pair(p, "[radius, height]");
    if (v.x < 0.0f) r.fail(p, "the radius must be >= 0");
    if (!profile.empty() && profile.back() == v) r.fail(p, "repeats the point before it");
    profile.push_back(v);
  }
  uint segments = 64u;
  if (auto sg = r.optional(n, "segments")) segments = r.integer(*sg, 3u, 1u << 16);
  float crease = 30.0f;
  if (auto c = r.optional(n, "crease_angle")) {
    crease = r.non_negative(*c);
    if (!(crease <= 180.0f)) r.fail(*c, "must be in [0, 180] degrees");
  }
  if (uint64_t(segments) * profile.size() * 2u >= (uint64_t(1) << 31))
    r.fail(profile_node, "too many triangles (segments x profile points)");
  check_geometry_memory(r, n, scene, 2u * uint64_t(segments) * (profile.size() - 1u),
                        2u * uint64_t(segments) * profile.size(), "the lathe");
  TriangleMesh mesh = lathe_mesh(profile, segments, crease);
  if (mesh.triangles.empty()) r.fail(profile_node, "the profile sweeps no surface");
  if (auto t = r.optional(n, "transform")) {
    transform_mesh(mesh, read_transform(r, *t));
  }
  add_mesh(scene, mesh, material_index(r, r.required(n, "material"), scene, ids));
}

// A water surface: {"center": [x, y, z] (at rest), "size": [x, z], "cells": [x, z], "waves":
// [{"amplitude", "wavelength", "direction": [x, z], "phase" (radians), "speed" (phase speed;
// default deep water's, sqrt(g wavelength / 2 pi) with g = 9.81 units/s^2)}], "material"}.
void read_water(const Reader& r, const Node& n, Scene& scene, const MaterialIds& ids) {
  r.object(n, {"type", "center", "size", "cells", "waves", "material"});
  WaterSurface w{};
  const vec3 centre = r.vector(r.required(n, "center"));
  Node size_node = r.required(n, "size");
  const vec2 size = r.pair(size_node, "[x, z]");
  if (!(size.x > 0.0f && size.y > 0.0f)) r.fail(size_node, "must be > 0 on both axes");
  w.corner = vec3(centre.x - 0.5f * size.x, centre.y, centre.z - 0.5f * size.y);
  w.size_x = size.x;
  w.size_z = size.y;
  w.cells_x = w.cells_z = 64u;
  if (auto c = r.optional(n, "cells")) {
    r.array(*c, 2, "[x, z]");
    w.cells_x = r.integer(r.element(*c, 0), 1u, 8192u);
    w.cells_z = r.integer(r.element(*c, 1), 1u, 8192u);
  }
  check_geometry_memory(r, n, scene, 2u * uint64_t(w.cells_x) * w.cells_z,
                        uint64_t(w.cells_x + 1u) * (w.cells_z + 1u), "the water surface");
  std::vector<Wave> waves;
  if (auto list = r.optional(n, "waves")) {
    r.array(*list, 0, "an array of waves");
    for (size_t i = 0; i < (*list)->size(); ++i) {
      Node wn = r.element(*list, i);
      r.object(wn, {"amplitude", "wavelength", "direction", "phase", "speed"});
      Wave wave{};
      wave.amplitude = r.non_negative(r.required(wn, "amplitude"));
      const float length = r.positive(r.required(wn, "wavelength"));
      wave.k = 2.0f * PI / length;
      vec2 dir(1.0f, 0.0f);
      if (auto d = r.optional(wn, "direction")) {
        dir = r.pair(*d, "[x, z]");
        if (!(glm::length(dir) > 0.0f)) r.fail(*d, "must be a non-zero vector");
        dir = normalize(dir);
      }
      wave.dir_x = dir.x;
      wave.dir_z = dir.y;
      if (auto ph = r.optional(wn, "phase")) wave.phase = r.number(*ph);
      wave.omega = std::sqrt(9.81f * wave.k);
      if (auto sp = r.optional(wn, "speed")) wave.omega = wave.k * r.non_negative(*sp);
      waves.push_back(wave);
    }
  }
  add_water(scene, w, waves, material_index(r, r.required(n, "material"), scene, ids));
}

void read_shape(const Reader& r, const Node& n, Scene& scene, const MaterialIds& ids,
                MeshFiles& mesh_files) {
  if (!n->is_object()) r.fail(n, std::string("expected an object, got ") + json_kind(*n));
  Node type_node = r.required(n, "type");
  std::string type = r.string(type_node);
  Shape s{};
  if (type == "mesh") return read_mesh(r, n, scene, ids, mesh_files);
  if (type == "lathe") return read_lathe(r, n, scene, ids);
  if (type == "water") return read_water(r, n, scene, ids);
  if (type == "plane") {
    r.object(n, {"type", "material", "normal", "offset", "point"});
    s.type = SHAPE_PLANE;
    vec3 normal = normalize(r.direction(r.required(n, "normal")));
    auto offset = r.optional(n, "offset");
    auto point = r.optional(n, "point");
    if (offset && point) r.fail(*point, "give either 'offset' or 'point', not both");
    if (!offset && !point) r.fail(n, "missing field 'offset' or 'point'");
    float d = offset ? r.number(*offset) : dot(normal, r.vector(*point));
    s.p0 = vec4(normal, d);
  } else if (type == "box") {
    r.object(n, {"type", "material", "min", "max"});
    s.type = SHAPE_BOX;
    vec3 lo = r.vector(r.required(n, "min"));
    Node max_node = r.required(n, "max");
    vec3 hi = r.vector(max_node);
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
      r.fail(max_node, "must exceed min on every axis (min " + format_vec(lo) + ", max " +
                           format_vec(hi) + ")");
    s.p0 = vec4(lo, 0.0f);
    s.p1 = vec4(hi, 0.0f);
  } else if (type == "sphere") {
    r.object(n, {"type", "material", "center", "radius"});
    s.type = SHAPE_SPHERE;
    vec3 c = r.vector(r.required(n, "center"));
    s.p0 = vec4(c, r.positive(r.required(n, "radius")));
  } else if (type == "metaballs") {
    r.object(n, {"type", "material", "threshold", "blobs"});
    s.type = SHAPE_METABALLS;
    s.p0.w = 0.25f;
    if (auto t = r.optional(n, "threshold")) s.p0.w = r.positive(*t);
    read_blobs(r, r.required(n, "blobs"), scene, s);
  } else if (type == "prism") {
    // A triangular prism along z with its apex up: the base's centre, its width (x), its
    // length (z), and its height or its apex angle.
    r.object(n, {"type", "material", "center", "width", "height", "apex_angle", "length"});
    s.type = SHAPE_PRISM;
    const vec3 c = r.vector(r.required(n, "center"));
    const float width = r.positive(r.required(n, "width"));
    const float length = r.positive(r.required(n, "length"));
    std::optional<Node> height = r.optional(n, "height"), apex = r.optional(n, "apex_angle");
    if (height.has_value() == apex.has_value())
      r.fail(n, "give one of height and apex_angle (degrees)");
    float h = 0.0f;
    if (height) {
      h = r.positive(*height);
    } else {
      const float angle = r.positive(*apex);
      if (!(angle < 180.0f))
        r.fail(*apex, "must be < 180 degrees (got " + std::to_string(angle) + ")");
      h = 0.5f * width / std::tan(0.5f * angle * PI / 180.0f);
    }
    s.p0 = vec4(c, 0.5f * length);
    s.p1 = vec4(0.5f * width, h, 0.0f, 0.0f);
  } else {
    r.fail(type_node, "unknown shape type '" + type +
                          "' (plane, box, sphere, metaballs, prism, mesh, lathe, water)");
  }
  s.material = material_index(r, r.required(n, "material"), scene, ids);
  scene.shapes.push_back(s);
}

// A rectangle given either as {corner, u, v} or as {center, size: [w, h], normal}. In the
// second form the edges are u = w * t, v = h * b with t the projection of +x onto the plane (+z
// when the normal is within ~25 degrees of the x axis) and b = cross(normal, t), so that
// cross(u, v) points along the normal. `default_normal` is used when the normal is optional and
// absent (null: required).
struct Rect {
  vec3 corner{0.0f};
  vec3 u{0.0f};
  vec3 v{0.0f};
};

Rect read_rect(const Reader& r, const Node& n, const vec3* default_normal) {
  bool corner_form = n->contains("corner") || n->contains("u") || n->contains("v");
  bool center_form = n->contains("center") || n->contains("size") || n->contains("normal");
  if (corner_form && center_form)
    r.fail(n, "give the rectangle either as corner/u/v or as center/size/normal, not both");
  Rect rect;
  if (!center_form) {
    rect.corner = r.vector(r.required(n, "corner"));
    rect.u = r.direction(r.required(n, "u"));
    Node v_node = r.required(n, "v");
    rect.v = r.direction(v_node);
    if (!(length(cross(normalize(rect.u), normalize(rect.v))) > 1e-4f))
      r.fail(v_node, "must not be parallel to u");
    return rect;
  }
  vec3 center = r.vector(r.required(n, "center"));
  Node size_node = r.required(n, "size");
  vec2 size = r.pair(size_node, "[width, height]");
  if (!(size.x > 0.0f && size.y > 0.0f))
    r.fail(size_node, "must be > 0 in both directions (got " + size_node->dump() + ")");
  vec3 normal;
  if (default_normal == nullptr) {
    normal = normalize(r.direction(r.required(n, "normal")));
  } else if (auto nn = r.optional(n, "normal")) {
    normal = normalize(r.direction(*nn));
  } else {
    normal = *default_normal;
  }
  vec3 ref = std::abs(normal.x) < 0.9f ? vec3(1.0f, 0.0f, 0.0f) : vec3(0.0f, 0.0f, 1.0f);
  vec3 t = normalize(ref - normal * dot(normal, ref));
  vec3 b = cross(normal, t);
  rect.u = size.x * t;
  rect.v = size.y * b;
  rect.corner = center - 0.5f * rect.u - 0.5f * rect.v;
  return rect;
}

void read_light(const Reader& r, const Node& n, Scene& scene, uint64_t& photons_so_far) {
  if (!n->is_object()) r.fail(n, std::string("expected an object, got ") + json_kind(*n));
  Node type_node = r.required(n, "type");
  std::string type = r.string(type_node);
  Light l{};
  l.shadow_samples = 1u;
  if (type == "point") {
    r.object(n, {"type", "position", "power", "photons", "aim"});
    l.position = r.vector(r.required(n, "position"));
    if (auto aim = r.optional(n, "aim")) {
      r.object(*aim, {"corner", "u", "v", "center", "size", "normal"});
      l.type = LIGHT_POINT_AIMED;
      // Without a normal, the aim rectangle faces the light: what covering an object needs.
      vec3 towards_light(0.0f, 1.0f, 0.0f);
      if ((*aim)->contains("center")) {
        vec3 c = r.vector(r.required(*aim, "center"));
        if (length(l.position - c) > 0.0f) towards_light = normalize(l.position - c);
      }
      Rect rect = read_rect(r, *aim, &towards_light);
      l.corner = rect.corner;
      l.edge_u = rect.u;
      l.edge_v = rect.v;
    } else {
      l.type = LIGHT_POINT;
    }
  } else if (type == "rect") {
    r.object(n, {"type", "power", "photons", "shadow_samples", "corner", "u", "v", "center", "size",
                 "normal"});
    l.type = LIGHT_RECT;
    Rect rect = read_rect(r, n, nullptr);
    l.corner = rect.corner;
    l.edge_u = rect.u;
    l.edge_v = rect.v;
    l.position = rect.corner + 0.5f * rect.u + 0.5f * rect.v;  // its centre, for reports
    l.shadow_samples = 4u;
    if (auto s = r.optional(n, "shadow_samples")) l.shadow_samples = r.integer(*s, 1u, 64u);
  } else {
    r.fail(type_node, "unknown light type '" + type + "' (point, rect)");
  }
  Node power = r.required(n, "power");
  l.power = r.colour(power);
  if (!(l.power.x + l.power.y + l.power.z > 0.0f)) r.fail(power, "must be > 0 in some channel");
  l.grid_x = 256u;
  l.grid_y = 256u;
  auto photons = r.optional(n, "photons");
  if (photons) {
    r.array(*photons, 2, "[PX, PY]");
    l.grid_x = r.integer(r.element(*photons, 0), 1u, MAX_PHOTON_GRID_SIDE);
    l.grid_y = r.integer(r.element(*photons, 1), 1u, MAX_PHOTON_GRID_SIDE);
  }
  // The photon map is indexed by 32-bit signed integers in GLSL.
  photons_so_far += uint64_t(l.grid_x) * l.grid_y;
  if (photons_so_far >= (uint64_t(1) << 31))
    r.fail(photons ? *photons : n, "the lights emit " + std::to_string(photons_so_far) +
                                       " photons in all so far; the photon map holds fewer "
                                       "than 2^31");
  scene.lights.push_back(l);
}

}  // namespace

Scene load_scene_json(const std::string& text, const std::string& file_name) {
  // nlohmann's lexer takes a NUL for the end of the input, which would ignore what follows.
  if (size_t nul = text.find('\0'); nul != std::string::npos) {
    int line = 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(nul), '\n'));
    throw SceneError(file_name, line, "", "a NUL byte (a scene file is UTF-8 text)");
  }
  LineCounter counter;
  counter.text = &text;
  DomBuilder dom(counter);
  bool ok =
      Json::sax_parse(CountingIterator(&counter, 0), CountingIterator(&counter, text.size()), &dom);
  if (!ok) throw SceneError(file_name, dom.error_line, dom.error_field, dom.error_message);

  const LineTable lines = dom.lines_by_value();
  Reader r(file_name, lines);
  Node root{&dom.root, ""};
  if (!root->is_object())
    r.fail(root, std::string("a scene file holds one object, got ") + json_kind(*root));
  r.object(root, {"description", "camera", "render", "bounds", "ambient", "background", "materials",
                  "shapes", "lights"});

  Scene scene;
  scene.name = file_name;
  scene.source = file_name;
  if (auto v = r.optional(root, "description")) r.string(*v);
  read_camera(r, r.required(root, "camera"), scene.camera);
  if (auto v = r.optional(root, "render")) read_render(r, *v, scene.defaults);
  if (auto v = r.optional(root, "bounds")) read_bounds(r, *v, scene);
  if (auto v = r.optional(root, "ambient")) scene.ambient = r.colour(*v);
  if (auto v = r.optional(root, "background")) scene.background = r.colour(*v);
  read_materials(r, r.required(root, "materials"), scene);

  Node shapes = r.required(root, "shapes");
  r.array(shapes, 0, "an array of shapes", 1);
  MaterialIds ids;
  for (size_t i = 0; i < scene.material_names.size(); ++i) ids.emplace(scene.material_names[i], uint(i));
  MeshFiles mesh_files;  // found relative to the scene file
  mesh_files.base_dir = std::filesystem::path(file_name).parent_path().string();
  for (size_t i = 0; i < shapes->size(); ++i)
    read_shape(r, r.element(shapes, i), scene, ids, mesh_files);
  scene.mesh_load_ms = mesh_files.load_ms;
  bool any_finite = false;
  for (const Shape& s : scene.shapes) any_finite = any_finite || s.type != SHAPE_PLANE;
  if (!scene.has_bounds && !any_finite)
    r.fail(shapes, "every shape is an infinite plane, so the voxel grid needs 'bounds' {min, max}");

  Node lights = r.required(root, "lights");
  r.array(lights, 0, "an array of lights", 1);
  uint64_t photons = 0;
  for (size_t i = 0; i < lights->size(); ++i) read_light(r, r.element(lights, i), scene, photons);

  // Fills the derived fields. Its checks repeat the ones above for scenes built in code; a file
  // that got this far passes them (else the error names the file as the scene, without a line).
  finalize_scene(scene);
  return scene;
}

Scene load_scene_file(const std::string& path) {
  // A folder would read as an empty file, a device (a link to /dev/zero) as an endless one.
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (!ec && status.type() != std::filesystem::file_type::regular)
    throw InputError("scene file '" + path + "' is not a regular file");
  // The text, the DOM and the line table take about 12 bytes for each byte of the file: refuse
  // a file that cannot fit before reading it.
  if (!ec) {
    const uint64_t size = std::filesystem::file_size(path, ec);
    const uint64_t needed = 16u * size, available = available_memory();
    if (!ec && available > 0 && needed > available)
      throw InputError("scene file '" + path + "' (" + std::to_string(size >> 20) +
                       " MiB) needs about " + std::to_string(needed >> 20) +
                       " MiB of memory to load, but " + std::to_string(available >> 20) +
                       " MiB are available");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open scene file '" + path + "': " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError("cannot read scene file '" + path + "': " + std::strerror(errno));
  return load_scene_json(text.str(), path);
}

}  // namespace caustics
