#include <cloudcurves/core/error.h>
#include "readers.h"
namespace cloudcurves::io_detail {
ReadResult read_pcd(std::istream&, const std::string& name, const ReadOptions&) { throw Error(name + ": PCD reader not written yet"); }
void write_pcd(std::ostream&, const Cloud&, const WriteOptions&) { throw Error("PCD writer not written yet"); }
}
