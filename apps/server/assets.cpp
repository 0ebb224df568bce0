#include "assets.h"

namespace cloudcurves::server {

const Asset* find_asset(const AssetTable& table, std::string_view path) {
  if (path == "/") path = "/index.html";
  for (std::size_t i = 0; i < table.count; ++i)
    if (path == table.assets[i].path) return &table.assets[i];
  return nullptr;
}

std::string_view fallback_page() {
  return R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>cloudcurves: front end not built</title></head>
<body style="font-family: sans-serif; max-width: 40em; margin: 3em auto">
<h1>cloudcurves serve</h1>
<p><strong>The front end was not built into this program</strong> (node and the npm packages were not
there at build time). The JSON API works: see <a href="/api/info">/api/info</a> and docs/web.md.</p>
<p>To build the page: <code>bash scripts/web.sh</code> (runs <code>npm ci</code> in apps/server/web), then
rebuild (<code>cmake --build build</code>) and restart the server.</p>
<!-- cloudcurves-fallback-page -->
</body></html>
)";
}

}  // namespace cloudcurves::server
