#pragma once
// Internal: one reader and one writer per format. The public entry points are in cloud_io.h.
#include <cloudcurves/io/cloud_io.h>

#include <istream>
#include <ostream>
#include <string>

namespace cloudcurves::io_detail {

ReadResult read_ply(std::istream& in, const std::string& name, const ReadOptions& options);
ReadResult read_xyz(std::istream& in, const std::string& name, const ReadOptions& options);
ReadResult read_off(std::istream& in, const std::string& name, const ReadOptions& options);
ReadResult read_obj(std::istream& in, const std::string& name, const ReadOptions& options);
ReadResult read_pcd(std::istream& in, const std::string& name, const ReadOptions& options);

// Writers get the cloud with points already in output order (see cloud_io.cpp).
void write_ply(std::ostream& out, const Cloud& cloud, const WriteOptions& options);
void write_xyz(std::ostream& out, const Cloud& cloud, const WriteOptions& options, char separator);
void write_off(std::ostream& out, const Cloud& cloud, const WriteOptions& options);
void write_obj(std::ostream& out, const Cloud& cloud, const WriteOptions& options);
void write_pcd(std::ostream& out, const Cloud& cloud, const WriteOptions& options);
// Leica PTS (a .pts path of the XYZ family): count line, x y z [intensity] [r g b].
void write_pts(std::ostream& out, const Cloud& cloud, const WriteOptions& options);
// The field written as PTS intensity: the one named "intensity" (any case), or nullptr.
const ScalarField* pts_intensity(const Cloud& cloud);

}  // namespace cloudcurves::io_detail
