// Erosion, dilation, opening and closing of binary images packed 64 pixels to a word.
//
// The motion detector cleans up four binary images every view-frame (MOG2's foreground and
// its non-background pixels, at both hysteresis thresholds), each by an opening with a 3x3
// and a closing with a 5x5 ellipse, and opens the shadow masks by a 3x3 cross: 18 passes of
// cv::erode / cv::dilate over a frame. OpenCV runs a kernel that is not a rectangle point by
// point over the bytes (the 5x5 ellipse is 17 points, so 17 passes of the frame per erosion),
// and it has no bit-packed morphology. Packed, a kernel row is a few shifts and ANDs (ORs) of a
// row's words, over an image eight times smaller than its bytes: docs/detect.md "Cost" for
// what it saves. The pixels are those of cv::erode / cv::dilate with their default border
// (BinaryMorphology.SameAsOpenCv checks every operation on random images against OpenCV).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace aviary {

// A binary image, 64 pixels to a word: pixel (r, c) is bit c % 64 of word c / 64 of row r.
// Each row has a border word on both sides, filled with the border's value before each
// operation, so that a shift across a word boundary needs no test. The border words and the
// bits past the last column hold no pixels: after an operation they are unspecified, and
// whatever reads the image (Unpack, Hysteresis) leaves them out.
class BitImage {
 public:
  // Packs the CV_8UC1 `image`: a pixel is set where its value exceeds `threshold`.
  void Pack(const cv::Mat& image, std::uint8_t threshold = 0);
  // *out becomes the image as CV_8UC1, 255 where set and 0 elsewhere.
  void Unpack(cv::Mat* out) const;

  // Clears the pixels set in `other` (an image of the same size).
  void AndNot(const BitImage& other);

  int rows() const { return rows_; }
  int cols() const { return cols_; }

 private:
  friend class BinaryMorphology;
  friend class Hysteresis;
  // An image of rows x cols with no pixel set.
  void Reset(int rows, int cols);
  std::uint64_t* row(int r) { return bits_.data() + static_cast<std::size_t>(r) * stride_ + 1; }
  const std::uint64_t* row(int r) const {
    return bits_.data() + static_cast<std::size_t>(r) * stride_ + 1;
  }
  // Sets the border words of every row, and the bits past the last column, to `value`.
  void FillBorder(bool value);

  int rows_ = 0, cols_ = 0;
  int words_ = 0;   // data words per row
  int stride_ = 0;  // words_ + 2
  std::vector<std::uint64_t> bits_;
};

// Columns [begin, end) of a packed row (64 pixels to a word, pixel c bit c % 64 of word
// c / 64): set them, or ask whether any is set. Nothing for end <= begin.
void SetBits(std::uint64_t* row, int begin, int end);
bool AnyBits(const std::uint64_t* row, int begin, int end);

// Erosion and dilation by one structuring element, with the results of cv::erode and
// cv::dilate at one iteration and their default border: pixels outside the image count as
// set for an erosion and as unset for a dilation. The element is any whose points in each
// row are one run (rectangles, crosses, ellipses) within 63 columns of the anchor. One
// object per thread: it keeps scratch rows.
class BinaryMorphology {
 public:
  // `kernel`: CV_8UC1, its non-zero pixels the element's points; anchor (-1, -1): the
  // centre, as OpenCV takes it. An element Supports() refuses is a programming error.
  explicit BinaryMorphology(const cv::Mat& kernel, cv::Point anchor = {-1, -1});
  static bool Supports(const cv::Mat& kernel, cv::Point anchor = {-1, -1});

  void Erode(BitImage* image) { Apply(image, true); }
  void Dilate(BitImage* image) { Apply(image, false); }
  void Open(BitImage* image) { Apply(image, true), Apply(image, false); }
  void Close(BitImage* image) { Apply(image, false), Apply(image, true); }

 private:
  struct Span {
    int begin = 0, end = 0;  // the points dx in [begin, end] of the kernel rows that use it
    std::vector<int> dys;    // those rows, as offsets from the anchor's row
  };
  void Apply(BitImage* image, bool erode);
  template <bool kErode>
  void Apply(BitImage* image);

  std::vector<Span> spans_;  // one per distinct run of columns
  int pad_rows_ = 0;         // the farthest kernel row from the anchor's
  // Scratch: per span, the image filtered along its rows, pad_rows_ rows of the border above
  // and below it.
  std::vector<std::vector<std::uint64_t>> filtered_;
};

// Hysteresis, as in Canny's edge linking, on packed images: the 8-connected components of
// weak | strong that hold a pixel of strong. The components are found from the runs of set
// pixels, joined by union-find across neighbouring rows, so the cost follows the runs, not
// the pixels (the flood fills from each strong pixel it replaces cost more: docs/detect.md
// "Cost"). One object per thread: it keeps scratch vectors.
class Hysteresis {
 public:
  // *kept (not `strong` or `weak`) becomes those components.
  void KeepTouching(const BitImage& strong, const BitImage& weak, BitImage* kept);

 private:
  struct Run {
    int row, begin, end;  // columns [begin, end)
  };
  int Find(int i);
  std::vector<Run> runs_;
  std::vector<int> parent_;
  std::vector<char> touches_;  // per run, then per root: holds a strong pixel
};

}  // namespace aviary
