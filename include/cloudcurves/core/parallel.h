#pragma once
// Thread count for all parallel stages. Every parallel loop in the library writes each result to
// its own slot (no reductions whose order depends on scheduling), so results do not depend on it.

namespace cloudcurves {

// 0 means one thread per core. Throws Error for a negative count.
void set_thread_count(int threads);
int thread_count();

}  // namespace cloudcurves
