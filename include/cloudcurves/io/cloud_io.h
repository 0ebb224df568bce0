#pragma once
// Reading and writing point clouds in the formats scanners, CloudCompare, MeshLab and PCL use:
// PLY (ascii, binary little/big endian), XYZ/TXT/PTS/ASC/CSV, OFF, OBJ (vertices) and PCD
// (ascii, binary, binary_compressed). The format follows the file extension (case-insensitive).
//
// Failure: every malformed input throws cloudcurves::Error with the file name and the line
// (text) or byte offset (binary) of the fault. Writers write to a temporary file beside the
// target and rename it, so a failed write never leaves a partial file.
#include <cloudcurves/core/cloud.h>
#include <cloudcurves/core/progress.h>

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace cloudcurves {

enum class CloudFormat { ply, xyz, off, obj, pcd };

// The format for a path's extension: .ply; .xyz .txt .pts .asc .csv; .off; .obj; .pcd.
// Throws Error naming the path for any other extension.
CloudFormat format_for_path(const std::string& path);
const char* format_name(CloudFormat format);

struct ReadOptions {
  bool strict = false;  // refuse (throw) instead of dropping points with NaN/Inf coordinates
  // XYZ family: whether columns 4-6 are nx ny nz. Unset: decided by a header line naming nx/ny/nz,
  // else no normals (columns 4-6 are read as red/green/blue when they are integers in 0..255
  // and a header does not say otherwise, else kept as scalar fields).
  std::optional<bool> xyz_normals;
  ProgressFn progress;
};

struct ReadReport {
  CloudFormat format = CloudFormat::ply;
  std::string encoding;               // "ascii", "binary_little_endian", "binary", ...
  std::size_t bytes = 0;              // size of the input
  std::size_t dropped_nonfinite = 0;  // points dropped for NaN/Inf coordinates
  std::size_t faces = 0;              // faces seen and ignored (PLY/OFF/OBJ)
  std::vector<std::string> warnings;  // one line each, already naming the file
};

struct ReadResult {
  Cloud cloud;
  ReadReport report;
};

// Reads `path`, choosing the reader by extension.
ReadResult read_cloud(const std::string& path, const ReadOptions& options = {});
// Reads from a stream; `name` is used in messages only. For fuzzing and in-memory data.
ReadResult read_cloud(std::istream& in, CloudFormat format, const std::string& name,
                      const ReadOptions& options = {});

struct WriteOptions {
  bool ascii = false;   // PLY and PCD: ascii instead of binary (the default)
  int precision = 9;    // significant digits for ascii floats (9 round-trips float32); points
                        // of Cloud::exact are always written with every digit they need
};

struct WriteReport {
  std::string encoding;               // "binary_little_endian", "binary", "ascii"
  std::vector<std::string> warnings;  // what the format cannot hold and was left out, an encoding
                                      // other than the one asked for; one line each, naming the file
};

// Writes all arrays the format can hold (PLY and PCD: everything; XYZ: x y z [nx ny nz]
// [r g b] [fields] with a header line; PTS: Leica's count line, x y z [intensity] [r g b];
// OFF/OBJ: positions, OBJ also normals), in the source order when the cloud carries
// input_order. World coordinates that need double precision (a global shift, Cloud::exact) are
// double in PLY and F 8 in PCD, which is then written ascii. Throws Error; never leaves a partial
// file (docs/reliability.md).
WriteReport write_cloud(const std::string& path, const Cloud& cloud, const WriteOptions& options = {});
WriteReport write_cloud(std::ostream& out, CloudFormat format, const Cloud& cloud,
                        const WriteOptions& options = {});

}  // namespace cloudcurves
