#include "tracker/jpeg.h"

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

// jpeglib.h needs FILE and size_t declared before it.
#include <jpeglib.h>

namespace autocal::tracker {

struct JpegDecoder::State {
  struct Error {
    jpeg_error_mgr manager;  // first: libjpeg hands back a pointer to it
    std::jmp_buf jump;
  };
  static void Fail(j_common_ptr cinfo) { std::longjmp(reinterpret_cast<Error*>(cinfo->err)->jump, 1); }
  static void Quiet(j_common_ptr) {}

  // The exposure stamp among the comment segments, or NaN.
  double Stamp() const {
    const size_t n = std::strlen(kExposureMarker);
    for (jpeg_saved_marker_ptr m = cinfo.marker_list; m; m = m->next) {
      if (m->marker != JPEG_COM || m->data_length <= n || std::memcmp(m->data, kExposureMarker, n) != 0) continue;
      char text[64] = {};
      std::memcpy(text, m->data + n, std::min<size_t>(m->data_length - n, sizeof text - 1));
      char* end = nullptr;
      const double t = std::strtod(text, &end);
      if (end != text && std::isfinite(t)) return t;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }

  jpeg_decompress_struct cinfo{};
  Error error{};
};

JpegDecoder::JpegDecoder() : state_(std::make_unique<State>()) {
  jpeg_decompress_struct& cinfo = state_->cinfo;
  cinfo.err = jpeg_std_error(&state_->error.manager);
  state_->error.manager.error_exit = &State::Fail;
  state_->error.manager.output_message = &State::Quiet;  // a warning (corrupt data) is not ours to print
  jpeg_create_decompress(&cinfo);
  jpeg_save_markers(&cinfo, JPEG_COM, 0xFFFF);
}

JpegDecoder::~JpegDecoder() { jpeg_destroy_decompress(&state_->cinfo); }

bool JpegDecoder::Decode(const uint8_t* data, size_t size, Pixels pixels, int width, int height, cv::Mat* image,
                         double* exposure, int first_row, int end_row) {
  if (exposure) *exposure = std::numeric_limits<double>::quiet_NaN();
  jpeg_decompress_struct& cinfo = state_->cinfo;
  if (setjmp(state_->error.jump)) {
    jpeg_abort_decompress(&cinfo);
    return false;
  }
  // No local with a destructor from here on: a longjmp would skip it.
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK || (width > 0 && static_cast<int>(cinfo.image_width) != width) ||
      (height > 0 && static_cast<int>(cinfo.image_height) != height)) {
    jpeg_abort_decompress(&cinfo);
    return false;
  }
  if (exposure) *exposure = state_->Stamp();
  const bool grey = pixels == Pixels::kGrey;
  cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  const int rows = static_cast<int>(cinfo.output_height);
  image->create(rows, static_cast<int>(cinfo.output_width), grey ? CV_8UC1 : CV_8UC3);
  const int end = std::clamp(end_row, 0, rows);
  if (first_row > 0 && first_row < end) jpeg_skip_scanlines(&cinfo, static_cast<JDIMENSION>(first_row));
  JSAMPROW out[16];
  while (static_cast<int>(cinfo.output_scanline) < end) {
    const int first = static_cast<int>(cinfo.output_scanline);
    const int n = std::min(16, end - first);
    for (int i = 0; i < n; ++i) out[i] = image->ptr<uchar>(first + i);
    jpeg_read_scanlines(&cinfo, out, static_cast<JDIMENSION>(n));
  }
  if (end < rows) jpeg_abort_decompress(&cinfo);  // the rest is not wanted
  else jpeg_finish_decompress(&cinfo);
  return true;
}

}  // namespace autocal::tracker
