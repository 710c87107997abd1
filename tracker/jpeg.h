// A JPEG decoded by libjpeg-turbo straight into a frame's buffer, with one
// decompressor kept for a stream. That is what OpenCV's imdecode does too,
// but it makes a decoder per call and copies each row out of its own; on the
// default recording with every frame decoded grey this saves 6–11 % of the
// decoding, with the same pixels. For a grey output libjpeg leaves out the
// chroma planes' inverse DCT. It also reads the exposure stamp of a live
// frame (kExposureMarker, source.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>

#include <opencv2/core.hpp>

#include "tracker/source.h"

namespace autocal::tracker {

class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Grey or BGR into `image` (its buffer reused when it has the size); false
  // if libjpeg cannot read it, or it is not width × height (when those are
  // given, > 0). `exposure`, if given, is set to the frame's stamp, or NaN
  // without one. Only rows [first_row, end_row) are decoded when those are
  // given (the others keep what the buffer held): libjpeg still reads the
  // rows above, but does not transform them, and stops after the last.
  bool Decode(const uint8_t* data, size_t size, Pixels pixels, int width, int height, cv::Mat* image,
              double* exposure = nullptr, int first_row = 0, int end_row = std::numeric_limits<int>::max());

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace autocal::tracker
