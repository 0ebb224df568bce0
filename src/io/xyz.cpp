#include <cloudcurves/core/error.h>
#include "readers.h"
namespace cloudcurves::io_detail {
ReadResult read_xyz(std::istream&, const std::string& name, const ReadOptions&) { throw Error(name + ": XYZ reader not written yet"); }
void write_xyz(std::ostream&, const Cloud&, const WriteOptions&, char) { throw Error("XYZ writer not written yet"); }
}
