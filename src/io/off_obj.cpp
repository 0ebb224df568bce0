#include <cloudcurves/core/error.h>
#include "readers.h"
namespace cloudcurves::io_detail {
ReadResult read_off(std::istream&, const std::string& name, const ReadOptions&) { throw Error(name + ": OFF reader not written yet"); }
ReadResult read_obj(std::istream&, const std::string& name, const ReadOptions&) { throw Error(name + ": OBJ reader not written yet"); }
void write_off(std::ostream&, const Cloud&, const WriteOptions&) { throw Error("OFF writer not written yet"); }
void write_obj(std::ostream&, const Cloud&, const WriteOptions&) { throw Error("OBJ writer not written yet"); }
}
