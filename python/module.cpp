// The Python module `wrinkles` (its compiled part, wrinkles._wrinkles): the core's dynamic weights,
// the beyond-the-talk measures and the composite on numpy arrays, and glTF characters and rigs through
// wrinkles::io. Arrays are read in place where their layout is one the core reads (float32 rows a
// multiple of 4 bytes apart); every other float layout is copied once. Everything is checked before the
// core sees it, so a wrong shape, dtype, size or index is a TypeError or ValueError with the reason and
// never one of the core's contract stops (which would end the interpreter). The GIL is released while
// the core computes.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "wrinkles/composite.h"
#include "character.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/image.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/masks.h"
#include "wrinkles/strain.h"
#include "wrinkles/thread_pool.h"
#include "wrinkles/topology.h"
#include "wrinkles/weights.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

PyObject* g_error = nullptr;  // wrinkles.Error: a file or data the library refused

// A failed Status as the Python exception of its kind: ValueError for a bad argument,
// FileNotFoundError and OSError for the file system, wrinkles.Error (with .code) for the rest.
[[noreturn]] void raise_status(const wr::Status& s) {
  PyObject* type = g_error;
  if (s.code == wr::Result::invalid_argument)
    type = PyExc_ValueError;
  else if (s.code == wr::Result::file_not_found)
    type = PyExc_FileNotFoundError;
  else if (s.code == wr::Result::io_error)
    type = PyExc_OSError;
  py::object error = py::reinterpret_borrow<py::object>(type)(s.message);
  if (type == g_error) error.attr("code") = wr::to_string(s.code);
  PyErr_SetObject(type, error.ptr());
  throw py::error_already_set();
}

void check(const wr::Status& s) {
  if (!s) raise_status(s);
}

template <class E>
E parse_enum(const std::string& text, const char* what) {
  E value{};
  if (!wr::parse_name(text, value))
    throw py::value_error(std::string(what) + " must be " + wr::name_list<E>(" or ") + ", got '" + text +
                          "'");
  return value;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string shape_wanted(size_t columns, const char* rows) {
  return columns == 1 ? std::string("(") + rows + ",)"
                      : std::string("(") + rows + ", " + std::to_string(columns) + ")";
}

// A float32 array of shape (rows, columns), or (rows,) for one column, as the core reads it: a
// pointer and the bytes between rows. The caller's array itself when its rows are float32, packed
// within a row and a positive multiple of 4 bytes apart; a packed float32 copy otherwise (a list, a
// transposed or reversed view). Other dtypes are a TypeError: a float64 array is not silently rounded.
struct Rows {
  py::object keep;  // holds the data alive (py::object: default-constructing a py::array would call numpy)
  const float* data = nullptr;
  size_t rows = 0;
  size_t stride = 0;  // bytes between rows
};

Rows float_rows(py::handle object, const char* name, size_t columns, const char* rows_name = "N") {
  py::array a;
  if (py::isinstance<py::array>(object)) {
    a = py::reinterpret_borrow<py::array>(object);
    if (!py::isinstance<py::array_t<float>>(a))
      throw py::type_error(std::string(name) + " must be a float32 array, got " +
                           std::string(py::str(a.dtype())) + " (use " + name + ".astype(numpy.float32))");
  } else {
    try {
      a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(object);
    } catch (py::error_already_set&) {
      a = {};
    }
    if (!a)
      throw py::type_error(std::string(name) + " must be an array of numbers of shape " +
                           shape_wanted(columns, rows_name));
  }
  const bool shape_ok = columns == 1 ? a.ndim() == 1 : a.ndim() == 2 && size_t(a.shape(1)) == columns;
  if (!shape_ok)
    throw py::value_error(std::string(name) + " must have shape " + shape_wanted(columns, rows_name) +
                          ", got " + shape_text(a));
  Rows r;
  r.rows = size_t(a.shape(0));
  const py::ssize_t row_stride = a.strides(0);
  const bool packed_row = columns == 1 || a.strides(1) == py::ssize_t(sizeof(float));
  const bool aligned = reinterpret_cast<uintptr_t>(a.data()) % alignof(float) == 0;
  if (!aligned || (r.rows > 1 &&
                   (!packed_row || row_stride < py::ssize_t(columns * sizeof(float)) || row_stride % 4 != 0)))
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  r.keep = a;
  r.data = static_cast<const float*>(a.data());
  r.stride = r.rows > 1 ? size_t(a.strides(0)) : columns * sizeof(float);
  return r;
}

// `what` says where the expected count comes from: "the topology has %zu vertices".
void check_rows(const Rows& r, const char* name, size_t expected, const char* what) {
  if (r.rows == expected) return;
  char because[96];
  std::snprintf(because, sizeof because, what, expected);
  throw py::value_error(std::string(name) + " has " + std::to_string(r.rows) + " rows, but " + because);
}

// A packed copy of (rows, columns) floats.
std::vector<float> packed(const Rows& r, size_t columns) {
  std::vector<float> out(r.rows * columns);
  for (size_t i = 0; i < r.rows; ++i)
    std::memcpy(&out[i * columns], reinterpret_cast<const char*>(r.data) + i * r.stride,
                columns * sizeof(float));
  return out;
}

// A triangle list of shape (F, 3) with any integer dtype: read in place when it is packed uint32,
// else converted (every index checked to be in [0, 2^32)).
struct Indices {
  py::object keep;
  std::vector<uint32_t> converted;
  std::span<const uint32_t> span;
};

Indices index_array(py::handle object) {
  py::array a;
  if (py::isinstance<py::array>(object))
    a = py::reinterpret_borrow<py::array>(object);
  else {
    try {
      a = py::array::ensure(object);
    } catch (py::error_already_set&) {
      a = {};
    }
    if (!a) throw py::type_error("indices must be an integer array of shape (F, 3)");
  }
  const char kind = a.dtype().kind();
  if (a.size() > 0 && kind != 'i' && kind != 'u')
    throw py::type_error("indices must be an integer array (uint32), got " + std::string(py::str(a.dtype())));
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error("indices must have shape (F, 3), got " + shape_text(a));
  Indices out;
  if (py::isinstance<py::array_t<uint32_t>>(a) && (a.flags() & py::array::c_style)) {
    out.keep = a;
    out.span = {static_cast<const uint32_t*>(a.data()), size_t(a.size())};
    return out;
  }
  const auto wide = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (kind == 'u' && a.dtype().itemsize() == 8) {  // uint64 beyond int64 would wrap: check as unsigned
    const auto u = py::array_t<uint64_t, py::array::c_style | py::array::forcecast>::ensure(a);
    const uint64_t* p = u.data();
    for (py::ssize_t i = 0; i < u.size(); ++i)
      if (p[i] > 0xffffffffull)
        throw py::value_error("indices[" + std::to_string(i / 3) + ", " + std::to_string(i % 3) + "] is " +
                              std::to_string(p[i]) + ", beyond uint32");
  }
  const int64_t* p = wide.data();
  out.converted.resize(size_t(wide.size()));
  for (py::ssize_t i = 0; i < wide.size(); ++i) {
    if (p[i] < 0 || p[i] > int64_t(0xffffffff))
      throw py::value_error("indices[" + std::to_string(i / 3) + ", " + std::to_string(i % 3) + "] is " +
                            std::to_string(p[i]) + (p[i] < 0 ? ", negative" : ", beyond uint32"));
    out.converted[size_t(i)] = uint32_t(p[i]);
  }
  out.span = out.converted;
  return out;
}

unsigned thread_count(std::optional<int> threads) {
  if (!threads) return std::clamp(std::thread::hardware_concurrency(), 1u, 256u);
  if (*threads < 1 || *threads > 256)
    throw py::value_error("threads must be in [1, 256], got " + std::to_string(*threads));
  return unsigned(*threads);
}

// A float32 output array of `shape`: `out` itself when given (C-contiguous float32 of that shape,
// written in place), else a new one.
py::array_t<float> output_array(std::optional<py::array> out, std::vector<py::ssize_t> shape) {
  if (!out) return py::array_t<float>(shape);
  py::array a = *out;
  if (!py::isinstance<py::array_t<float>>(a))
    throw py::type_error("out must be a float32 array, got " + std::string(py::str(a.dtype())));
  bool same = size_t(a.ndim()) == shape.size();
  for (size_t d = 0; same && d < shape.size(); ++d) same = a.shape(py::ssize_t(d)) == shape[d];
  if (!same) {
    py::array_t<float> wanted(shape);
    throw py::value_error("out must have shape " + shape_text(wanted) + ", got " + shape_text(a));
  }
  if (!(a.flags() & py::array::c_style) || !a.writeable())
    throw py::value_error("out must be a writeable C-contiguous array");
  return py::reinterpret_borrow<py::array_t<float>>(a);
}

// ---- Temporal state --------------------------------------------------------------------------

struct PyTemporalState {
  wr::TemporalState state;
  size_t values = 0;  // vertex count x channels of its first frame (0 = not started)
  std::mutex mutex;
};

// ---- Topology --------------------------------------------------------------------------------

// A Topology and what its frames reuse: the rest positions (the edge and directional measures are
// built from them on first use), the UVs, scratch and a thread pool. One frame at a time per
// Topology: a second Python thread calling the same one waits (without the GIL) for the first.
struct PyTopology {
  wr::Topology topology;
  std::vector<float> rest, uvs;  // packed; uvs may be empty
  bool has_rest = true;          // false for a loaded cooked topology
  std::mutex mutex;              // guards the caches below
  std::unique_ptr<wr::ThreadPool> pool;
  std::map<unsigned, std::unique_ptr<wr::WeightScratch>> scratch;  // by thread count
  std::unique_ptr<wr::StrainTopology> strain[3];                   // by measure
  std::map<std::pair<int, unsigned>, std::unique_ptr<wr::StrainScratch>> strain_scratch;
};

struct WeightCall {
  float gain_stretch = 1, gain_compress = 1;
  Rows bias;  // rows 0: none
  unsigned threads = 1;
  wr::StrainOptions strain;
  PyTemporalState* state = nullptr;
  float dt = 0;
  wr::Precision precision = wr::Precision::exact;
};

wr::ThreadPool* pool_for(PyTopology& t, unsigned threads) {
  if (threads <= 1) return nullptr;
  if (!t.pool || t.pool->size() != threads) t.pool = std::make_unique<wr::ThreadPool>(threads);
  return t.pool.get();
}

const wr::StrainTopology& strain_for(PyTopology& t, wr::Measure measure) {
  std::unique_ptr<wr::StrainTopology>& s = t.strain[int(measure)];
  if (!s) {
    auto built = std::make_unique<wr::StrainTopology>();
    check(wr::build_strain(*built, t.topology, t.rest.data(), 0, t.uvs.empty() ? nullptr : t.uvs.data(),
                           measure));
    s = std::move(built);
  }
  return *s;
}

// One frame into `out` (vertex_count x channels floats); the GIL is released by the caller.
wr::FrameStats run_frame(PyTopology& t, const float* deformed, size_t stride, const WeightCall& call,
                         float* out, size_t values, float* face_out) {
  const wr::WeightParams params{.gain_stretch = call.gain_stretch,
                                .gain_compress = call.gain_compress,
                                .bias = call.bias.rows ? call.bias.data : nullptr,
                                .bias_stride = call.bias.rows ? call.bias.stride : 0,
                                .precision = call.precision};
  std::unique_lock lock(t.mutex);
  if (call.strain.plain()) {
    std::unique_ptr<wr::WeightScratch>& cached = t.scratch[call.threads];
    if (!cached) cached = std::make_unique<wr::WeightScratch>(t.topology, call.threads);
    wr::ThreadPool* pool = pool_for(t, call.threads);
    return wr::compute_weights({out, values}, {face_out, face_out ? t.topology.face_count() : 0}, t.topology,
                               deformed, stride, params, *cached, pool);
  }
  const wr::StrainTopology& strain = strain_for(t, call.strain.measure);
  std::unique_ptr<wr::StrainScratch>& cached = t.strain_scratch[{int(call.strain.measure), call.threads}];
  if (!cached) cached = std::make_unique<wr::StrainScratch>(t.topology, strain, call.threads);
  wr::ThreadPool* pool = pool_for(t, call.threads);
  std::unique_lock<std::mutex> state_lock;
  wr::TemporalState* temporal = nullptr;
  if (call.strain.temporal()) {
    state_lock = std::unique_lock(call.state->mutex);
    temporal = &call.state->state;
  }
  return wr::compute_strain({out, values}, t.topology, strain, deformed, stride, params, call.strain, *cached,
                            temporal, call.dt, pool);
}

py::dict stats_dict(const wr::FrameStats& s) {
  return py::dict("nonfinite_positions"_a = s.nonfinite_positions, "skipped_faces"_a = s.skipped_faces,
                  "degenerate_faces"_a = s.degenerate_faces,
                  "ill_conditioned_faces"_a = s.ill_conditioned_faces);
}

wr::StrainOptions strain_options(const std::string& measure, int iterations, float power, float attack,
                                 float release) {
  wr::StrainOptions o;
  o.measure = parse_enum<wr::Measure>(measure, "measure");
  if (iterations < 0) throw py::value_error("iterations must be >= 0, got " + std::to_string(iterations));
  o.iterations = uint32_t(iterations);
  o.power = power;
  o.attack = attack;
  o.release = release;
  check(wr::validate(o));
  return o;
}

py::object topology_weights(PyTopology& t, py::handle deformed, float gain_stretch, float gain_compress,
                            py::object bias, std::optional<int> threads, const std::string& measure,
                            int iterations, float power, float attack, float release, PyTemporalState* state,
                            float dt, std::optional<py::array> out, bool return_stats,
                            const std::string& precision) {
  WeightCall call;
  call.precision = parse_enum<wr::Precision>(precision, "precision");
  call.gain_stretch = gain_stretch;
  call.gain_compress = gain_compress;
  call.threads = thread_count(threads);
  call.strain = strain_options(measure, iterations, power, attack, release);
  call.state = state;
  call.dt = dt;
  if (!std::isfinite(gain_stretch) || !std::isfinite(gain_compress))
    throw py::value_error("the gains must be finite");
  if (!std::isfinite(dt) || dt < 0)
    throw py::value_error("dt must be finite and >= 0, got " + std::to_string(dt));
  const size_t n = t.topology.vertex_count();
  const Rows positions = float_rows(deformed, "deformed", 3);
  check_rows(positions, "deformed", n, "the topology has %zu vertices");
  if (!bias.is_none()) {
    call.bias = float_rows(bias, "bias", 1);
    check_rows(call.bias, "bias", n, "the topology has %zu vertices");
  }
  if (call.precision == wr::Precision::compact && !call.strain.plain())
    throw py::value_error(
        "precision='compact' computes the talk's frame: no measure, iterations, power or temporal smoothing");
  if (!call.strain.plain() && !t.has_rest)
    throw py::value_error(
        "measure, iterations, power and temporal smoothing need the rest positions: build the Topology from positions "
        "(a loaded cooked topology has none)");
  if (call.strain.measure == wr::Measure::directional && t.uvs.empty())
    throw py::value_error("the directional measure needs UVs: give uvs=(N, 2) float32 to Topology()");
  if (call.strain.temporal()) {
    if (!state)
      throw py::value_error(
          "temporal smoothing (attack or release > 0) needs state=wrinkles.TemporalState(), one per instance");
  }
  const size_t channels = call.strain.measure == wr::Measure::directional ? 2 : 1;
  if (state && call.strain.temporal()) {
    std::lock_guard lock(state->mutex);
    if (state->values && state->values != n * channels)
      throw py::value_error("this TemporalState holds " + std::to_string(state->values) +
                            " values from another mesh or measure; this frame has " +
                            std::to_string(n * channels) + " (use one state per instance, or reset() it)");
    state->values = n * channels;
  }
  py::array_t<float> result = output_array(out, channels == 2 ? std::vector<py::ssize_t>{py::ssize_t(n), 2}
                                                              : std::vector<py::ssize_t>{py::ssize_t(n)});
  float* dst = result.mutable_data();
  wr::FrameStats stats;
  {
    py::gil_scoped_release release_gil;
    stats = run_frame(t, positions.data, positions.stride, call, dst, n * channels, nullptr);
  }
  if (return_stats) return py::make_tuple(result, stats_dict(stats));
  return result;
}

std::unique_ptr<PyTopology> make_topology(py::handle positions, py::handle indices,
                                          const std::string& smoothing, float weld_epsilon, py::object uvs,
                                          uint32_t block_faces) {
  auto t = std::make_unique<PyTopology>();
  const Rows rest = float_rows(positions, "positions", 3);
  const Indices tri = index_array(indices);
  wr::TopologyOptions options{.smoothing = parse_enum<wr::Smoothing>(smoothing, "smoothing"),
                              .weld_epsilon = weld_epsilon,
                              .block_faces = block_faces};
  t->rest = packed(rest, 3);
  if (!uvs.is_none()) {
    const Rows uv = float_rows(uvs, "uvs", 2);
    check_rows(uv, "uvs", rest.rows, "positions has %zu rows");
    t->uvs = packed(uv, 2);
  }
  wr::Status status;
  {
    py::gil_scoped_release release_gil;
    status = wr::build_topology(t->topology, tri.span, t->rest.data(), rest.rows, 0, options);
  }
  check(status);
  return t;
}

template <class T>
py::array_t<T> copy_array(std::span<const T> values, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  if (!values.empty()) std::memcpy(a.mutable_data(), values.data(), values.size() * sizeof(T));
  return a;
}

// ---- Composite -------------------------------------------------------------------------------

// An image array (H, W) or (H, W, C), uint8 or uint16, as the core reads it: in place when its rows
// are packed, else copied.
struct ImageIn {
  py::object keep;
  wr::ImageView view;
};

ImageIn image_in(py::handle object, const std::string& name) {
  if (!py::isinstance<py::array>(object))
    throw py::type_error(name + " must be a numpy array (H, W, C) of uint8 or uint16");
  py::array a = py::reinterpret_borrow<py::array>(object);
  const bool u8 = py::isinstance<py::array_t<uint8_t>>(a), u16 = py::isinstance<py::array_t<uint16_t>>(a);
  if (!u8 && !u16)
    throw py::type_error(name + " must be uint8 or uint16, got " + std::string(py::str(a.dtype())));
  if (a.ndim() != 2 && a.ndim() != 3)
    throw py::value_error(name + " must have shape (H, W) or (H, W, C), got " + shape_text(a));
  const py::ssize_t channels = a.ndim() == 3 ? a.shape(2) : 1;
  if (channels < 1 || channels > 4)
    throw py::value_error(name + " must have 1 to 4 channels, got " + std::to_string(channels));
  if (a.shape(0) < 1 || a.shape(1) < 1 || a.shape(0) > 65536 || a.shape(1) > 65536)
    throw py::value_error(name + " must be 1 to 65536 texels wide and high, got " + shape_text(a));
  const py::ssize_t item = a.itemsize();
  const bool texel_packed = a.strides(1) == channels * item && (a.ndim() == 2 || a.strides(2) == item);
  if (!texel_packed || a.strides(0) < a.shape(1) * channels * item ||
      reinterpret_cast<uintptr_t>(a.data()) % size_t(item))
    a = u8 ? py::array(py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(a))
           : py::array(py::array_t<uint16_t, py::array::c_style | py::array::forcecast>::ensure(a));
  ImageIn in;
  in.keep = a;
  in.view = {a.data(),           uint32_t(a.shape(1)), uint32_t(a.shape(0)),
             uint32_t(channels), u8 ? 8u : 16u,        size_t(a.strides(0))};
  return in;
}

py::array composite_images(py::handle base, const py::sequence& maps, std::optional<py::sequence> masks,
                           py::handle weights, const std::string& blend, const std::string& green,
                           std::optional<std::string> output_green, std::optional<int> bits,
                           std::optional<int> channels, std::optional<int> threads) {
  std::vector<ImageIn> keep;
  const ImageIn b = image_in(base, "base");
  std::vector<wr::ImageView> map_views, mask_views;
  for (size_t k = 0; k < maps.size(); ++k)
    keep.push_back(image_in(maps[k], "maps[" + std::to_string(k) + "]")),
        map_views.push_back(keep.back().view);
  if (masks)
    for (size_t m = 0; m < masks->size(); ++m)
      keep.push_back(image_in((*masks)[m], "masks[" + std::to_string(m) + "]")),
          mask_views.push_back(keep.back().view);
  // weights: (R,) signed, the talk's (two maps: stretch, compress), or (R, K) unsigned per map.
  py::array w = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(weights);
  if (!w) throw py::type_error("weights must be an array of numbers");
  std::vector<float> map_weights;
  const size_t K = map_views.size();
  if (w.ndim() == 1) {
    if (K != 2)
      throw py::value_error("signed weights (R,) go with two maps (stretch, compress); with " +
                            std::to_string(K) + " maps give (R, K) weights");
    const float* p = static_cast<const float*>(w.data());
    for (py::ssize_t r = 0; r < w.shape(0); ++r) {
      if (!std::isfinite(p[r])) throw py::value_error("weights[" + std::to_string(r) + "] is not finite");
      float a[2];
      wr::signed_weight_to_map_weights(std::clamp(p[r], -1.0f, 1.0f), a);
      map_weights.insert(map_weights.end(), a, a + 2);
    }
  } else if (w.ndim() == 2) {
    if (size_t(w.shape(1)) != K)
      throw py::value_error("weights must have shape (R, " + std::to_string(K) + "), got " + shape_text(w));
    const float* p = static_cast<const float*>(w.data());
    map_weights.assign(p, p + w.size());
  } else {
    throw py::value_error("weights must have shape (R,) or (R, K), got " + shape_text(w));
  }
  const size_t regions = K ? map_weights.size() / K : 0;
  if (masks && regions > mask_views.size() * 4)
    throw py::value_error(std::to_string(regions) + " regions need " + std::to_string((regions + 3) / 4) +
                          " masks, got " + std::to_string(mask_views.size()));
  for (size_t r = 0; masks && r < regions; ++r)
    if (mask_views[r / 4].channels <= r % 4)
      throw py::value_error("region " + std::to_string(r) + " needs channel " + "rgba"[r % 4] + " of masks[" +
                            std::to_string(r / 4) + "], which has " +
                            std::to_string(mask_views[r / 4].channels));
  wr::CompositeDesc desc{b.view,
                         map_views,
                         mask_views,
                         map_weights,
                         parse_enum<wr::Blend>(blend, "blend"),
                         parse_enum<wr::Green>(green, "green"),
                         parse_enum<wr::Green>(output_green.value_or(green), "output_green")};
  const uint32_t out_bits = bits ? uint32_t(*bits) : b.view.bits;
  const uint32_t out_channels = channels ? uint32_t(*channels) : (b.view.channels == 4 ? 4 : 3);
  if (out_bits != 8 && out_bits != 16) throw py::value_error("bits must be 8 or 16");
  if (out_channels != 3 && out_channels != 4) throw py::value_error("channels must be 3 or 4");
  py::array out =
      out_bits == 8 ? py::array(py::array_t<uint8_t>(
                          {py::ssize_t(b.view.height), py::ssize_t(b.view.width), py::ssize_t(out_channels)}))
                    : py::array(py::array_t<uint16_t>({py::ssize_t(b.view.height), py::ssize_t(b.view.width),
                                                       py::ssize_t(out_channels)}));
  const wr::OutputImage target{out.mutable_data(), b.view.width, b.view.height, out_channels, out_bits, 0};
  check(wr::validate(desc, target));
  const unsigned n = thread_count(threads);
  {
    py::gil_scoped_release release_gil;
    wr::ThreadPool pool(n);
    wr::composite(target, desc, n > 1 ? &pool : nullptr);
  }
  return out;
}

py::array image_array(const wr::io::Image& image) {
  const std::vector<py::ssize_t> shape{py::ssize_t(image.height), py::ssize_t(image.width),
                                       py::ssize_t(image.channels)};
  if (image.bits == 16)
    return copy_array<uint16_t>(
        {reinterpret_cast<const uint16_t*>(image.pixels.data()), image.pixels.size() / 2}, shape);
  return copy_array<uint8_t>({image.pixels.data(), image.pixels.size()}, shape);
}

// ---- Characters ------------------------------------------------------------------------------

struct PyCharacter {
  wr::io::Character character;
  std::vector<std::string> warnings;
};

const wr::io::CharacterPart& find_part(const PyCharacter& c, py::handle node) {
  const wr::io::Scene& scene = c.character.scene;
  int index = -1;
  if (py::isinstance<py::str>(node))
    index = wr::io::find_mesh_node(scene, node.cast<std::string>());
  else if (py::isinstance<py::int_>(node))
    index = node.cast<int>();
  else
    throw py::type_error("node must be a node index (int) or name (str)");
  for (const wr::io::CharacterPart& part : c.character.parts)
    if (part.node == index) return part;
  throw py::value_error(c.character.path + ": no mesh node " + std::string(py::str(node)) +
                        " (mesh nodes: " + wr::io::mesh_node_names(scene) + ")");
}

int find_animation(const wr::io::Scene& scene, py::handle animation) {
  if (animation.is_none()) return scene.animations.empty() ? -1 : 0;
  if (py::isinstance<py::int_>(animation)) {
    const int a = animation.cast<int>();
    if (a < 0 || size_t(a) >= scene.animations.size())
      throw py::value_error(scene.path + ": no animation " + std::to_string(a) + " (" +
                            std::to_string(scene.animations.size()) + " animations)");
    return a;
  }
  if (!py::isinstance<py::str>(animation))
    throw py::type_error("animation must be an animation index (int), name (str) or None");
  const std::string name = animation.cast<std::string>();
  for (size_t a = 0; a < scene.animations.size(); ++a)
    if (scene.animations[a].name == name) return int(a);
  throw py::value_error(scene.path + ": no animation named '" + name + "'");
}

float check_time(float time) {
  if (!std::isfinite(time) || time < 0)
    throw py::value_error("time must be finite and >= 0, got " + std::to_string(time));
  return time;
}

// Per-vertex values (`per_vertex` floats each) of an instance from its order into the file's
// (load_gltf reorders vertices for the kernel; every array the module hands out is in the file's order).
std::vector<float> in_file_order(const std::vector<float>& values, size_t per_vertex,
                                 const std::vector<uint32_t>& order) {
  std::vector<float> out(values.size());
  for (size_t k = 0; k < order.size() && per_vertex * (k + 1) <= out.size(); ++k)
    std::copy_n(values.begin() + std::ptrdiff_t(per_vertex * order[k]), per_vertex,
                out.begin() + std::ptrdiff_t(per_vertex * k));
  return out;
}

std::vector<float> deformed_at(const wr::io::Character& c, int animation, float time, int node) {
  wr::io::Pose pose;
  wr::io::character_pose(c, animation, time, pose);
  std::vector<std::vector<float>> per_primitive;
  wr::io::deform_instance(c.scene, node, pose, per_primitive);
  std::vector<float> out;
  wr::io::concatenate(per_primitive, out);
  return out;
}

// The weights of every deformed part at `time`, as `wrinkles weights` computes them: a new Topology
// per part, the options' frames simulated from 0 when temporal smoothing is on.
py::dict character_weights(PyCharacter& pc, float time, py::object animation, py::object nodes,
                           std::optional<std::string> smoothing, std::optional<float> gain_stretch,
                           std::optional<float> gain_compress, std::optional<std::string> measure,
                           std::optional<int> iterations, std::optional<float> power,
                           std::optional<float> attack, std::optional<float> release, float step,
                           std::optional<int> threads, const std::string& precision) {
  const wr::io::Character& c = pc.character;
  check_time(time);
  if (!std::isfinite(step) || step <= 0) throw py::value_error("step must be > 0");
  const int anim = find_animation(c.scene, animation);
  wr::StrainOptions strain = c.strain;
  if (measure) strain.measure = parse_enum<wr::Measure>(*measure, "measure");
  if (iterations) {
    if (*iterations < 0) throw py::value_error("iterations must be >= 0");
    strain.iterations = uint32_t(*iterations);
  }
  if (power) strain.power = *power;
  if (attack) strain.attack = *attack;
  if (release) strain.release = *release;
  check(wr::validate(strain));
  const wr::Precision chosen = parse_enum<wr::Precision>(precision, "precision");
  if (chosen == wr::Precision::compact && !strain.plain())
    throw py::value_error(
        "precision='compact' computes the talk's frame: no measure, iterations, power or temporal smoothing");
  const std::vector<float> times = wr::io::simulation_times(time, step, strain.temporal());
  if (times.size() > 1000000)
    throw py::value_error("time / step is more than 1000000 steps of temporal simulation");
  std::vector<const wr::io::CharacterPart*> parts;
  if (nodes.is_none()) {
    for (const wr::io::CharacterPart& part : c.parts)
      if (part.deformed) parts.push_back(&part);
  } else if (py::isinstance<py::str>(nodes) || py::isinstance<py::int_>(nodes)) {
    parts.push_back(&find_part(pc, nodes));  // one node
  } else if (py::isinstance<py::sequence>(nodes)) {
    for (py::handle n : nodes.cast<py::sequence>()) parts.push_back(&find_part(pc, n));
  } else {
    throw py::type_error("nodes must be a node (int or str), a sequence of them, or None");
  }
  const wr::Smoothing mode = smoothing ? parse_enum<wr::Smoothing>(*smoothing, "smoothing") : c.smoothing;
  const wr::WeightParams base{.gain_stretch = gain_stretch.value_or(c.gain_stretch),
                              .gain_compress = gain_compress.value_or(c.gain_compress),
                              .precision = chosen};
  wr::ThreadPool pool(thread_count(threads));  // one for every part
  py::dict result;
  for (const wr::io::CharacterPart* part : parts) {
    const wr::io::InstanceMesh& inst = part->mesh;
    std::vector<float> weights;
    wr::Status status;
    {
      py::gil_scoped_release release_gil;
      wr::Topology topology;
      status = wr::build_topology(topology, inst.indices, inst.rest.data(), inst.vertex_count(), 0,
                                  {.smoothing = mode, .weld_epsilon = c.weld_epsilon});
      wr::WeightParams params = base;
      params.bias = inst.bias.empty() ? nullptr : inst.bias.data();
      if (status && strain.plain()) {
        weights.resize(inst.vertex_count());
        wr::WeightScratch scratch(topology, pool.size());
        const std::vector<float> deformed = deformed_at(c, anim, time, part->node);
        wr::compute_weights(weights, {}, topology, deformed.data(), 0, params, scratch, &pool);
      } else if (status) {
        const std::vector<float> uvs = strain.measure == wr::Measure::directional
                                           ? wr::io::instance_uvs(c.scene, inst)
                                           : std::vector<float>{};
        wr::StrainTopology strain_topology;
        status = wr::build_strain(strain_topology, topology, inst.rest.data(), 0,
                                  uvs.empty() ? nullptr : uvs.data(), strain.measure);
        if (status) {
          wr::StrainScratch scratch(topology, strain_topology, pool.size());
          wr::TemporalState temporal;
          weights.resize(inst.vertex_count() * strain_topology.channels());
          float previous = 0;
          for (const float t : times) {
            const std::vector<float> deformed = deformed_at(c, anim, t, part->node);
            wr::compute_strain(weights, topology, strain_topology, deformed.data(), 0, params, strain,
                               scratch, &temporal, t - previous, &pool);
            previous = t;
          }
        }
      }
    }
    if (!status)
      raise_status(std::move(status).within(c.path + ": nodes[" + std::to_string(part->node) + "]"));
    const size_t channels = strain.measure == wr::Measure::directional ? 2 : 1;
    weights = in_file_order(weights, channels, wr::io::file_order(c.scene, inst));
    result[py::int_(part->node)] = channels == 2
                                       ? copy_array<float>(weights, {py::ssize_t(inst.vertex_count()), 2})
                                       : copy_array<float>(weights, {py::ssize_t(inst.vertex_count())});
  }
  return result;
}

// One mesh node of a character, as arrays (copies).
py::dict part_dict(const wr::io::Character& c, const wr::io::CharacterPart& part) {
  const wr::io::InstanceMesh& m = part.mesh;
  const std::vector<uint32_t> order = wr::io::file_order(c.scene, m);
  std::vector<uint32_t> file_index(order.size()), indices(m.indices.size());
  for (size_t k = 0; k < order.size(); ++k) file_index[order[k]] = uint32_t(k);
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = file_index[m.indices[i]];
  const std::vector<float> uvs = in_file_order(wr::io::instance_uvs(c.scene, m), 2, order);
  py::dict d;
  d["node"] = part.node;
  d["name"] = c.scene.nodes[size_t(part.node)].name;
  d["deformed"] = part.deformed;
  d["rest"] = copy_array<float>(in_file_order(m.rest, 3, order), {py::ssize_t(m.vertex_count()), 3});
  d["indices"] = copy_array<uint32_t>(indices, {py::ssize_t(indices.size() / 3), 3});
  d["uvs"] = uvs.empty() ? py::object(py::none())
                         : py::object(copy_array<float>(uvs, {py::ssize_t(m.vertex_count()), 2}));
  d["bias"] =
      m.bias.empty()
          ? py::object(py::none())
          : py::object(copy_array<float>(in_file_order(m.bias, 1, order), {py::ssize_t(m.vertex_count())}));
  d["first_vertex"] = m.first_vertex;
  return d;
}

}  // namespace

PYBIND11_MODULE(_wrinkles, m) {
  m.doc() =
      "Real-time wrinkle maps (Oat, SIGGRAPH 2007): dynamic weights from triangle areas, composites, glTF characters.";
  g_error = PyErr_NewExceptionWithDoc(
      "wrinkles.Error",
      "A file or its data was refused (truncated, malformed, unsupported, too large). "
      "`code` names the kind: invalid-data, data-too-short, unknown-format, unsupported, too-large.",
      PyExc_Exception, nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("SMOOTHING") = py::make_tuple("angle", "uniform", "none", "vertex-index");
  m.attr("MEASURES") = py::make_tuple("area", "edge", "directional");

  py::class_<PyTemporalState>(
      m, "TemporalState",
      "Temporal smoothing's per-vertex state for one mesh instance: pass the same object every frame.")
      .def(py::init<>())
      .def(
          "reset",
          [](PyTemporalState& s) {
            std::lock_guard lock(s.mutex);
            s.state.reset();
            s.values = 0;
          },
          "Forget the history: the next frame takes its input as it is.")
      .def_property_readonly("started", [](PyTemporalState& s) { return s.state.started(); });

  py::class_<PyTopology>(
      m, "Topology",
      "The once-per-mesh preprocessing: welded points, rest areas and corner angles, the per-frame layout.")
      .def(
          py::init(&make_topology), "positions"_a, "indices"_a, py::kw_only(), "smoothing"_a = "angle",
          "weld_epsilon"_a = 0.0f, "uvs"_a = py::none(), "block_faces"_a = 0u,
          "positions: (N, 3) float32 rest positions; indices: (F, 3) integer triangles; smoothing: angle, uniform, none or "
          "vertex-index; weld_epsilon: 0 welds equal positions only; uvs: (N, 2) float32, needed by measure='directional'.")
      .def(
          "weights", &topology_weights, "deformed"_a, py::kw_only(), "gain_stretch"_a = 1.0f,
          "gain_compress"_a = 1.0f, "bias"_a = py::none(), "threads"_a = py::none(), "measure"_a = "area",
          "iterations"_a = 0, "power"_a = 1.0f, "attack"_a = 0.0f, "release"_a = 0.0f, "state"_a = nullptr,
          "dt"_a = 0.0f, "out"_a = py::none(), "return_stats"_a = false, "precision"_a = "exact",
          "The frame's vertex weights s_v, (N,) float32 ((N, 2): s_u, s_v for measure='directional'); s > 0 compress, s < 0 "
          "stretch. deformed: (N, 3) float32. Bit-identical for any thread count. precision='compact': 16-bit corner "
          "weights and rest areas (the talk's frame only).")
      .def(
          "face_weights",
          [](PyTopology& t, py::handle deformed) {
            const Rows p = float_rows(deformed, "deformed", 3);
            check_rows(p, "deformed", t.topology.vertex_count(), "the topology has %zu vertices");
            std::vector<float> vertex(t.topology.vertex_count());
            py::array_t<float> faces(py::ssize_t(t.topology.face_count()));
            float* dst = faces.mutable_data();
            {
              py::gil_scoped_release release_gil;
              run_frame(t, p.data, p.stride, WeightCall{}, vertex.data(), vertex.size(), dst);
            }
            return faces;
          },
          "deformed"_a,
          "The faceted weight s_f = clamp((A - A') / A, -1, 1) of every face, (F,) float32 (0 for faces that contribute nothing).")
      .def(
          "_core_seconds",
          [](PyTopology& t, py::handle deformed, int repeats, std::optional<int> threads) {
            // What the benchmark compares a Python call with: the same frame `repeats` times from C++.
            const Rows p = float_rows(deformed, "deformed", 3);
            check_rows(p, "deformed", t.topology.vertex_count(), "the topology has %zu vertices");
            if (repeats < 1) throw py::value_error("repeats must be >= 1");
            WeightCall call;
            call.threads = thread_count(threads);
            std::vector<float> out(t.topology.vertex_count());
            py::gil_scoped_release release_gil;
            const auto start = std::chrono::steady_clock::now();
            for (int r = 0; r < repeats; ++r)
              run_frame(t, p.data, p.stride, call, out.data(), out.size(), nullptr);
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;
          },
          "deformed"_a, "repeats"_a = 10, "threads"_a = py::none(),
          "Seconds per frame of the same weights computed in a C++ loop (no Python per frame): the benchmark's reference.")
      .def(
          "save",
          [](const PyTopology& t) {
            const std::vector<unsigned char> bytes = wr::save_topology(t.topology);
            return py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size());
          },
          "The cooked topology as bytes (versioned, checksummed).")
      .def_static(
          "load",
          [](py::bytes bytes) {
            auto t = std::make_unique<PyTopology>();
            const std::string_view view = bytes;
            check(wr::load_topology(t->topology,
                                    {reinterpret_cast<const unsigned char*>(view.data()), view.size()}));
            t->has_rest = false;
            return t;
          },
          "bytes"_a,
          "A cooked topology from save(); it computes the talk's weights (measure 'area' without iterations, power or temporal).")
      .def_property_readonly("vertex_count", [](const PyTopology& t) { return t.topology.vertex_count(); })
      .def_property_readonly("face_count", [](const PyTopology& t) { return t.topology.face_count(); })
      .def_property_readonly("point_count", [](const PyTopology& t) { return t.topology.point_count(); })
      .def_property_readonly("seam_vertex_count",
                             [](const PyTopology& t) { return t.topology.seam_vertex_count(); })
      .def_property_readonly("degenerate_face_count",
                             [](const PyTopology& t) { return t.topology.degenerate_face_count(); })
      .def_property_readonly("ill_conditioned_face_count",
                             [](const PyTopology& t) { return t.topology.ill_conditioned_face_count(); })
      .def_property_readonly(
          "smoothing", [](const PyTopology& t) { return std::string(wr::to_string(t.topology.smoothing())); })
      .def_property_readonly(
          "point_ids",
          [](const PyTopology& t) {
            return copy_array<uint32_t>(t.topology.point_ids(), {py::ssize_t(t.topology.vertex_count())});
          },
          "The welded point of each vertex, (N,) uint32.")
      .def_property_readonly(
          "rest_areas",
          [](const PyTopology& t) {
            return copy_array<float>(t.topology.rest_areas(), {py::ssize_t(t.topology.face_count())});
          },
          "The rest area of each face, (F,) float32 (0 for degenerate and ill-conditioned faces).")
      .def("__repr__", [](const PyTopology& t) {
        return "<wrinkles.Topology " + std::to_string(t.topology.vertex_count()) + " vertices, " +
               std::to_string(t.topology.face_count()) + " faces, " +
               std::to_string(t.topology.point_count()) + " points, smoothing '" +
               wr::to_string(t.topology.smoothing()) + "'>";
      });

  m.def(
      "composite", &composite_images, "base"_a, "maps"_a, py::kw_only(), "masks"_a = py::none(), "weights"_a,
      "blend"_a = "whiteout", "green"_a = "opengl", "output_green"_a = py::none(), "bits"_a = py::none(),
      "channels"_a = py::none(), "threads"_a = py::none(),
      "The wrinkled normal map blend(base, w) as `wrinkles composite` bakes it. base, maps, masks: (H, W, C) uint8 or uint16 arrays; "
      "weights: (R,) signed region weights for two maps (stretch, compress), or (R, K) unsigned per-map weights.");

  m.def(
      "read_image",
      [](const std::string& path) {
        wr::io::Image image;
        wr::Status status;
        {
          py::gil_scoped_release release_gil;
          status = wr::io::read_image(path, image);
        }
        check(status);
        return image_array(image);
      },
      "path"_a, "A PNG (8 or 16 bits) or JPEG as an (H, W, C) uint8 or uint16 array, as the tool reads it.");
  m.def(
      "write_image",
      [](const std::string& path, py::handle image) {
        const ImageIn in = image_in(image, "image");
        wr::Status status;
        {
          py::gil_scoped_release release_gil;
          status = wr::io::write_image(path, in.view);
        }
        check(status);
      },
      "path"_a, "image"_a,
      "Writes an (H, W[, C]) uint8 or uint16 array as PNG (or 8-bit JPEG, by the extension), atomically.");

  py::class_<PyCharacter>(m, "Character",
                          "A glTF character, or a rig file with its glTF, maps and masks (wrinkles.load).")
      .def_property_readonly("path", [](const PyCharacter& c) { return c.character.path; })
      .def_property_readonly("has_rig", [](const PyCharacter& c) { return c.character.has_rig; })
      .def_property_readonly("warnings", [](const PyCharacter& c) { return c.warnings; })
      .def_property_readonly("animations",
                             [](const PyCharacter& c) {
                               std::vector<std::string> names;
                               for (const wr::io::Animation& a : c.character.scene.animations)
                                 names.push_back(a.name);
                               return names;
                             })
      .def_property_readonly(
          "durations",
          [](const PyCharacter& c) {
            std::vector<float> d;
            for (const wr::io::Animation& a : c.character.scene.animations) d.push_back(a.duration);
            return d;
          },
          "Each animation's last key time, in seconds.")
      .def_property_readonly(
          "parts",
          [](const PyCharacter& c) {
            py::list parts;
            for (const wr::io::CharacterPart& part : c.character.parts)
              parts.append(part_dict(c.character, part));
            return parts;
          },
          "Every mesh node as a dict: node, name, deformed, rest (N, 3), indices (F, 3), uvs (N, 2) or None, bias (N,) or None, "
          "first_vertex (each primitive's first vertex, and the total).")
      .def(
          "deformed",
          [](const PyCharacter& c, py::handle node, float time, py::object animation) {
            const wr::io::CharacterPart& part = find_part(c, node);
            const int anim = find_animation(c.character.scene, animation);
            check_time(time);
            std::vector<float> p;
            {
              py::gil_scoped_release release_gil;
              p = in_file_order(deformed_at(c.character, anim, time, part.node), 3,
                                wr::io::file_order(c.character.scene, part.mesh));
            }
            return copy_array<float>(p, {py::ssize_t(p.size() / 3), 3});
          },
          "node"_a, "time"_a = 0.0f, "animation"_a = py::none(),
          "The node's deformed positions at `time` (morph targets, then skinning), (N, 3) float32, in the order of its rest positions.")
      .def(
          "weights", &character_weights, py::kw_only(), "time"_a = 0.0f, "animation"_a = py::none(),
          "nodes"_a = py::none(), "smoothing"_a = py::none(), "gain_stretch"_a = py::none(),
          "gain_compress"_a = py::none(), "measure"_a = py::none(), "iterations"_a = py::none(),
          "power"_a = py::none(), "attack"_a = py::none(), "release"_a = py::none(), "step"_a = 1.0f / 60,
          "threads"_a = py::none(), "precision"_a = "exact",
          "Every deformed node's weights at `time`, {node: (N,) float32}, as `wrinkles weights` writes them. Options left None take the "
          "rig's settings, else the defaults; temporal smoothing simulates from 0 at `step`. precision='compact' as "
          "Topology.weights.")
      .def(
          "bake",
          [](const PyCharacter& c, float time, int top_k, std::optional<int> bits,
             std::optional<int> threads) {
            check_time(time);
            if (bits && *bits != 8 && *bits != 16) throw py::value_error("bits must be 8 or 16");
            const unsigned n = thread_count(threads);
            wr::io::RigBake bake;
            check(wr::io::prepare_bake(c.character, bake));
            wr::io::Image out;
            wr::Status status;
            {
              py::gil_scoped_release release_gil;
              wr::ThreadPool pool(n);
              status =
                  wr::io::bake_rig(c.character, bake, time, out, top_k, bits ? unsigned(*bits) : 0u, &pool);
            }
            check(status);
            return image_array(out);
          },
          py::kw_only(), "time"_a = 0.0f, "top_k"_a = -1, "bits"_a = py::none(), "threads"_a = py::none(),
          "The rig's normal map at `time` as `wrinkles composite --rig` bakes it, (H, W, 3 or 4) uint8 or uint16.")
      .def("__repr__", [](const PyCharacter& c) {
        return "<wrinkles.Character '" + c.character.path + "', " + std::to_string(c.character.parts.size()) +
               " mesh nodes>";
      });

  m.def(
      "load",
      [](const std::string& path, std::optional<std::vector<std::string>> nodes) {
        auto c = std::make_unique<PyCharacter>();
        wr::Status status;
        {
          py::gil_scoped_release release_gil;
          status = wr::io::load_character(path, c->character, c->warnings,
                                          nodes.value_or(std::vector<std::string>{}));
        }
        check(status);
        return c;
      },
      "path"_a, "nodes"_a = py::none(),
      "Loads FILE.glb / FILE.gltf, or a rig file (.json) with its glTF, maps and masks; nodes (names or indices as strings) keeps only those.");
}
