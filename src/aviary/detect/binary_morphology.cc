#include "aviary/detect/binary_morphology.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "aviary/util/error.h"

namespace aviary {

namespace {

constexpr std::uint64_t kAll = ~std::uint64_t{0};

// Byte k of kSpread[b] is 0xff where bit k of b is set: eight pixels unpacked per lookup.
constexpr std::array<std::uint64_t, 256> MakeSpread() {
  std::array<std::uint64_t, 256> table{};
  for (int b = 0; b < 256; ++b) {
    for (int k = 0; k < 8; ++k) {
      if (b & (1 << k)) table[b] |= std::uint64_t{0xff} << (8 * k);
    }
  }
  return table;
}
constexpr std::array<std::uint64_t, 256> kSpread = MakeSpread();

// The anchor as OpenCV normalises it: (-1, -1) is the kernel's centre.
cv::Point Anchor(const cv::Mat& kernel, cv::Point anchor) {
  return {anchor.x < 0 ? kernel.cols / 2 : anchor.x, anchor.y < 0 ? kernel.rows / 2 : anchor.y};
}

// The bits of word i that lie in columns [begin, end), for the words begin / 64 ..
// (end - 1) / 64.
std::uint64_t RangeBits(int i, int begin, int end) {
  std::uint64_t m = kAll;
  if (i == begin >> 6) m &= kAll << (begin & 63);
  if (i == (end - 1) >> 6 && (end & 63)) m &= ~(kAll << (end & 63));
  return m;
}

}  // namespace

void SetBits(std::uint64_t* row, int begin, int end) {
  for (int i = begin >> 6; end > begin && i <= (end - 1) >> 6; ++i) {
    row[i] |= RangeBits(i, begin, end);
  }
}

bool AnyBits(const std::uint64_t* row, int begin, int end) {
  for (int i = begin >> 6; end > begin && i <= (end - 1) >> 6; ++i) {
    if (row[i] & RangeBits(i, begin, end)) return true;
  }
  return false;
}

void BitImage::Pack(const cv::Mat& image, std::uint8_t threshold) {
  AVIARY_CHECK(image.type() == CV_8UC1);
  Reset(image.rows, image.cols);
  if (threshold == 255) return;  // no 8-bit value exceeds it
  for (int r = 0; r < rows_; ++r) {
    const std::uint8_t* p = image.ptr<std::uint8_t>(r);
    std::uint64_t* out = row(r);
    int c = 0;
#if defined(__SSE2__)
    // value > threshold, unsigned: max(value, threshold + 1) == value; 16 pixels a step.
    const __m128i least = _mm_set1_epi8(static_cast<char>(threshold + 1));
    auto above = [&](int at) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + at));
      return static_cast<std::uint64_t>(
          _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, least), v)));
    };
    for (; c + 64 <= cols_; c += 64) {
      out[c >> 6] = above(c) | above(c + 16) << 16 | above(c + 32) << 32 | above(c + 48) << 48;
    }
    for (; c + 16 <= cols_; c += 16) out[c >> 6] |= above(c) << (c & 63);
#endif
    for (; c < cols_; ++c) {
      if (p[c] > threshold) out[c >> 6] |= std::uint64_t{1} << (c & 63);
    }
  }
}

void BitImage::Unpack(cv::Mat* out) const {
  out->create(rows_, cols_, CV_8UC1);
  const int full = cols_ / 64;  // words of 64 columns; a last one of cols_ % 64 after them
  for (int r = 0; r < rows_; ++r) {
    const std::uint64_t* in = row(r);
    std::uint8_t* p = out->ptr<std::uint8_t>(r);
    for (int i = 0; i < full; ++i) {
      const std::uint64_t word = in[i];
      std::uint8_t* dst = p + 64 * i;
#if defined(__SSE2__)
      // 16 pixels a step: each byte of the bits spread over 8 bytes, each byte kept where
      // its own bit is set (compared with the bit it stands for).
      const __m128i select = _mm_set1_epi64x(0x8040201008040201LL);
      if (word == 0) {  // most words: the masks cover a few percent of a frame
        for (int k = 0; k < 4; ++k) {
          _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 16 * k), _mm_setzero_si128());
        }
        continue;
      }
      for (int k = 0; k < 4; ++k) {
        const std::uint64_t lo = (word >> (16 * k)) & 0xff, hi = (word >> (16 * k + 8)) & 0xff;
        const __m128i spread = _mm_set_epi64x(static_cast<long long>(hi * 0x0101010101010101ULL),
                                              static_cast<long long>(lo * 0x0101010101010101ULL));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 16 * k),
                         _mm_cmpeq_epi8(_mm_and_si128(spread, select), select));
      }
#else
      std::uint64_t bytes[8];
      for (int k = 0; k < 8; ++k) bytes[k] = kSpread[(word >> (8 * k)) & 0xff];
      std::memcpy(dst, bytes, sizeof bytes);
#endif
    }
    if (const int tail = cols_ - 64 * full; tail > 0) {
      std::uint64_t bytes[8];
      for (int k = 0; k < 8; ++k) bytes[k] = kSpread[(in[full] >> (8 * k)) & 0xff];
      std::memcpy(p + 64 * full, bytes, tail);
    }
  }
}

void BitImage::Reset(int rows, int cols) {
  rows_ = rows;
  cols_ = cols;
  words_ = (cols_ + 63) / 64;
  stride_ = words_ + 2;
  bits_.assign(static_cast<std::size_t>(rows_) * stride_, 0);
}

void BitImage::AndNot(const BitImage& other) {
  AVIARY_CHECK(other.rows_ == rows_ && other.cols_ == cols_);
  for (std::size_t j = 0; j < bits_.size(); ++j) bits_[j] &= ~other.bits_[j];
}

void BitImage::FillBorder(bool value) {
  const std::uint64_t fill = value ? kAll : 0;
  const int tail = cols_ & 63;
  const std::uint64_t past = tail ? kAll << tail : 0;  // the bits past the last column
  for (int r = 0; r < rows_; ++r) {
    std::uint64_t* w = row(r);
    w[-1] = fill;
    w[words_] = fill;
    if (past) w[words_ - 1] = value ? (w[words_ - 1] | past) : (w[words_ - 1] & ~past);
  }
}

bool BinaryMorphology::Supports(const cv::Mat& kernel, cv::Point anchor) {
  if (kernel.type() != CV_8UC1 || kernel.empty()) return false;
  const cv::Point a = Anchor(kernel, anchor);
  if (a.x >= kernel.cols || a.y >= kernel.rows) return false;
  bool any = false;
  for (int r = 0; r < kernel.rows; ++r) {
    const std::uint8_t* k = kernel.ptr<std::uint8_t>(r);
    int first = -1, last = -1, points = 0;
    for (int c = 0; c < kernel.cols; ++c) {
      if (k[c] == 0) continue;
      if (first < 0) first = c;
      last = c;
      ++points;
    }
    if (points == 0) continue;
    if (points != last - first + 1) return false;  // not one run
    if (first - a.x < -63 || last - a.x > 63) return false;
    any = true;
  }
  return any;
}

BinaryMorphology::BinaryMorphology(const cv::Mat& kernel, cv::Point anchor) {
  AVIARY_CHECK(Supports(kernel, anchor));
  const cv::Point a = Anchor(kernel, anchor);
  for (int r = 0; r < kernel.rows; ++r) {
    const std::uint8_t* k = kernel.ptr<std::uint8_t>(r);
    int begin = -1, end = -1;
    for (int c = 0; c < kernel.cols; ++c) {
      if (k[c] == 0) continue;
      if (begin < 0) begin = c;
      end = c;
    }
    if (begin < 0) continue;
    begin -= a.x;
    end -= a.x;
    auto same = std::find_if(spans_.begin(), spans_.end(),
                             [&](const Span& s) { return s.begin == begin && s.end == end; });
    if (same == spans_.end()) same = spans_.insert(spans_.end(), Span{begin, end, {}});
    same->dys.push_back(r - a.y);
  }
  filtered_.resize(spans_.size());
  for (const Span& span : spans_) {
    for (const int dy : span.dys) pad_rows_ = std::max(pad_rows_, std::abs(dy));
  }
}

namespace {

// out[j] = out[j] & (or |) bit c + dx of the packed rows w, for j in [begin, end), w[begin - 1]
// and w[end] readable; with kFirst (`first`), out[j] = that bit (no combination). One flat loop
// over the whole image, the rows' border words in between (a shift across a row's end reads its
// border word, as it should), which the compiler vectorises: per row the loops would be 15
// words long for a 960-pixel frame.
template <bool kErode, bool kFirst>
[[gnu::always_inline]] inline void CombineShiftedBody(const std::uint64_t* w, std::size_t begin,
                                                      std::size_t end, int dx, std::uint64_t* out) {
  auto combine = [](std::uint64_t a, std::uint64_t b) {
    return kFirst ? b : kErode ? (a & b) : (a | b);
  };
  if (dx > 0) {
    const int right = dx;
    for (std::size_t j = begin; j < end; ++j) {
      out[j] = combine(out[j], (w[j] >> right) | (w[j + 1] << (64 - right)));
    }
  } else if (dx < 0) {
    const int left = -dx;
    for (std::size_t j = begin; j < end; ++j) {
      out[j] = combine(out[j], (w[j] << left) | (w[j - 1] >> (64 - left)));
    }
  } else {
    for (std::size_t j = begin; j < end; ++j) out[j] = combine(out[j], w[j]);
  }
}

#if defined(__x86_64__)
// The same loops compiled for AVX2 (four words an instruction instead of SSE2's two), used
// where the CPU has it (checked at run time, as dual_mog2.cc does).
template <bool kErode, bool kFirst>
__attribute__((target("avx2"))) void CombineShiftedAvx2(const std::uint64_t* w, std::size_t begin,
                                                        std::size_t end, int dx,
                                                        std::uint64_t* out) {
  CombineShiftedBody<kErode, kFirst>(w, begin, end, dx, out);
}
#endif

template <bool kErode, bool kFirst>
void CombineShiftedPortable(const std::uint64_t* w, std::size_t begin, std::size_t end, int dx,
                            std::uint64_t* out) {
  CombineShiftedBody<kErode, kFirst>(w, begin, end, dx, out);
}

template <bool kErode>
void CombineShifted(const std::uint64_t* w, std::size_t begin, std::size_t end, int dx, bool first,
                    std::uint64_t* out) {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) {
    first ? CombineShiftedAvx2<kErode, true>(w, begin, end, dx, out)
          : CombineShiftedAvx2<kErode, false>(w, begin, end, dx, out);
    return;
  }
#endif
  first ? CombineShiftedPortable<kErode, true>(w, begin, end, dx, out)
        : CombineShiftedPortable<kErode, false>(w, begin, end, dx, out);
}

}  // namespace

void BinaryMorphology::Apply(BitImage* image, bool erode) {
  if (erode) {
    Apply<true>(image);
  } else {
    Apply<false>(image);
  }
}

template <bool kErode>
void BinaryMorphology::Apply(BitImage* image) {
  const int rows = image->rows_, stride = image->stride_;
  if (rows == 0 || image->words_ == 0) return;
  image->FillBorder(kErode);  // outside the image: set for an erosion, unset for a dilation
  constexpr std::uint64_t kIdentity = kErode ? kAll : 0;
  const std::size_t n = static_cast<std::size_t>(rows) * stride;
  const std::size_t pad = static_cast<std::size_t>(pad_rows_) * stride;
  std::uint64_t* bits = image->bits_.data();
  // Along the rows: per span, every pixel combined with its neighbours dx in [begin, end],
  // into a copy of the image with pad_rows_ rows of the border above and below it. The words
  // computed for the rows' border words are meaningless and never read as pixels; the first
  // and last of the image have no neighbour word to read and are left out.
  for (std::size_t s = 0; s < spans_.size(); ++s) {
    std::vector<std::uint64_t>& f = filtered_[s];
    f.resize(n + 2 * pad);
    std::fill(f.begin(), f.begin() + pad + 1, kIdentity);
    std::fill(f.end() - pad - 1, f.end(), kIdentity);
    std::uint64_t* out = f.data() + pad;
    for (int dx = spans_[s].begin; dx <= spans_[s].end; ++dx) {
      CombineShifted<kErode>(bits, 1, n - 1, dx, dx == spans_[s].begin, out);
    }
  }
  // Across the rows, into the image (the filtered copies are all that is read now): each
  // output row combines the filtered rows r + dy of every kernel row; a row outside the image
  // is a pad row, the border throughout.
  bool first = true;
  for (std::size_t s = 0; s < spans_.size(); ++s) {
    for (const int dy : spans_[s].dys) {
      const std::uint64_t* in =
          filtered_[s].data() + pad + static_cast<std::ptrdiff_t>(dy) * stride;
      CombineShifted<kErode>(in, 0, n, 0, first, bits);
      first = false;
    }
  }
}

int Hysteresis::Find(int i) {
  while (parent_[i] != i) {
    parent_[i] = parent_[parent_[i]];  // path halving
    i = parent_[i];
  }
  return i;
}

void Hysteresis::KeepTouching(const BitImage& strong, const BitImage& weak, BitImage* kept) {
  AVIARY_CHECK(strong.rows_ == weak.rows_ && strong.cols_ == weak.cols_);
  AVIARY_CHECK(kept != &strong && kept != &weak);
  const int rows = strong.rows_, cols = strong.cols_, words = strong.words_;
  kept->Reset(rows, cols);
  const int tail = cols & 63;
  const std::uint64_t last_mask = tail ? ~(kAll << tail) : kAll;  // the bits of the last column
  runs_.clear();
  parent_.clear();
  touches_.clear();
  int previous_begin = 0, previous_end = 0;  // the runs of the row above
  for (int r = 0; r < rows; ++r) {
    const std::uint64_t* s = strong.row(r);
    const std::uint64_t* w = weak.row(r);
    const int row_begin = static_cast<int>(runs_.size());
    // The runs of the union: a run starts at a set pixel whose left neighbour is unset and
    // ends (exclusive) at an unset pixel whose left neighbour is set; starts and ends
    // alternate along the row, so they are read off in turn.
    std::uint64_t carry = 0;  // the last pixel of the word before
    for (int i = 0; i < words; ++i) {
      std::uint64_t x = s[i] | w[i];
      if (i == words - 1) x &= last_mask;
      if (x == 0 && carry == 0) continue;
      const std::uint64_t before = (x << 1) | carry;
      std::uint64_t starts = x & ~before, ends = ~x & before;
      carry = x >> 63;
      while (starts | ends) {
        const int start_bit = starts ? __builtin_ctzll(starts) : 64;
        const int end_bit = ends ? __builtin_ctzll(ends) : 64;
        if (end_bit < start_bit) {
          runs_.back().end = i * 64 + end_bit;
          ends &= ends - 1;
        } else {
          runs_.push_back({r, i * 64 + start_bit, cols});  // the end as yet the row's
          starts &= starts - 1;
        }
      }
    }
    const int row_end = static_cast<int>(runs_.size());
    for (int k = row_begin; k < row_end; ++k) {
      parent_.push_back(k);
      touches_.push_back(AnyBits(s, runs_[k].begin, runs_[k].end));  // a strong pixel
    }
    // Join the runs that touch a run of the row above, diagonally too (8-connected): two
    // runs meet when each begins no later than the other ends.
    int a = previous_begin, b = row_begin;
    while (a < previous_end && b < row_end) {
      const Run &up = runs_[a], &down = runs_[b];
      if (up.begin <= down.end && down.begin <= up.end) {
        const int x = Find(a), y = Find(b);
        if (x != y) parent_[std::max(x, y)] = std::min(x, y);
      }
      if (up.end <= down.end) {
        ++a;
      } else {
        ++b;
      }
    }
    previous_begin = row_begin;
    previous_end = row_end;
  }
  const int n = static_cast<int>(runs_.size());
  for (int k = 0; k < n; ++k) {
    if (touches_[k]) touches_[Find(k)] = 1;
  }
  for (int k = 0; k < n; ++k) {
    if (!touches_[Find(k)]) continue;
    SetBits(kept->row(runs_[k].row), runs_[k].begin, runs_[k].end);
  }
}

}  // namespace aviary
