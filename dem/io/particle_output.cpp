#include "dem/io/particle_output.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <string_view>
#include <type_traits>
#include <vector>

#include "absl/strings/str_format.h"
#include "fmt/format.h"

namespace dem {
namespace {

// Storage indices of the particles in increasing persistent id.
std::vector<uint32_t> OrderById(const ParticleStore& p) {
  std::vector<uint32_t> order(p.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return p.id[a] < p.id[b]; });
  return order;
}

using Buffer = fmt::memory_buffer;

template <typename T>
constexpr const char* VtkTypeName() {
  if constexpr (std::is_same_v<T, double>) return "Float64";
  if constexpr (std::is_same_v<T, int32_t>) return "Int32";
  if constexpr (std::is_same_v<T, uint32_t>) return "UInt32";
  if constexpr (std::is_same_v<T, int64_t>) return "Int64";
  if constexpr (std::is_same_v<T, uint8_t>) return "UInt8";
}

// Base64 (RFC 4648, with padding) of `bytes`, as the VTK XML binary format encodes.
void AppendBase64(Buffer& out, const std::string& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto byte = [&](size_t k) { return static_cast<uint32_t>(static_cast<uint8_t>(bytes[k])); };
  size_t k = 0;
  for (; k + 3 <= bytes.size(); k += 3) {
    const uint32_t v = byte(k) << 16 | byte(k + 1) << 8 | byte(k + 2);
    for (int shift : {18, 12, 6, 0}) out.push_back(kDigits[(v >> shift) & 63]);
  }
  if (const size_t rest = bytes.size() - k; rest > 0) {
    const uint32_t v = byte(k) << 16 | (rest == 2 ? byte(k + 1) << 8 : 0);
    out.push_back(kDigits[(v >> 18) & 63]);
    out.push_back(kDigits[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kDigits[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
}

// Inline binary data: a UInt64 byte count, then the bytes, base64-encoded together as one
// stream (the VTK XML layout of uncompressed data, header_type="UInt64"). This machine is
// little-endian, as the file's byte_order says.
void AppendBinary(Buffer& out, const void* data, size_t size) {
  static_assert(std::endian::native == std::endian::little);
  std::string bytes(sizeof(uint64_t) + size, '\0');
  const uint64_t header = size;
  std::memcpy(bytes.data(), &header, sizeof header);
  if (size > 0) std::memcpy(bytes.data() + sizeof header, data, size);
  out.append(std::string_view("          "));
  AppendBase64(out, bytes);
  out.push_back('\n');
}

// One DataArray of `values` (tuples of `components` values, flattened), in `format`. In
// ascii, `per_line` values to a line: by default eight scalars, or one tuple.
template <typename T>
void AppendArray(Buffer& out, VtkFormat format, const char* name, const std::vector<T>& values,
                 int components = 1, int per_line = 0) {
  const char* format_name = format == VtkFormat::kAscii ? "ascii" : "binary";
  if (components > 1) {
    fmt::format_to(std::back_inserter(out),
                   "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
                   "format=\"{}\">\n",
                   VtkTypeName<T>(), name, components, format_name);
  } else {
    fmt::format_to(std::back_inserter(out),
                   "        <DataArray type=\"{}\" Name=\"{}\" format=\"{}\">\n", VtkTypeName<T>(),
                   name, format_name);
  }
  if (format == VtkFormat::kBinary) {
    AppendBinary(out, values.data(), values.size() * sizeof(T));
  } else {
    const size_t line = per_line > 0 ? per_line : components > 1 ? components : 8;
    for (size_t k = 0; k < values.size(); ++k) {
      // +T promotes a UInt8 to be printed as a number.
      fmt::format_to(std::back_inserter(out), "{}{}", k % line == 0 ? "          " : " ",
                     +values[k]);
      if (k % line == line - 1 || k + 1 == values.size()) out.push_back('\n');
    }
  }
  fmt::format_to(std::back_inserter(out), "        </DataArray>\n");
}

void AppendArray(Buffer& out, VtkFormat format, const char* name, const std::vector<Vec3>& values) {
  std::vector<double> flat;
  flat.reserve(3 * values.size());
  for (const Vec3& v : values) flat.insert(flat.end(), {v.x(), v.y(), v.z()});
  AppendArray(out, format, name, flat, 3);
}

// A FieldData String array, as VTK writes one: each string's bytes followed by a 0 byte;
// in ascii every byte is written as a number.
void AppendStringArray(Buffer& out, VtkFormat format, const char* name,
                       const std::vector<std::string>& strings) {
  fmt::format_to(std::back_inserter(out),
                 "      <Array type=\"String\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"{}\">\n",
                 name, strings.size(), format == VtkFormat::kAscii ? "ascii" : "binary");
  std::string bytes;
  for (const std::string& s : strings) {
    bytes += s;
    bytes.push_back('\0');
  }
  if (format == VtkFormat::kBinary) {
    AppendBinary(out, bytes.data(), bytes.size());
  } else {
    for (const std::string& s : strings) {
      out.append(std::string_view("          "));
      for (unsigned char c : s) fmt::format_to(std::back_inserter(out), "{} ", int{c});
      out.append(std::string_view("0\n"));
    }
  }
  fmt::format_to(std::back_inserter(out), "      </Array>\n");
}

// The file's head up to the piece, with the data set's field data: String arrays (name,
// strings), which VTK reads only here, before the piece.
void AppendVtuHead(Buffer& out, VtkFormat format, size_t points, size_t cells,
                   const std::vector<std::pair<const char*, std::vector<std::string>>>& fields) {
  fmt::format_to(
      std::back_inserter(out),
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\"{}>\n"
      "  <UnstructuredGrid>\n",
      format == VtkFormat::kBinary ? " header_type=\"UInt64\"" : "");
  if (!fields.empty()) {
    fmt::format_to(std::back_inserter(out), "    <FieldData>\n");
    for (const auto& [name, strings] : fields) AppendStringArray(out, format, name, strings);
    fmt::format_to(std::back_inserter(out), "    </FieldData>\n");
  }
  fmt::format_to(std::back_inserter(out),
                 "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points, cells);
}

void AppendVtuTail(Buffer& out) {
  fmt::format_to(std::back_inserter(out),
                 "    </Piece>\n"
                 "  </UnstructuredGrid>\n"
                 "</VTKFile>\n");
}

// The cells: vertices or triangles of `corners` points each, listed in `connectivity`.
void AppendCells(Buffer& out, VtkFormat format, const std::vector<int64_t>& connectivity,
                 int corners, uint8_t vtk_type) {
  const size_t count = connectivity.size() / corners;
  std::vector<int64_t> offsets(count);
  for (size_t k = 0; k < count; ++k) offsets[k] = static_cast<int64_t>(corners * (k + 1));
  fmt::format_to(std::back_inserter(out), "      <Cells>\n");
  AppendArray(out, format, "connectivity", connectivity, 1, corners > 1 ? corners : 8);
  AppendArray(out, format, "offsets", offsets);
  AppendArray(out, format, "types", std::vector<uint8_t>(count, vtk_type));
  fmt::format_to(std::back_inserter(out), "      </Cells>\n");
}

}  // namespace

absl::Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  static std::atomic<uint64_t> counter{0};
  const std::string temp =
      absl::StrFormat("%s.tmp.%d.%d", path, static_cast<int>(::getpid()), counter++);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) {
    return absl::UnavailableError(
        absl::StrFormat("cannot create '%s': %s", temp, std::strerror(errno)));
  }
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool write_failed = written != contents.size() || std::fflush(f) != 0;
  const int write_errno = errno;
  const bool close_failed = std::fclose(f) != 0;
  if (write_failed || close_failed) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return absl::UnavailableError(absl::StrFormat("cannot write '%s': %s", temp,
                                                  std::strerror(write_failed ? write_errno : errno)));
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    return absl::UnavailableError(
        absl::StrFormat("cannot rename '%s' to '%s': %s", temp, path, ec.message()));
  }
  return absl::OkStatus();
}

absl::Status WriteParticlesCsv(const Simulation& sim, const std::string& path) {
  const ParticleStore& p = sim.particles();
  Buffer out;
  fmt::format_to(std::back_inserter(out),
                 "id,size_group,material,radius_m,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,"
                 "wy_rad_s,wz_rad_s,time_s\n");
  // The state's own time on every row: an output time is met to the nearest whole step, so
  // the file, not the requested time, says when the state is from.
  const double t = sim.time();
  for (uint32_t k : OrderById(p)) {
    const Vec3& x = p.position[k];
    const Vec3& v = p.velocity[k];
    const Vec3& w = p.angular_velocity[k];
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                   p.id[k], int{p.size_group[k]}, int{p.material[k]}, p.radius[k], x.x(), x.y(),
                   x.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z(), t);
  }
  return WriteFileAtomically(path, fmt::to_string(out));
}

absl::StatusOr<VtkFormat> ParseVtkFormat(const std::string& name) {
  if (name == "ascii") return VtkFormat::kAscii;
  if (name == "binary") return VtkFormat::kBinary;
  return absl::InvalidArgumentError(
      absl::StrFormat("vtk format=%s must be one of ascii, binary", name));
}

const char* VtkFormatName(VtkFormat format) {
  return format == VtkFormat::kAscii ? "ascii" : "binary";
}

const char* ParticleFateName(ParticleFate fate) {
  switch (fate) {
    case ParticleFate::kInFlight:
      return "in_flight";
    case ParticleFate::kLot:
      return "lot";
    case ParticleFate::kSample:
      return "sample";
    case ParticleFate::kHeld:
      return "held";
    case ParticleFate::kReject:
      return "reject";
    case ParticleFate::kLeft:
      return "left";
  }
  return "?";
}

absl::Status WriteParticlesVtu(const Simulation& sim, const std::string& path, VtkFormat format,
                               const ParticleFrameExtras& extras) {
  const ParticleStore& p = sim.particles();
  const std::vector<uint32_t> order = OrderById(p);
  const std::vector<RetiredParticle> none;
  const std::vector<RetiredParticle>& retired = extras.retired ? *extras.retired : none;
  const size_t live = order.size(), n = live + retired.size();
  // A point array's values, simulated particles first, then the retired ones.
  const auto gather = [&](auto live_value, auto retired_value) {
    std::vector<decltype(live_value(0u))> values;
    values.reserve(n);
    for (uint32_t k : order) values.push_back(live_value(k));
    for (const RetiredParticle& r : retired) values.push_back(retired_value(r));
    return values;
  };
  std::vector<std::pair<const char*, std::vector<std::string>>> fields;
  if (extras.tally) {
    std::vector<std::string> names;
    for (int f = 0; f < kParticleFateCount; ++f)
      names.push_back(ParticleFateName(static_cast<ParticleFate>(f)));
    fields.push_back({"fate_names", names});
  }
  Buffer out;
  AppendVtuHead(out, format, n, n, fields);
  fmt::format_to(std::back_inserter(out),
                 "      <PointData Scalars=\"size_group\" Vectors=\"velocity\">\n");
  AppendArray(
      out, format, "id",
      gather([&](uint32_t k) { return p.id[k]; }, [](const RetiredParticle& r) { return r.id; }));
  const std::vector<int32_t> group =
      gather([&](uint32_t k) { return int32_t{p.size_group[k]}; },
             [](const RetiredParticle& r) { return int32_t{r.size_group}; });
  AppendArray(out, format, "size_group", group);
  AppendArray(out, format, "material",
              gather([&](uint32_t k) { return int32_t{p.material[k]}; },
                     [](const RetiredParticle& r) { return int32_t{r.material}; }));
  const std::vector<double> radius = gather([&](uint32_t k) { return p.radius[k]; },
                                            [](const RetiredParticle& r) { return r.radius; });
  AppendArray(out, format, "radius", radius);
  std::vector<double> diameter(n);
  for (size_t k = 0; k < n; ++k) diameter[k] = 2.0 * radius[k];
  AppendArray(out, format, "diameter", diameter);
  if (!extras.ore_diameter_mm.empty()) {
    std::vector<double> ore(n);
    for (size_t k = 0; k < n; ++k) {
      const size_t g = static_cast<size_t>(group[k]);
      ore[k] = g < extras.ore_diameter_mm.size() ? extras.ore_diameter_mm[g] : 0.0;
    }
    AppendArray(out, format, "ore_diameter_mm", ore);
  }
  const std::vector<Vec3> velocity = gather([&](uint32_t k) { return p.velocity[k]; },
                                            [](const RetiredParticle& r) { return r.velocity; });
  AppendArray(out, format, "velocity", velocity);
  std::vector<double> speed(n);
  for (size_t k = 0; k < n; ++k) speed[k] = velocity[k].norm();
  AppendArray(out, format, "speed", speed);
  AppendArray(out, format, "angular_velocity",
              gather([&](uint32_t k) { return p.angular_velocity[k]; },
                     [](const RetiredParticle& r) { return r.angular_velocity; }));
  if (sim.tracks_contact_forces()) {
    const std::vector<double>& sums = sim.contact_force_sums();
    // Particles added since the last force evaluation have felt no contact yet; retired ones
    // are no longer simulated.
    AppendArray(out, format, "contact_force_sum_N",
                gather([&](uint32_t k) { return k < sums.size() ? sums[k] : 0.0; },
                       [](const RetiredParticle&) { return 0.0; }));
  }
  if (extras.tally) {
    std::vector<ParticleTally> tally = gather([&](uint32_t k) { return extras.tally(p.id[k]); },
                                              [](const RetiredParticle& r) { return r.tally; });
    std::vector<int32_t> fate(n), in_lot(n);
    for (size_t k = 0; k < n; ++k) {
      fate[k] = static_cast<int32_t>(tally[k].fate);
      in_lot[k] = tally[k].in_lot ? 1 : 0;
    }
    AppendArray(out, format, "fate", fate);
    AppendArray(out, format, "in_lot", in_lot);
  }
  if (extras.retired) {
    std::vector<int32_t> flag(n, 0);
    std::fill(flag.begin() + live, flag.end(), 1);
    AppendArray(out, format, "retired", flag);
  }
  fmt::format_to(std::back_inserter(out), "      </PointData>\n      <Points>\n");
  AppendArray(out, format, "position",
              gather([&](uint32_t k) { return p.position[k]; },
                     [](const RetiredParticle& r) { return r.position; }));
  fmt::format_to(std::back_inserter(out), "      </Points>\n");
  std::vector<int64_t> connectivity(n);
  std::iota(connectivity.begin(), connectivity.end(), int64_t{0});
  AppendCells(out, format, connectivity, 1, 1);  // VTK_VERTEX
  AppendVtuTail(out);
  return WriteFileAtomically(path, fmt::to_string(out));
}

absl::Status WriteWallsVtu(const Simulation& sim, const std::string& path, VtkFormat format) {
  const std::vector<Wall>& walls = sim.walls();
  std::vector<std::string> wall_names, part_names;
  std::vector<int32_t> wall_of_cell, part_of_cell;
  std::vector<Vec3> points;
  std::vector<int64_t> connectivity;
  for (size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    wall_names.push_back(wall.name);
    if (wall.kind != Wall::Kind::kMesh) continue;
    // This wall's pieces in the file's list: "wall" alone, or "wall.piece".
    const auto first_part = static_cast<int32_t>(part_names.size());
    if (wall.part_names.empty()) {
      part_names.push_back(wall.name);
    } else {
      for (const std::string& piece : wall.part_names)
        part_names.push_back(piece == wall.name ? wall.name : wall.name + "." + piece);
    }
    if (wall.RemovedAt(sim.time())) continue;  // keeps its names, draws nothing
    const std::vector<Vec3>& v = wall.vertices.empty() ? wall.reference_vertices : wall.vertices;
    const auto base = static_cast<int64_t>(points.size());
    points.insert(points.end(), v.begin(), v.end());
    for (size_t t = 0; t < wall.triangles.size(); ++t) {
      for (uint32_t corner : wall.triangles[t]) connectivity.push_back(base + corner);
      wall_of_cell.push_back(static_cast<int32_t>(w));
      part_of_cell.push_back(first_part +
                             (wall.part_names.empty() ? 0 : int32_t{wall.triangle_part[t]}));
    }
  }
  Buffer out;
  AppendVtuHead(out, format, points.size(), wall_of_cell.size(),
                {{"wall_names", wall_names}, {"part_names", part_names}});
  fmt::format_to(std::back_inserter(out), "      <CellData Scalars=\"wall\">\n");
  AppendArray(out, format, "wall", wall_of_cell);
  AppendArray(out, format, "part", part_of_cell);
  fmt::format_to(std::back_inserter(out), "      </CellData>\n      <Points>\n");
  AppendArray(out, format, "position", points);
  fmt::format_to(std::back_inserter(out), "      </Points>\n");
  AppendCells(out, format, connectivity, 3, 5);  // VTK_TRIANGLE
  AppendVtuTail(out);
  return WriteFileAtomically(path, fmt::to_string(out));
}

std::string PvdCollection(const std::vector<std::pair<double, std::string>>& frames) {
  std::string pvd =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [time, file] : frames) {
    pvd += fmt::format("    <DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", time, file);
  }
  pvd += "  </Collection>\n</VTKFile>\n";
  return pvd;
}

VtkSeries::VtkSeries(std::string directory, double interval, VtkFormat format)
    : directory_(std::move(directory)), interval_(interval), format_(format) {
  if (enabled()) std::filesystem::create_directories(directory_);
}

absl::Status VtkSeries::Write(const Simulation& sim, const ParticleFrameExtras& extras) {
  if (!enabled()) return absl::OkStatus();
  const bool replace = !particle_frames_.empty() && particle_frames_.back().first == sim.time();
  const int frame = replace ? frame_ - 1 : frame_;
  const std::string particles = fmt::format("particles_{:04d}.vtu", frame);
  const std::string walls = fmt::format("walls_{:04d}.vtu", frame);
  const std::filesystem::path dir(directory_);
  if (absl::Status s = WriteParticlesVtu(sim, (dir / particles).string(), format_, extras);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = WriteWallsVtu(sim, (dir / walls).string(), format_); !s.ok()) return s;
  if (!replace) {
    particle_frames_.push_back({sim.time(), particles});
    wall_frames_.push_back({sim.time(), walls});
    ++frame_;
  }
  next_ = sim.time() + interval_;
  return absl::OkStatus();
}

absl::Status VtkSeries::Maybe(const Simulation& sim, bool force,
                              const ParticleFrameExtras& extras) {
  if (!enabled() || (!force && !Due(sim))) return absl::OkStatus();
  return Write(sim, extras);
}

absl::StatusOr<std::vector<std::string>> VtkSeries::Finish() {
  std::vector<std::string> written;
  if (!enabled()) return written;
  for (auto [name, frames] :
       {std::pair{"particles.pvd", &particle_frames_}, std::pair{"walls.pvd", &wall_frames_}}) {
    const std::string path = (std::filesystem::path(directory_) / name).string();
    if (absl::Status s = WriteFileAtomically(path, PvdCollection(*frames)); !s.ok()) return s;
    written.push_back(path);
  }
  return written;
}

}  // namespace dem
