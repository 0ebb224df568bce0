#include <cloudcurves/io/polyline_io.h>
#include <cloudcurves/core/error.h>
namespace cloudcurves {
void write_polylines(const std::string& path, const std::vector<Polyline>&) { throw Error(path + ": polyline writer not written yet"); }
std::vector<Polyline> read_polylines(const std::string& path) { throw Error(path + ": polyline reader not written yet"); }
}
