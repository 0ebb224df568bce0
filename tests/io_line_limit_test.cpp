// Text lines are capped (kMaxTextLine) as PLY and PCD headers are: a file of zero bytes, or
// /dev/zero, has one endless line, which once grew a buffer until memory ran out. Every text
// reader must stop after reading about the cap, with the file and line in the message.
#include <cloudcurves/core/error.h>
#include <cloudcurves/io/cloud_io.h>
#include <cloudcurves/io/mesh_io.h>
#include <cloudcurves/io/polyline_io.h>
#include <gtest/gtest.h>

#include "io/text_reader.h"
#include "support/temp_dir.h"

#include <istream>
#include <sstream>
#include <streambuf>
#include <string>

using namespace cloudcurves;

namespace {

// A stream of `prefix` and then `total` zero bytes without a line end, as /dev/zero (when
// `total` is huge) or a file of zeros give; counts what the reader took.
class ZeroBytes : public std::streambuf {
 public:
  ZeroBytes(std::string prefix, std::size_t total) : prefix_(std::move(prefix)), left_(total), block_(1 << 16, '\0') {}
  std::size_t taken() const { return taken_; }

 protected:
  int_type underflow() override {
    if (!prefix_.empty()) {
      current_ = std::move(prefix_);
      prefix_.clear();
      setg(current_.data(), current_.data(), current_.data() + current_.size());
      taken_ += current_.size();
      return traits_type::to_int_type(current_[0]);
    }
    if (left_ == 0) return traits_type::eof();
    const std::size_t n = std::min(left_, block_.size());
    left_ -= n;
    taken_ += n;
    setg(block_.data(), block_.data(), block_.data() + n);
    return traits_type::to_int_type(block_[0]);
  }

 private:
  std::string prefix_, current_;
  std::size_t left_, taken_ = 0;
  std::string block_;
};

constexpr std::size_t kEndless = std::size_t{1} << 36;  // 64 GiB: "forever" unless the reader stops

void expect_refused_early(CloudFormat format, const std::string& name, const std::string& prefix,
                          const std::string& line_number) {
  ZeroBytes bytes(prefix, kEndless);
  std::istream in(&bytes);
  try {
    read_cloud(in, format, name);
    FAIL() << name << ": no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(name + ": line " + line_number + ": longer than 1048576 bytes"), std::string::npos) << what;
  }
  EXPECT_LE(bytes.taken(), 3 * io_detail::kMaxTextLine) << name << " read " << bytes.taken() << " bytes";
}

}  // namespace

TEST(TextLineLimit, EveryTextReaderStopsOnAnEndlessLine) {
  expect_refused_early(CloudFormat::xyz, "zero.xyz", "", "1");
  expect_refused_early(CloudFormat::xyz, "zero.pts", "2\n1 2 3\n", "3");
  expect_refused_early(CloudFormat::off, "zero.off", "OFF\n2 0 0\n1 2 3\n", "4");
  expect_refused_early(CloudFormat::obj, "zero.obj", "v 1 2 3\n", "2");
  expect_refused_early(CloudFormat::ply, "zero.ply",
                       "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                       "property float z\nend_header\n1 2 3\n",
                       "9");
  expect_refused_early(CloudFormat::pcd, "zero.pcd",
                       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                       "POINTS 2\nDATA ascii\n1 2 3\n",
                       "11");
}

TEST(TextLineLimit, AFileOfZerosIsRefusedWithoutReadingItAll) {
  ZeroBytes bytes("", std::size_t{100} << 20);  // the 100 MB file of the report
  std::istream in(&bytes);
  EXPECT_THROW(read_cloud(in, CloudFormat::xyz, "zeros.xyz"), Error);
  EXPECT_LE(bytes.taken(), 3 * io_detail::kMaxTextLine);
}

TEST(TextLineLimit, MeshesAndPolylinesToo) {
  test::TempDir dir;
  const std::string zeros(io_detail::kMaxTextLine + 10, '\0');
  const std::string obj = dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" + zeros);
  try {
    read_triangle_mesh(obj);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.obj: line 5: longer than"), std::string::npos) << e.what();
  }
  const std::string lines = dir.write("l.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n" + zeros);
  EXPECT_THROW(read_polylines(lines), Error);
}

TEST(TextLineLimit, LongButReasonableLinesStillRead) {
  // 512 columns of 17-digit numbers: about 10 KB, far below the cap.
  std::string header = "x y z", row = "1 2 3";
  for (int c = 3; c < 512; ++c) {
    header += " f" + std::to_string(c);
    row += " 0.12345678901234567";
  }
  std::istringstream in(header + "\n" + row + "\n" + row + "\n");
  const ReadResult r = read_cloud(in, CloudFormat::xyz, "wide.xyz");
  EXPECT_EQ(r.cloud.size(), 2u);
  EXPECT_EQ(r.cloud.fields.size(), 509u);
}
