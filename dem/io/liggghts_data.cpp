#include "dem/io/liggghts_data.h"

#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/str_format.h"

namespace dem {

absl::StatusOr<LiggghtsData> ReadLiggghtsData(const std::string& path) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrFormat("%s: cannot open", path));
  LiggghtsData data;
  std::string line;
  int line_number = 0;
  bool in_atoms = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!in_atoms) {
      std::istringstream words(line);
      double lo = 0, hi = 0;
      std::string a, b;
      if (words >> lo >> hi >> a >> b) {
        const int axis = a == "xlo" ? 0 : a == "ylo" ? 1 : a == "zlo" ? 2 : -1;
        if (axis >= 0) {
          data.box_min[axis] = lo;
          data.box_max[axis] = hi;
        }
      }
      if (line.rfind("Atoms", 0) == 0) in_atoms = true;
      continue;
    }
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream words(line);
    long id = 0;
    int type = 0;
    double diameter = 0, density = 0;
    Vec3 x;
    if (!(words >> id >> type >> diameter >> density >> x.x() >> x.y() >> x.z())) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: expected 'id type diameter density x y z', got \"%s\"", path, line_number, line));
    }
    if (type < 1 || type > 255 || !(diameter > 0.0) || !(density > 0.0)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s:%d: type=%d must be in [1, 255], diameter=%g and density=%g must be > 0", path,
          line_number, type, diameter, density));
    }
    ParticleInit p;
    p.position = x;
    p.radius = 0.5 * diameter;
    p.size_group = static_cast<uint8_t>(type - 1);
    data.particles.push_back(p);
    data.densities.push_back(density);
  }
  if (data.particles.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat("%s: no 'Atoms' section with particles", path));
  }
  return data;
}

namespace {

// FIPS 180-4 SHA-256.
class Sha256 {
 public:
  void Update(const unsigned char* data, size_t size) {
    for (size_t k = 0; k < size; ++k) {
      block_[fill_++] = data[k];
      if (fill_ == 64) {
        Compress();
        fill_ = 0;
      }
    }
    length_ += size;
  }
  std::string HexDigest() {
    const uint64_t bits = length_ * 8;
    const unsigned char pad = 0x80;
    Update(&pad, 1);
    const unsigned char zero = 0;
    while (fill_ != 56) Update(&zero, 1);
    for (int k = 7; k >= 0; --k) {
      const unsigned char byte = static_cast<unsigned char>(bits >> (8 * k));
      Update(&byte, 1);
    }
    std::string hex;
    for (uint32_t word : state_) hex += absl::StrFormat("%08x", word);
    return hex;
  }

 private:
  static uint32_t Rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void Compress() {
    static constexpr uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2};
    uint32_t w[64];
    for (int t = 0; t < 16; ++t) {
      w[t] = uint32_t{block_[4 * t]} << 24 | uint32_t{block_[4 * t + 1]} << 16 |
             uint32_t{block_[4 * t + 2]} << 8 | uint32_t{block_[4 * t + 3]};
    }
    for (int t = 16; t < 64; ++t) {
      const uint32_t s0 = Rotr(w[t - 15], 7) ^ Rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const uint32_t s1 = Rotr(w[t - 2], 17) ^ Rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::array<uint32_t, 8> v = state_;
    for (int t = 0; t < 64; ++t) {
      const uint32_t s1 = Rotr(v[4], 6) ^ Rotr(v[4], 11) ^ Rotr(v[4], 25);
      const uint32_t ch = (v[4] & v[5]) ^ (~v[4] & v[6]);
      const uint32_t t1 = v[7] + s1 + ch + k[t] + w[t];
      const uint32_t s0 = Rotr(v[0], 2) ^ Rotr(v[0], 13) ^ Rotr(v[0], 22);
      const uint32_t maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
      const uint32_t t2 = s0 + maj;
      v = {t1 + t2, v[0], v[1], v[2], v[3] + t1, v[4], v[5], v[6]};
    }
    for (int t = 0; t < 8; ++t) state_[t] += v[t];
  }

  std::array<uint32_t, 8> state_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                    0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  unsigned char block_[64] = {};
  size_t fill_ = 0;
  uint64_t length_ = 0;
};

}  // namespace

absl::StatusOr<std::string> FileSha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("%s: cannot open", path));
  Sha256 hash;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    hash.Update(reinterpret_cast<const unsigned char*>(buffer), static_cast<size_t>(in.gcount()));
  }
  return hash.HexDigest();
}

}  // namespace dem
