#include <cloudcurves/core/error.h>
#include "readers.h"
namespace cloudcurves::io_detail {
ReadResult read_ply(std::istream&, const std::string& name, const ReadOptions&) { throw Error(name + ": PLY reader not written yet"); }
void write_ply(std::ostream&, const Cloud&, const WriteOptions&) { throw Error("PLY writer not written yet"); }
}
