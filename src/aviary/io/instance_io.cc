#include "aviary/io/instance_io.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr char kMagic[8] = {'A', 'V', 'Y', 'I', 'N', 'S', 'T', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 4 * 4;  // magic, version, width, height, frames

void PutU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint32_t GetU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

}  // namespace

std::filesystem::path InstanceFilePath(const std::filesystem::path& instances_dir,
                                       const std::string& camera) {
  return instances_dir / (camera + ".inst");
}

std::vector<std::string> InstanceFileCameras(const std::filesystem::path& instances_dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(instances_dir)) {
    if (e.path().extension() == ".inst") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

InstanceWriter::InstanceWriter(const std::filesystem::path& path, int width, int height)
    : path_(path), width_(width), height_(height) {
  AVIARY_CHECK(width > 0 && height > 0);
  out_.open(path_, std::ios::binary | std::ios::trunc);
  if (!out_) ThrowInput("cannot write {}: {}", path_.string(), std::strerror(errno));
  std::uint8_t header[kHeaderBytes];
  std::memcpy(header, kMagic, 8);
  PutU32(header + 8, kVersion);
  PutU32(header + 12, static_cast<std::uint32_t>(width));
  PutU32(header + 16, static_cast<std::uint32_t>(height));
  PutU32(header + 20, 0);
  out_.write(reinterpret_cast<const char*>(header), kHeaderBytes);
}

void InstanceWriter::Write(const cv::Mat& ids) {
  AVIARY_CHECK(ids.type() == CV_8UC1 && ids.cols == width_ && ids.rows == height_);
  // Runs over the row-major image (they continue across rows): id byte, then the run
  // length as an LEB128 varint.
  buffer_.assign(4, 0);
  std::uint8_t current = ids.at<std::uint8_t>(0, 0);
  std::uint64_t run = 0;
  auto flush = [&] {
    buffer_.push_back(current);
    std::uint64_t r = run;
    do {
      const std::uint8_t byte = r & 0x7f;
      r >>= 7;
      buffer_.push_back(static_cast<std::uint8_t>(byte | (r ? 0x80 : 0)));
    } while (r);
  };
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = ids.ptr<std::uint8_t>(y);
    for (int x = 0; x < width_; ++x) {
      if (row[x] == current) {
        ++run;
        continue;
      }
      flush();
      current = row[x];
      run = 1;
    }
  }
  flush();
  PutU32(buffer_.data(), static_cast<std::uint32_t>(buffer_.size() - 4));
  out_.write(reinterpret_cast<const char*>(buffer_.data()),
             static_cast<std::streamsize>(buffer_.size()));
  ++frames_;
}

void InstanceWriter::Close() {
  std::uint8_t count[4];
  PutU32(count, static_cast<std::uint32_t>(frames_));
  out_.seekp(20);
  out_.write(reinterpret_cast<const char*>(count), 4);
  out_.flush();
  if (!out_) ThrowInput("cannot write {}: write failed (disk full?)", path_.string());
  out_.close();
}

InstanceReader::InstanceReader(const std::filesystem::path& instances_dir,
                               const std::string& camera)
    : path_(InstanceFilePath(instances_dir, camera)) {
  Open();
}

InstanceReader::InstanceReader(const std::filesystem::path& file) : path_(file) { Open(); }

void InstanceReader::Open() {
  if (!std::filesystem::is_regular_file(path_)) {
    ThrowInput("{}: instance map file not found", path_.string());
  }
  in_.open(path_, std::ios::binary);
  std::uint8_t header[kHeaderBytes];
  if (!in_ || !in_.read(reinterpret_cast<char*>(header), kHeaderBytes)) {
    ThrowInput("{}: cannot read the instance file header", path_.string());
  }
  if (std::memcmp(header, kMagic, 8) != 0) {
    ThrowInput("{}: not an Aviary instance map file (bad magic)", path_.string());
  }
  const std::uint32_t version = GetU32(header + 8);
  if (version != kVersion) {
    ThrowInput("{}: instance file version {} is not supported (this Aviary reads {})",
               path_.string(), version, kVersion);
  }
  width_ = static_cast<int>(GetU32(header + 12));
  height_ = static_cast<int>(GetU32(header + 16));
  frame_count_ = GetU32(header + 20);
  if (width_ <= 0 || height_ <= 0 || width_ > 65536 || height_ > 65536) {
    ThrowInput("{}: implausible instance map size {}x{}", path_.string(), width_, height_);
  }
}

bool InstanceReader::Read(cv::Mat* ids) {
  if (next_ >= frame_count_) return false;
  std::uint8_t size_bytes[4];
  if (!in_.read(reinterpret_cast<char*>(size_bytes), 4)) {
    ThrowInput("{}: frame {} is missing (file truncated; header says {} frames)", path_.string(),
               next_, frame_count_);
  }
  buffer_.resize(GetU32(size_bytes));
  if (!in_.read(reinterpret_cast<char*>(buffer_.data()),
                static_cast<std::streamsize>(buffer_.size()))) {
    ThrowInput("{}: frame {} is truncated", path_.string(), next_);
  }
  ids->create(height_, width_, CV_8UC1);
  const std::size_t total = static_cast<std::size_t>(width_) * height_;
  std::uint8_t* out = ids->ptr<std::uint8_t>(0);  // create() allocates continuous memory
  std::size_t filled = 0, pos = 0;
  while (pos < buffer_.size()) {
    const std::uint8_t id = buffer_[pos++];
    std::uint64_t run = 0;
    int shift = 0;
    while (true) {
      if (pos >= buffer_.size() || shift > 56) {
        ThrowInput("{}: frame {} has a malformed run", path_.string(), next_);
      }
      const std::uint8_t byte = buffer_[pos++];
      run |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      shift += 7;
      if (!(byte & 0x80)) break;
    }
    if (run == 0 || run > total - filled) {
      ThrowInput("{}: frame {} has runs that do not cover {}x{} exactly", path_.string(), next_,
                 width_, height_);
    }
    std::memset(out + filled, id, run);
    filled += run;
  }
  if (filled != total) {
    ThrowInput("{}: frame {} covers {} of {} pixels", path_.string(), next_, filled, total);
  }
  ++next_;
  return true;
}

}  // namespace aviary
