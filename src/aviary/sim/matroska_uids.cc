#include "aviary/sim/matroska_uids.h"

#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr std::uint32_t kEbmlHeader = 0x1A45DFA3;
constexpr std::uint32_t kSegment = 0x18538067;
constexpr std::uint32_t kInfo = 0x1549A966;
constexpr std::uint32_t kTracks = 0x1654AE6B;
constexpr std::uint32_t kTags = 0x1254C367;
constexpr std::uint32_t kTrackEntry = 0xAE;
constexpr std::uint32_t kTag = 0x7373;
constexpr std::uint32_t kTargets = 0x63C0;
constexpr std::uint32_t kSegmentUid = 0x73A4;
constexpr std::uint32_t kTrackUid = 0x73C5;
constexpr std::uint32_t kTagTrackUid = 0x63C5;
constexpr std::uint32_t kCrc32 = 0xBF;

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// IEEE 802.3 CRC-32 (the one Matroska uses), stored little-endian.
std::uint32_t Crc32(const std::uint8_t* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

struct Element {
  std::uint32_t id = 0;
  std::uint64_t size = 0;
  std::size_t header = 0;  // bytes of id + size
  bool unknown_size = false;
};

// Parses an element header from `p` (at most `n` bytes); false if malformed.
bool ParseHeader(const std::uint8_t* p, std::size_t n, Element* e) {
  if (n < 2) return false;
  int id_len = 1;
  while (id_len <= 4 && !(p[0] & (0x80 >> (id_len - 1)))) ++id_len;
  if (id_len > 4 || static_cast<std::size_t>(id_len) >= n) return false;
  e->id = 0;
  for (int i = 0; i < id_len; ++i) e->id = (e->id << 8) | p[i];
  const std::uint8_t first = p[id_len];
  int size_len = 1;
  while (size_len <= 8 && !(first & (0x80 >> (size_len - 1)))) ++size_len;
  if (size_len > 8 || static_cast<std::size_t>(id_len + size_len) > n) return false;
  std::uint64_t size = first & (0xFF >> size_len);
  bool all_ones = size == (0xFFu >> size_len);
  for (int i = 1; i < size_len; ++i) {
    size = (size << 8) | p[id_len + i];
    all_ones = all_ones && p[id_len + i] == 0xFF;
  }
  e->size = size;
  e->unknown_size = all_ones;
  e->header = static_cast<std::size_t>(id_len + size_len);
  return true;
}

struct UidRewriter {
  std::uint64_t seed;
  std::map<std::uint64_t, std::uint64_t> track_uids;  // old -> new

  std::uint64_t ReadUint(const std::uint8_t* p, std::size_t n) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v = (v << 8) | p[i];
    return v;
  }
  void WriteUint(std::uint8_t* p, std::size_t n, std::uint64_t v) {
    for (std::size_t i = 0; i < n; ++i) p[n - 1 - i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  // A non-zero value of `n` bytes derived from the seed and `salt`.
  std::uint64_t Derived(std::size_t n, std::uint64_t salt) {
    std::uint64_t v = Mix(seed ^ Mix(salt));
    if (n < 8) v &= (std::uint64_t{1} << (8 * n)) - 1;
    return v ? v : 1;
  }

  // Rewrites the UIDs among the children in buf[begin, end), then the CRC-32 if the first
  // child is one.
  void Master(std::vector<std::uint8_t>& buf, std::size_t begin, std::size_t end) {
    std::size_t pos = begin;
    std::size_t crc_at = 0;
    bool first = true;
    while (pos < end) {
      Element e;
      AVIARY_CHECK(ParseHeader(buf.data() + pos, end - pos, &e) && !e.unknown_size);
      const std::size_t data = pos + e.header;
      AVIARY_CHECK(data + e.size <= end);
      const std::size_t n = static_cast<std::size_t>(e.size);
      if (first && e.id == kCrc32 && n == 4) crc_at = data;
      first = false;
      if (e.id == kSegmentUid) {
        for (std::size_t i = 0; i < n; ++i) {
          buf[data + i] =
              static_cast<std::uint8_t>(Mix(seed ^ Mix(0x5e9 + i / 8)) >> (8 * (i % 8)));
        }
      } else if ((e.id == kTrackUid || e.id == kTagTrackUid) && n >= 1 && n <= 8) {
        const std::uint64_t old = ReadUint(buf.data() + data, n);
        auto it = track_uids.find(old);
        if (it == track_uids.end()) {
          it = track_uids.emplace(old, Derived(n, 0x7ac + track_uids.size())).first;
        }
        WriteUint(buf.data() + data, n, it->second);
      } else if (e.id == kTrackEntry || e.id == kTag || e.id == kTargets) {
        Master(buf, data, data + n);
      }
      pos = data + n;
    }
    if (crc_at) {
      const std::uint32_t crc = Crc32(buf.data() + crc_at + 4, end - (crc_at + 4));
      for (int i = 0; i < 4; ++i) buf[crc_at + i] = static_cast<std::uint8_t>(crc >> (8 * i));
    }
  }
};

}  // namespace

void MakeMatroskaUidsDeterministic(const std::filesystem::path& path, std::uint64_t seed) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  if (!file) ThrowInput("cannot open {}: {}", path.string(), std::strerror(errno));
  const auto file_size = static_cast<std::uint64_t>(std::filesystem::file_size(path));
  auto read_header = [&](std::uint64_t at, Element* e) {
    std::uint8_t bytes[12] = {};
    file.seekg(static_cast<std::streamoff>(at));
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(12, file_size - at));
    file.read(reinterpret_cast<char*>(bytes), static_cast<std::streamsize>(n));
    AVIARY_CHECK(file && ParseHeader(bytes, n, e));
  };
  Element e;
  read_header(0, &e);
  AVIARY_CHECK(e.id == kEbmlHeader);
  std::uint64_t pos = e.header + e.size;
  read_header(pos, &e);
  AVIARY_CHECK(e.id == kSegment);
  std::uint64_t at = pos + e.header;
  const std::uint64_t end = e.unknown_size ? file_size : std::min(file_size, at + e.size);
  UidRewriter rewriter{seed, {}};
  // Tracks come before Tags in FFmpeg's files, so TagTrackUIDs map to the new TrackUIDs.
  while (at + 2 <= end) {
    read_header(at, &e);
    AVIARY_CHECK(!e.unknown_size);
    const std::uint64_t data = at + e.header;
    if (e.id == kInfo || e.id == kTracks || e.id == kTags) {
      std::vector<std::uint8_t> buf(static_cast<std::size_t>(e.size));
      file.seekg(static_cast<std::streamoff>(data));
      file.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
      AVIARY_CHECK(file);
      rewriter.Master(buf, 0, buf.size());
      file.seekp(static_cast<std::streamoff>(data));
      file.write(reinterpret_cast<const char*>(buf.data()),
                 static_cast<std::streamsize>(buf.size()));
      if (!file) ThrowInput("cannot write {}: {}", path.string(), std::strerror(errno));
    }
    at = data + e.size;
  }
  file.flush();
  if (!file) ThrowInput("cannot write {}: write failed", path.string());
}

}  // namespace aviary
